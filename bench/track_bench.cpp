// Tracker::update on real KITTI sequences (PointRCNN Car val) and on a dense synthetic scene.

#include <cstdlib>
#include <filesystem>

#include <benchmark/benchmark.h>

#include "mot3d/pipeline/track_sequences.hpp"
#include "mot3d/sim/scenario.hpp"

namespace {

namespace fs = std::filesystem;

fs::path data_dir() {
  const char* env = std::getenv("MOT3D_DATA");
  return (env != nullptr && *env != '\0') ? fs::path(env) : fs::path(MOT3D_DEFAULT_DATA_DIR);
}

/// Frames of detections for one class, ready to feed to a Tracker.
std::vector<std::vector<mot3d::Detection>> frames_of(const mot3d::SequenceDetections& s, int class_id) {
  std::vector<std::vector<mot3d::Detection>> frames;
  if (s.detections.empty()) return frames;
  const int first = s.detections.front().frame;
  frames.resize(static_cast<std::size_t>(s.detections.back().frame - first + 1));
  for (const auto& d : s.detections) {
    if (d.detection.class_id == class_id) frames[static_cast<std::size_t>(d.frame - first)].push_back(d.detection);
  }
  return frames;
}

void run_frames(benchmark::State& state,
                const std::vector<std::vector<std::vector<mot3d::Detection>>>& seqs,
                const mot3d::TrackerConfig& config) {
  std::int64_t frames = 0;
  for (auto _ : state) {
    for (const auto& seq : seqs) {
      mot3d::Tracker tracker(config);
      for (const auto& f : seq) benchmark::DoNotOptimize(tracker.update(f).data());
      frames += static_cast<std::int64_t>(seq.size());
    }
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}

void BM_TrackerKittiCarVal(benchmark::State& state) {
  const fs::path dir = data_dir() / "kitti/detection/pointrcnn_Car_val";
  if (!fs::is_directory(dir)) {
    state.SkipWithError("KITTI data not found: set MOT3D_DATA");
    return;
  }
  std::vector<std::vector<std::vector<mot3d::Detection>>> seqs;
  for (const auto& s : mot3d::read_detection_folders({dir}, mot3d::kitti_dataset(), std::nullopt))
    seqs.push_back(frames_of(s, 2));
  run_frames(state, seqs, mot3d::find_preset("kitti-2020")->find("Car")->config);
}
BENCHMARK(BM_TrackerKittiCarVal)->Unit(benchmark::kMillisecond);

void BM_TrackerKittiSequence0019(benchmark::State& state) {
  const fs::path dir = data_dir() / "kitti/detection/pointrcnn_Car_val";
  if (!fs::is_directory(dir)) {
    state.SkipWithError("KITTI data not found: set MOT3D_DATA");
    return;
  }
  std::vector<mot3d::io::SeqmapEntry> only{{"0019", 0, 1059}};
  const auto s = mot3d::read_detection_folders({dir}, mot3d::kitti_dataset(), only);
  run_frames(state, {frames_of(s.front(), 2)}, mot3d::find_preset("kitti-2020")->find("Car")->config);
}
BENCHMARK(BM_TrackerKittiSequence0019)->Unit(benchmark::kMillisecond);

void BM_TrackerDenseSynthetic(benchmark::State& state) {
  mot3d::sim::ScenarioOptions o;
  o.sequences = 1;
  o.frames = 300;
  o.cars = 120;
  o.false_positives_per_frame = 5;
  const auto sim = mot3d::sim::simulate(o);
  mot3d::SequenceDetections s{"dense", sim[0].detections};
  run_frames(state, {frames_of(s, 2)}, mot3d::find_preset("kitti-2020")->find("Car")->config);
}
BENCHMARK(BM_TrackerDenseSynthetic)->Unit(benchmark::kMillisecond);

}  // namespace
