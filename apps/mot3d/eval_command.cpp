// mot3d eval: 3D MOT evaluation of tracking results (KITTI / AB3DMOT rules with HOTA and IDF1, or the
// nuScenes-style protocol). A thin layer over pipeline/eval_run.hpp.

#include <fmt/format.h>

#include "commands.hpp"

#include "mot3d/pipeline/eval_run.hpp"
#include "mot3d/pipeline/nuscenes_eval.hpp"
#include "mot3d/pipeline/waymo_eval.hpp"
#include "mot3d/report/eval_report.hpp"

namespace mot3d::cli {
namespace {

struct EvalArgs {
  std::string gt, results, seqmap;
  std::vector<std::string> classes{"car", "pedestrian", "cyclist"};
  std::string mode = "3d";
  double threshold = 0.0;
  std::string compat, protocol = "kitti";
  std::string json, curves, plots, ab3dmot_text, report, detections, title;
  bool verbose = false, per_sequence = false, quiet = false, table = false;
  int threads = 1;
  std::string format = "kitti", dataroot, version = "v1.0-trainval", split = "val", out;
  // The options whose presence matters (given at all, whatever the value).
  CLI::Option *mode_opt = nullptr, *threshold_opt = nullptr, *compat_opt = nullptr;
  CLI::App* command = nullptr;
};

std::optional<std::filesystem::path> path_if(const std::string& s) {
  if (s.empty()) return std::nullopt;
  return std::filesystem::path(s);
}

EvalRequest request_of(const EvalArgs& a) {
  EvalRequest r;
  r.gt_dir = a.gt;
  r.results_dir = a.results;
  r.seqmap = path_if(a.seqmap);
  r.classes = a.classes;
  r.protocol = a.protocol == "nuscenes" ? EvalProtocol::kNuscenes : EvalProtocol::kKitti;
  if (a.mode_opt->count() > 0) r.mode = a.mode;
  if (a.threshold_opt->count() > 0) r.threshold = a.threshold;
  if (a.compat_opt->count() > 0) r.compat = a.compat;
  r.per_sequence = a.per_sequence;
  r.json = path_if(a.json);
  r.curves = path_if(a.curves);
  r.plots = path_if(a.plots);
  r.report = path_if(a.report);
  r.detections = path_if(a.detections);
  r.ab3dmot_report = path_if(a.ab3dmot_text);
  if (!a.title.empty()) r.title = a.title;
  return r;
}

int run_nuscenes_eval(const EvalArgs& a) {
  if (a.dataroot.empty()) throw std::invalid_argument("--format nuscenes needs --dataroot");
  if (a.table) throw std::invalid_argument("--table is for --format waymo");
  if (!a.gt.empty()) throw std::invalid_argument("--format nuscenes reads the ground truth from --dataroot, not --gt");
  if (a.compat_opt->count() > 0 && a.compat != "nuscenes-devkit") {
    throw std::invalid_argument("--format nuscenes takes --compat nuscenes-devkit only");
  }
  for (const char* unused : {"--seqmap", "--mode", "--threshold", "--json", "--curves", "--plots", "--ab3dmot-report",
                             "--report", "--detections", "--title", "--per-sequence", "--protocol", "--verbose"}) {
    if (a.command->count(unused) > 0) throw std::invalid_argument(fmt::format("{} is for --format kitti", unused));
  }
  // --classes picks the devkit's tracking classes to score (and to average); without it, all seven.
  NuscenesEvalRequest r;
  r.dataroot = a.dataroot;
  r.version = a.version;
  r.split = a.split;
  r.results = a.results;
  r.compat_devkit = a.compat == "nuscenes-devkit";
  if (a.command->count("--classes") > 0) r.classes = a.classes;
  if (!a.out.empty()) r.out = a.out;
  r.threads = a.threads;
  const NuscenesEvalRun run = run_nuscenes_evaluation(r);
  if (a.quiet) return 0;
  fmt::print("{}", nuscenes_eval_table(r, run));
  if (r.out) {
    fmt::print("  written    {}/metrics_summary.json, metrics_details.json, metrics_hota_idf1.json\n", r.out->string());
  }
  return 0;
}

int run_waymo_eval(const EvalArgs& a) {
  if (a.gt.empty()) throw std::invalid_argument("--format waymo needs --gt (the ground truth, a serialized Objects)");
  if (a.compat_opt->count() > 0 && a.compat != "waymo")
    throw std::invalid_argument("--format waymo takes --compat waymo only");
  for (const char* unused :
       {"--seqmap", "--mode", "--threshold", "--curves", "--plots", "--ab3dmot-report", "--per-sequence", "--protocol",
        "--verbose", "--classes", "--dataroot", "--out", "--version", "--split"}) {
    if (a.command->count(unused) > 0) throw std::invalid_argument(fmt::format("{} is not for --format waymo", unused));
  }
  WaymoEvalRequest r;
  r.ground_truth = a.gt;
  r.results = a.results;
  r.compat_waymo = a.compat == "waymo";
  r.json = path_if(a.json);
  r.report = path_if(a.report);
  r.detections = path_if(a.detections);
  if (!a.title.empty()) r.title = a.title;
  r.threads = a.threads;
  r.identity = a.table || r.json.has_value() || r.report.has_value();
  const WaymoEvalRun run = run_waymo_evaluation(r);
  if (a.quiet) return 0;
  fmt::print("{}", a.table ? waymo_eval_table(run) : eval::waymo_official_printout(run.breakdowns));
  return 0;
}

int run_eval(const EvalArgs& a) {
  if (a.format == "nuscenes") return run_nuscenes_eval(a);
  if (a.format == "waymo") return run_waymo_eval(a);
  if (a.table) throw std::invalid_argument("--table is for --format waymo");
  if (a.gt.empty()) throw std::invalid_argument("--gt is required (KITTI tracking labels)");
  for (const char* unused : {"--dataroot", "--out", "--version", "--split", "--threads"}) {
    if (a.command->count(unused) > 0) throw std::invalid_argument(fmt::format("{} is for --format nuscenes", unused));
  }
  const EvalRequest request = request_of(a);
  if (a.verbose && request.protocol == EvalProtocol::kNuscenes) {
    throw std::invalid_argument("the nuscenes protocol does not support --verbose (AB3DMOT's printout)");
  }
  const EvalRun run = run_evaluation(request);  // checks every option before it reads a file
  write_eval_outputs(request, run);
  if (a.quiet) return 0;
  if (run.plan.protocol == EvalProtocol::kNuscenes) {
    fmt::print("mot3d eval: {} sequences, protocol nuscenes, distance threshold {} m, {:.3f} s\n", run.sequences,
               run.plan.nuscenes.distance_threshold_m, run.seconds);
  } else {
    const eval::EvalOptions& o = run.plan.kitti;
    if (a.verbose) {
      for (const auto& r : run.kitti) {
        if (r.kitti.has_tracks)
          fmt::print("{} ({})\n{}", r.kitti.cls.name, o.compat == eval::Compat::kNone ? "mot3d" : a.compat,
                     report::ab3dmot_class_report(r.kitti));
      }
    }
    fmt::print("mot3d eval: {} sequences, mode {} threshold {}{}, {} recall points, {:.3f} s\n", run.sequences,
               request.mode.value_or("3d"), o.threshold, o.compat == eval::Compat::kNone ? "" : ", compat " + a.compat,
               o.recall_points, run.seconds);
  }
  fmt::print("{}", eval_table(run, a.per_sequence));
  return 0;
}

}  // namespace

Action add_eval_command(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd =
      app.add_subcommand("eval", "Evaluate tracking results in 3D (CLEAR MOT, sAMOTA, AMOTA, AMOTP, HOTA, IDF1)");
  a->command = cmd;
  cmd->add_option("--gt", a->gt,
                  "kitti: folder of KITTI tracking labels <seq>.txt (label_02), required; waymo: the ground truth (a "
                  "serialized Objects, as `mot3d convert --format waymo` writes it)");
  cmd->add_option("--results", a->results,
                  "kitti: folder of results <seq>.txt, or what `mot3d track --out` wrote; nuscenes: the tracking "
                  "submission (JSON); waymo: the predictions (a serialized Objects with track IDs)")
      ->required();
  cmd->add_option("--format", a->format,
                  "kitti (KITTI labels and results), nuscenes (a dataset root and a tracking submission, evaluated "
                  "as the nuScenes devkit does) or waymo (Objects files, scored as the Waymo Open Dataset's official "
                  "tool does; it prints that tool's 32 lines)")
      ->check(CLI::IsMember({"kitti", "nuscenes", "waymo"}))
      ->capture_default_str();
  cmd->add_option("--dataroot", a->dataroot, "nuscenes: the dataset root (holding VERSION/*.json)");
  cmd->add_option("--threads,-j", a->threads,
                  "nuscenes, waymo: worker threads (nuscenes: the submission read beside the tables, classes side "
                  "by side; waymo: contexts side by side); the figures do not depend on it")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--version", a->version, "nuscenes: the dataset version")->capture_default_str();
  cmd->add_option("--split", a->split, "nuscenes: the split to evaluate")->capture_default_str();
  cmd->add_option("--out", a->out, "nuscenes: write OUT/metrics_summary.json and OUT/metrics_details.json");
  cmd->add_option("--seqmap", a->seqmap, "KITTI seqmap of the sequences and frames to evaluate")
      ->check(CLI::ExistingFile);
  std::string classes_help = "Classes to evaluate, comma separated (";
  for (const std::string_view c : eval::eval_class_names())
    classes_help += fmt::format("{}{}", classes_help.back() == '(' ? "" : ", ", c);
  cmd->add_option("--classes", a->classes, classes_help + ")")->delimiter(',')->capture_default_str();
  a->mode_opt =
      cmd->add_option("--mode", a->mode, "Matching: 3d (3D IoU), 2d (image IoU) or dist (BEV centre distance)")
          ->check(CLI::IsMember({"3d", "2d", "dist"}))
          ->capture_default_str();
  a->threshold_opt = cmd->add_option("--threshold", a->threshold,
                                     "Match threshold: IoU in (0, 1] (default 0.25 in 3d, 0.5 in 2d) or metres (dist "
                                     "and --protocol nuscenes, default 2)");
  a->compat_opt =
      cmd->add_option("--compat", a->compat,
                      "Reproduce a reference exactly: ab3dmot-2020 (kitti), nuscenes-devkit (nuscenes: keep "
                      "the devkit's gap interpolation defect, issue #1141), waymo (waymo: score contexts missing "
                      "from the ground truth as false positives instead of refusing them)")
          ->check(CLI::IsMember({"ab3dmot-2020", "nuscenes-devkit", "waymo"}));
  cmd->add_option("--json", a->json, "Write every figure per class as JSON");
  cmd->add_option("--curves", a->curves, "Write each recall point's figures and the HOTA-alpha curves as CSV");
  cmd->add_option("--plots", a->plots, "Draw the recall and HOTA curves as PNG files into this folder");
  cmd->add_option("--ab3dmot-report", a->ab3dmot_text, "Write AB3DMOT's own printout layout to this file");
  cmd->add_option("--report", a->report,
                  "Write an HTML report (index.html, its PNG plots, and a frame viewer a sequence or context) into "
                  "this folder");
  cmd->add_option("--detections", a->detections,
                  "With --report: AB3DMOT detection files <seq>.txt (--format waymo: a detections Objects file), a "
                  "layer of the frame viewer (not evaluated)")
      ->check(CLI::ExistingPath);
  cmd->add_option("--title", a->title, "With --report: the report's title (default: \"mot3d evaluation: RESULTS\")");
  cmd->add_flag("--per-sequence", a->per_sequence, "Break every metric down per sequence, in the table and the JSON");
  cmd->add_option("--protocol", a->protocol,
                  "kitti (the paper's sAMOTA/AMOTA/AMOTP, HOTA, IDF1) or nuscenes (nuScenes-style AMOTA/AMOTP: "
                  "2 m BEV distance, MOTAR over recall 0.1..1; --threshold sets the distance; table and --json only)")
      ->check(CLI::IsMember({"kitti", "nuscenes"}))
      ->capture_default_str();
  cmd->add_flag("--verbose,-v", a->verbose, "Print every recall point, in AB3DMOT's layout");
  cmd->add_flag("--table", a->table,
                "waymo: print a table (figures, the chosen score cutoff and the counts there) instead of the official "
                "tool's printout");
  cmd->add_flag("--quiet,-q", a->quiet, "Print nothing on success (outputs are still written)");
  return [a] { return run_eval(*a); };
}

}  // namespace mot3d::cli
