// mot3d demo: generates a small synthetic scenario, tracks it and prints a summary.

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>

#include "commands.hpp"
#include "mot3d/eval/eval_class.hpp"
#include "mot3d/pipeline/eval_run.hpp"
#include "mot3d/pipeline/nuscenes_eval.hpp"
#include "mot3d/pipeline/nuscenes_track.hpp"
#include "mot3d/pipeline/render_run.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "mot3d/sim/nuscenes_scenario.hpp"
#include "mot3d/sim/scenario.hpp"

namespace mot3d::cli {

void add_scenario_options(CLI::App& cmd, sim::ScenarioOptions& o);

namespace {

struct DemoArgs {
  std::string out = "mot3d-demo";
  std::string preset = "kitti-2022";
  int threads = 1;
  std::string format = "kitti";
  bool preset_given = false, frames_given = false;
  sim::ScenarioOptions scenario;
};

/// The classes of the scenario that the preset tracks, as evaluation classes (car, pedestrian, then the
/// dataset's class 3: cyclist for KITTI, bicycle for nuScenes).
std::vector<std::string> demo_eval_classes(const Preset& preset) {
  std::vector<std::string> out;
  for (const int id : {2, 1, 3}) {
    const ObjectClass* c = preset.dataset->find(id);
    if (c != nullptr && preset.find(c->name) != nullptr) out.push_back(eval::eval_class(c->name).name);
  }
  return out;
}

/// The nuScenes loop: a dataset root, its detections tracked into a submission, evaluated as the devkit does.
int run_nuscenes_demo(DemoArgs a) {
  namespace fs = std::filesystem;
  if (!a.frames_given) a.scenario.frames = 40;
  const std::vector<sim::SimulatedSequence> seqs = sim::simulate(a.scenario);
  sim::write_nuscenes_scenario(seqs, a.out);
  NuscenesTrackRequest t;
  t.dataroot = a.out;
  t.detections = fs::path(a.out) / "results_det.json";
  t.out = fs::path(a.out) / "tracks.json";
  if (a.preset_given) t.preset = a.preset;
  t.threads = a.threads;
  const TrackSummary tracked = run_nuscenes_tracking(t);
  NuscenesEvalRequest e;
  e.dataroot = a.out;
  e.results = t.out;
  e.out = fs::path(a.out) / "metrics";
  const NuscenesEvalRun run = run_nuscenes_evaluation(e);
  fmt::print("mot3d demo (seed {}): a nuScenes dataset root of {} scenes in {} (v1.0-trainval/, results_det.json)\n",
             a.scenario.seed, seqs.size(), a.out);
  fmt::print("  tracking      preset {}: {} samples in {:.4f} s, {} tracks ({}/tracks.json)\n", tracked.preset,
             tracked.result.frames, tracked.result.tracking_seconds, tracked.result.tracks, a.out);
  fmt::print("  evaluation    as the nuScenes devkit does, gaps interpolated correctly, {:.3f} s ({}/metrics/):\n",
             run.seconds, a.out);
  for (const auto& c : run.result.classes) {
    if (std::isnan(c.label_metric("amota"))) continue;
    fmt::print("    {:<11} AMOTA {:.3f}  AMOTP {:.3f} m  MOTA {:.3f}  IDS {:.0f}\n", c.name, c.label_metric("amota"),
               c.label_metric("amotp"), c.label_metric("mota"), c.label_metric("ids"));
  }
  fmt::print("    {:<11} AMOTA {:.3f}  AMOTP {:.3f} m\n", "mean", run.result.mean("amota"), run.result.mean("amotp"));
  fmt::print(
      "Track a submission with: mot3d track --format nuscenes --dataroot D results_nusc.json --out tracks.json\n");
  fmt::print("Evaluate it with:        mot3d eval --format nuscenes --dataroot D --results tracks.json --out DIR\n");
  return 0;
}

int run_demo(DemoArgs a) {
  namespace fs = std::filesystem;
  if (a.format == "nuscenes") return run_nuscenes_demo(a);
  const Preset preset = resolve_preset(a.preset, std::nullopt);
  a.scenario.dataset = preset.dataset;
  const std::vector<sim::SimulatedSequence> seqs = sim::simulate(a.scenario);
  sim::write_scenario(seqs, a.out);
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
  EvalRequest eval;
  eval.gt_dir = fs::path(a.out) / "label_02";
  eval.results_dir = fs::path(a.out) / "tracks";
  eval.seqmap = fs::path(a.out) / "seqmap.txt";
  eval.classes = demo_eval_classes(preset);
  eval.json = fs::path(a.out) / "eval.json";
  eval.curves = fs::path(a.out) / "curves.csv";
  eval.report = fs::path(a.out) / "report";
  eval.detections = fs::path(a.out) / "detection";  // a layer of the report's frame viewer
  eval.title = fmt::format("mot3d demo: {} synthetic sequence{} (seed {}), tracked with {}", seqs.size(),
                           seqs.size() == 1 ? "" : "s", a.scenario.seed, preset.name);
  const EvalRun run = run_evaluation(eval);
  write_eval_outputs(eval, run);
  fmt::print(
      "  evaluation    3D IoU 0.25 against the generated ground truth ({0}/eval.json, {0}/curves.csv, "
      "{0}/report/index.html):\n",
      a.out);
  fmt::print("{}", eval_table(run, false));
  // The first sequence's first 100 frames drawn in bird's-eye view: tracks, ground truth, detections.
  RenderRequest picture;
  picture.results = fs::path(a.out) / "tracks";
  picture.gt = fs::path(a.out) / "label_02";
  picture.detections = fs::path(a.out) / "detection";
  picture.sequences = {seqs.front().name};
  picture.max_frames = 100;
  picture.out = fs::path(a.out) / "render";
  picture.threads = a.threads;
  const RenderSummary drawn = run_render(picture);
  fmt::print("  pictures      {} bird's-eye-view frames of sequence {} ({}/render/{}/bev/){}\n", drawn.frames,
             seqs.front().name, a.out, seqs.front().name,
             drawn.videos > 0 ? std::string(" and their video (bev.mp4)") : fmt::format("; {}", drawn.video_note));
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
  auto* preset = cmd->add_option("--preset", args->preset, "Tracker preset (nuscenes: default nuscenes-2022)")
                     ->capture_default_str();
  cmd->add_option("--format", args->format,
                  "kitti, or nuscenes: a synthetic nuScenes dataset root tracked into a submission and evaluated as "
                  "the devkit does")
      ->check(CLI::IsMember({"kitti", "nuscenes"}))
      ->capture_default_str();
  cmd->add_option("--threads,-j", args->threads, "Worker threads")->check(CLI::Range(1, 256))->capture_default_str();
  add_scenario_options(*cmd, args->scenario);
  return [args, preset, cmd] {
    args->preset_given = preset->count() > 0;
    args->frames_given = cmd->count("--frames") > 0;
    return run_demo(*args);
  };
}

}  // namespace mot3d::cli
