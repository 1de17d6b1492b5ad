// mot3d demo: generates a small synthetic scenario, tracks it and prints a summary.

#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "commands.hpp"
#include "eval_run.hpp"
#include "mot3d/pipeline/track_sequences.hpp"
#include "mot3d/report/eval_report.hpp"
#include "mot3d/sim/scenario.hpp"

namespace mot3d::cli {

void add_scenario_options(CLI::App& cmd, sim::ScenarioOptions& o);

namespace {

struct DemoArgs {
  std::string out = "mot3d-demo";
  std::string preset = "kitti-2022";
  int threads = 1;
  sim::ScenarioOptions scenario;
};

int run_demo(const DemoArgs& a) {
  namespace fs = std::filesystem;
  const std::vector<sim::SimulatedSequence> seqs = sim::simulate(a.scenario);
  sim::write_scenario(seqs, a.out);
  const Preset preset = resolve_preset(a.preset, "");
  TrackRunOptions options;
  options.classes = select_classes(preset, {});
  options.threads = a.threads;
  const std::vector<SequenceDetections> dets =
      read_detection_folders({fs::path(a.out) / "detection"}, *preset.dataset, std::nullopt);
  const TrackRunResult result = track_sequences(dets, options);
  write_kitti_results(result, options.classes, fs::path(a.out) / "tracks");

  std::size_t n_gt = 0, n_det = 0;
  std::set<std::pair<std::string, std::int64_t>> gt_ids;
  for (const auto& s : seqs) {
    n_gt += s.ground_truth.size();
    n_det += s.detections.size();
    for (const auto& o : s.ground_truth) gt_ids.emplace(s.name, o.track_id);
  }
  std::map<std::string, std::size_t> per_class;
  for (const auto& s : result.sequences) {
    std::set<std::int64_t> ids;
    for (const auto& o : s.objects) {
      if (ids.insert(o.id).second) ++per_class[std::string(options.classes[o.class_index].object_class.name)];
    }
  }
  const double fps = result.tracking_seconds > 0 ? static_cast<double>(result.frames) / result.tracking_seconds : 0.0;
  fmt::print("mot3d demo (seed {}): {} synthetic sequences in {}\n", a.scenario.seed, seqs.size(), a.out);
  fmt::print("  ground truth  {} objects on {} trajectories ({}/label_02)\n", n_gt, gt_ids.size(), a.out);
  fmt::print("  detections    {} with noise, misses, false positives and heading flips ({}/detection)\n", n_det, a.out);
  fmt::print("  tracking      preset {}: {} frames in {:.4f} s, {:.0f} frames/s\n", preset.name, result.frames,
             result.tracking_seconds, fps);
  fmt::print("  tracks        {} reported", result.tracks);
  for (const auto& [name, n] : per_class) fmt::print(", {} {}", n, name);
  fmt::print(" ({}/tracks/data)\n", a.out);
  EvalArgs eval_args;
  eval_args.gt = (fs::path(a.out) / "label_02").string();
  eval_args.results = (fs::path(a.out) / "tracks").string();
  eval_args.seqmap = (fs::path(a.out) / "seqmap.txt").string();
  eval_args.json = (fs::path(a.out) / "eval.json").string();
  eval_args.curves = (fs::path(a.out) / "curves.csv").string();
  eval_args.report = (fs::path(a.out) / "report").string();
  std::size_t n_seq = 0;
  const std::vector<eval::ClassEvaluation> results = run_evaluation(eval_args, &n_seq);
  write_eval_outputs(eval_args, results, n_seq);
  fmt::print("  evaluation    3D IoU 0.25 against the generated ground truth ({}/eval.json, {}/plots):\n", a.out,
             a.out);
  fmt::print("{}", report::summary_table(results));
  fmt::print("Track your own detections with: mot3d track DETECTION_FOLDER --out RESULTS\n");
  fmt::print("Evaluate them with:             mot3d eval --gt LABEL_DIR --results RESULTS --seqmap SEQMAP\n");
  return 0;
}

}  // namespace

Action add_demo_command(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  args->scenario.sequences = 3;
  args->scenario.frames = 120;
  CLI::App* cmd = app.add_subcommand("demo", "Generate a synthetic scenario, track it and summarise (no data needed)");
  cmd->add_option("--out,-o", args->out, "Folder for the generated data and the tracks")->capture_default_str();
  cmd->add_option("--preset", args->preset, "Tracker preset")->capture_default_str();
  cmd->add_option("--threads,-j", args->threads, "Worker threads")->check(CLI::Range(1, 256))->capture_default_str();
  add_scenario_options(*cmd, args->scenario);
  return [args] { return run_demo(*args); };
}

}  // namespace mot3d::cli
