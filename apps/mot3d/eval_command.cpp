// mot3d eval: KITTI 3D MOT evaluation (CLEAR, sAMOTA / AMOTA / AMOTP) of tracking results.

#include <chrono>
#include <filesystem>

#include <fmt/format.h>

#include "commands.hpp"
#include "eval_run.hpp"
#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/evaluate_folders.hpp"
#include "mot3d/report/eval_report.hpp"

namespace mot3d::cli {

namespace {

/// The classes (checked before any file is read) and the sequences of the GT / results folders.
std::vector<eval::EvalSequence> load_inputs(const EvalArgs& a, std::vector<eval::EvalClass>& classes) {
  for (const std::string& c : a.classes) classes.push_back(eval::kitti_eval_class(c));
  std::optional<std::vector<io::SeqmapEntry>> seqmap;
  if (!a.seqmap.empty()) seqmap = io::read_seqmap(a.seqmap);
  return read_eval_folders(a.gt, a.results, seqmap);
}

}  // namespace

std::vector<eval::ClassEvaluation> run_evaluation(const EvalArgs& a, std::size_t* sequences) {
  const eval::EvalOptions options = eval_options(a);
  std::vector<eval::EvalClass> classes;
  const std::vector<eval::EvalSequence> seqs = load_inputs(a, classes);
  if (sequences != nullptr) *sequences = seqs.size();
  std::vector<eval::ClassEvaluation> results;
  const bool per_sequence = a.per_sequence || !a.report.empty();
  for (const eval::EvalClass& c : classes) results.push_back(eval::evaluate_all(seqs, c, options, per_sequence));
  return results;
}

eval::EvalOptions eval_options(const EvalArgs& a) {
  eval::EvalOptions o;
  if (a.mode == "3d") {
    o.mode = eval::MatchMode::kIou3d;
  } else if (a.mode == "2d") {
    o.mode = eval::MatchMode::kIou2d;
  } else if (a.mode == "dist") {
    o.mode = eval::MatchMode::kDistance;
  } else {
    throw std::invalid_argument(fmt::format("unknown mode \"{}\" (3d, 2d, dist)", a.mode));
  }
  o.threshold = a.threshold > 0 ? a.threshold : eval::default_threshold(o.mode);
  if (a.compat.empty()) {
    o.compat = eval::Compat::kNone;
  } else if (a.compat == "ab3dmot-2020") {
    o.compat = eval::Compat::kAb3dmot2020;
  } else {
    throw std::invalid_argument(fmt::format("unknown compatibility mode \"{}\" (ab3dmot-2020)", a.compat));
  }
  return o;
}

void write_eval_outputs(const EvalArgs& a, const std::vector<eval::ClassEvaluation>& results, std::size_t sequences) {
  const eval::EvalOptions options = eval_options(a);
  if (!a.json.empty()) io::write_file_atomic(a.json, report::to_json(results, options, a.per_sequence));
  if (!a.curves.empty()) io::write_file_atomic(a.curves, report::curves_csv(results));
  if (!a.plots.empty()) report::plot_curves(results, a.plots);
  if (!a.report.empty()) report::html_report(results, options, a.report, "mot3d evaluation: " + a.results);
  if (!a.ab3dmot_text.empty()) {
    std::vector<eval::ClassResult> kitti;
    for (const auto& r : results) kitti.push_back(r.kitti);
    io::write_file_atomic(a.ab3dmot_text, report::ab3dmot_report(kitti, options.mode, sequences));
  }
}

void add_eval_options(CLI::App& cmd, EvalArgs& a) {
  cmd.add_option("--classes", a.classes, "Classes to evaluate, comma separated: car, pedestrian, cyclist")
      ->delimiter(',')
      ->capture_default_str();
  cmd.add_option("--mode", a.mode, "Matching: 3d (3D IoU), 2d (image IoU) or dist (BEV centre distance)")
      ->check(CLI::IsMember({"3d", "2d", "dist"}))
      ->capture_default_str();
  cmd.add_option("--threshold", a.threshold,
                 "Match threshold: IoU (default 0.25 in 3d, 0.5 in 2d) or metres (dist, 2)");
  cmd.add_option("--compat", a.compat, "Reproduce a reference's arithmetic exactly: ab3dmot-2020")
      ->check(CLI::IsMember({"ab3dmot-2020"}));
  cmd.add_option("--json", a.json, "Write every figure per class as JSON");
  cmd.add_option("--curves", a.curves, "Write each recall point's figures as CSV");
  cmd.add_option("--plots", a.plots, "Draw MOTA, sMOTA, FP and FN against recall as PNG files into this folder");
  cmd.add_option("--ab3dmot-report", a.ab3dmot_text, "Write AB3DMOT's own printout layout to this file");
  cmd.add_option("--report", a.report, "Write an HTML report (index.html and its PNG plots) into this folder");
  cmd.add_flag("--per-sequence", a.per_sequence, "Break every metric down per sequence, in the table and the JSON");
  cmd.add_option("--protocol", a.protocol,
                 "kitti (the paper's sAMOTA/AMOTA/AMOTP, HOTA, IDF1) or nuscenes (nuScenes-style AMOTA/AMOTP: "
                 "2 m BEV distance, MOTAR over recall 0.1..1; --threshold sets the distance)")
      ->check(CLI::IsMember({"kitti", "nuscenes"}))
      ->capture_default_str();
}

namespace {

int run_nuscenes(const EvalArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  eval::NuscenesOptions options;
  if (a.threshold > 0) options.distance_threshold_m = a.threshold;
  std::vector<eval::EvalClass> classes;
  const std::vector<eval::EvalSequence> seqs = load_inputs(a, classes);
  std::vector<eval::NuscenesResult> results;
  for (const auto& c : classes) results.push_back(eval::evaluate_nuscenes(seqs, c, options));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!a.json.empty()) io::write_file_atomic(a.json, report::nuscenes_json(results, options));
  fmt::print("mot3d eval: {} sequences, protocol nuscenes, distance threshold {} m, {:.3f} s\n", seqs.size(),
             options.distance_threshold_m, seconds);
  fmt::print("{}", report::nuscenes_table(results));
  return 0;
}

int run_eval(const EvalArgs& a) {
  if (a.protocol == "nuscenes") return run_nuscenes(a);
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t sequences = 0;
  const std::vector<eval::ClassEvaluation> results = run_evaluation(a, &sequences);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_eval_outputs(a, results, sequences);
  const eval::EvalOptions o = eval_options(a);
  if (a.verbose) {
    for (const auto& r : results) {
      if (r.kitti.evaluated)
        fmt::print("{} ({})\n{}", r.kitti.cls.name, o.compat == eval::Compat::kNone ? "mot3d" : a.compat,
                   report::ab3dmot_class_report(r.kitti));
    }
  }
  fmt::print("mot3d eval: {} sequences, mode {} threshold {}{}, {} recall points, {:.3f} s\n", sequences, a.mode,
             o.threshold, o.compat == eval::Compat::kNone ? "" : ", compat " + a.compat, o.recall_points, seconds);
  fmt::print("{}", report::summary_table(results, a.per_sequence));
  return 0;
}

}  // namespace

Action add_eval_command(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate KITTI tracking results in 3D (CLEAR MOT, sAMOTA, AMOTA, AMOTP)");
  cmd->add_option("--gt", args->gt, "Folder of KITTI tracking labels <seq>.txt (label_02)")->required();
  cmd->add_option("--results", args->results, "Folder of results <seq>.txt, or what `mot3d track --out` wrote")
      ->required();
  cmd->add_option("--seqmap", args->seqmap, "KITTI seqmap of the sequences and frames to evaluate")
      ->check(CLI::ExistingFile);
  add_eval_options(*cmd, *args);
  cmd->add_flag("--verbose,-v", args->verbose, "Print every recall point, in AB3DMOT's layout");
  return [args] { return run_eval(*args); };
}

}  // namespace mot3d::cli
