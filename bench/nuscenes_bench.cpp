// nuScenes at the devkit's timing scale: `mot3d simulate --format nuscenes --sequences 150 --cars 7
// --pedestrians 6 --crossing-pairs 1 --cyclists 2` (150 scenes x 40 samples, about 60,000 GT boxes),
// written once to a temporary folder. Reading the detection submission (bytes/s), tracking the split, and
// the devkit-style evaluation of the tracks (what `mot3d eval --format nuscenes` does after reading).

#include <filesystem>

#include <benchmark/benchmark.h>

#include "mot3d/eval/nuscenes_devkit.hpp"
#include "mot3d/pipeline/nuscenes_eval.hpp"
#include "mot3d/pipeline/nuscenes_track.hpp"
#include "mot3d/sim/nuscenes_scenario.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path& scenario_root() {
  static const fs::path root = [] {
    const fs::path dir = fs::temp_directory_path() / "mot3d-bench-nuscenes-150";
    if (!fs::exists(dir / "results_det.json")) {
      mot3d::sim::ScenarioOptions o;
      o.sequences = 150;
      o.frames = 40;
      o.cars = 7;
      o.pedestrians = 6;
      o.crossing_pairs = 1;
      o.cyclists = 2;
      mot3d::sim::write_nuscenes_scenario(mot3d::sim::simulate(o), dir);
    }
    if (!fs::exists(dir / "tracks.json")) {
      mot3d::NuscenesTrackRequest r;
      r.dataroot = dir;
      r.detections = dir / "results_det.json";
      r.out = dir / "tracks.json";
      (void)mot3d::run_nuscenes_tracking(r);
    }
    return dir;
  }();
  return root;
}

void BM_NuscenesReadSubmission(benchmark::State& state) {
  const fs::path file = scenario_root() / "results_det.json";
  std::size_t boxes = 0;
  for (auto _ : state) {
    const auto s = mot3d::io::read_nuscenes_submission(file, mot3d::io::NuscenesSubmissionKind::kDetection);
    boxes = s.boxes.size();
    benchmark::DoNotOptimize(boxes);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(fs::file_size(file)));
  state.counters["boxes"] = static_cast<double>(boxes);
}
BENCHMARK(BM_NuscenesReadSubmission)->Unit(benchmark::kMillisecond);

void BM_NuscenesReadDataset(benchmark::State& state) {
  for (auto _ : state) {
    const auto d = mot3d::io::read_nuscenes_dataset(scenario_root(), "v1.0-trainval");
    benchmark::DoNotOptimize(d.annotations.size());
  }
}
BENCHMARK(BM_NuscenesReadDataset)->Unit(benchmark::kMillisecond);

void BM_NuscenesTrack(benchmark::State& state) {
  const auto dataset = mot3d::io::read_nuscenes_dataset(scenario_root(), "v1.0-trainval");
  const auto scenes = mot3d::io::scenes_in_split(dataset, "val");
  const auto file = scenario_root() / "results_det.json";
  const auto dets = mot3d::io::read_nuscenes_submission(file, mot3d::io::NuscenesSubmissionKind::kDetection);
  const auto sequences = mot3d::nuscenes_sequences(scenes, dets, file);
  mot3d::TrackRunOptions options;
  options.classes = mot3d::find_preset("nuscenes-2022")->classes;
  for (auto _ : state) benchmark::DoNotOptimize(mot3d::track_sequences(sequences, options).tracks);
  state.counters["samples"] = 6000;
}
BENCHMARK(BM_NuscenesTrack)->Unit(benchmark::kMillisecond);

void BM_NuscenesEvaluate(benchmark::State& state) {
  const auto dataset = mot3d::io::read_nuscenes_dataset(scenario_root(), "v1.0-trainval");
  const auto scenes = mot3d::io::scenes_in_split(dataset, "val");
  const auto tracks = mot3d::io::read_nuscenes_submission(scenario_root() / "tracks.json",
                                                          mot3d::io::NuscenesSubmissionKind::kTracking);
  for (auto _ : state) {
    benchmark::DoNotOptimize(mot3d::eval::evaluate_nuscenes_tracking(dataset, scenes, tracks).mean("amota"));
  }
}
BENCHMARK(BM_NuscenesEvaluate)->Unit(benchmark::kMillisecond);

}  // namespace
