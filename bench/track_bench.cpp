// Tracker::update on real KITTI sequences (PointRCNN Car val) and on a dense synthetic scene.

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>

#include <benchmark/benchmark.h>

#include "mot3d/pipeline/track_sequences.hpp"
#include "mot3d/sim/scenario.hpp"

namespace {

namespace fs = std::filesystem;

fs::path data_dir() {
  const char* env = std::getenv("MOT3D_DATA");
  return (env != nullptr && *env != '\0') ? fs::path(env) : fs::path(MOT3D_DEFAULT_DATA_DIR);
}

/// A sequence of the given detections and nothing else.
mot3d::SequenceDetections sequence_of(std::string name, std::vector<mot3d::io::FrameDetection> detections) {
  mot3d::SequenceDetections s;
  s.name = std::move(name);
  s.detections = std::move(detections);
  return s;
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

/// KITTI val Car (all 21 training sequences), with preset kitti-2020 (argument 0), kitti-2022 (1),
/// kitti-mot3d (2) or kitti-mot3d-ego (3).
void BM_TrackerKittiCarVal(benchmark::State& state) {
  const fs::path dir = data_dir() / "kitti/detection/pointrcnn_Car_val";
  if (!fs::is_directory(dir)) {
    state.SkipWithError("KITTI data not found: set MOT3D_DATA");
    return;
  }
  std::vector<std::vector<std::vector<mot3d::Detection>>> seqs;
  for (const auto& s : mot3d::read_detection_folders({dir}, mot3d::kitti_dataset(), std::nullopt))
    seqs.push_back(frames_of(s, 2));
  const char* presets[] = {"kitti-2020", "kitti-2022", "kitti-mot3d", "kitti-mot3d-ego"};
  run_frames(state, seqs, mot3d::find_preset(presets[state.range(0)])->find("Car")->config);
}
BENCHMARK(BM_TrackerKittiCarVal)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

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
  const mot3d::SequenceDetections s = sequence_of("dense", sim[0].detections);
  run_frames(state, {frames_of(s, 2)}, mot3d::find_preset("kitti-2020")->find("Car")->config);
}
BENCHMARK(BM_TrackerDenseSynthetic)->Unit(benchmark::kMillisecond);

/// The scale issue's scenario: `mot3d simulate --sequences 1 --frames 100 --cars N --pedestrians 0
/// --cyclists 0 --false-positives 5`, with `--tiles N/100` (tiled: constant density) or without (all cars
/// on one road), Car tracked with kitti-2020 (3D IoU) or kitti-2022 (GIoU 3D). Arguments: cars, preset
/// (0: kitti-2020, 1: kitti-2022), association (0: sparse, 1: dense), tiled (0, 1).
void BM_TrackerDenseScene(benchmark::State& state) {
  static std::map<std::pair<int, bool>, std::vector<std::vector<mot3d::Detection>>> cache;
  const int cars = static_cast<int>(state.range(0));
  const bool tiled = state.range(3) != 0;
  auto it = cache.find({cars, tiled});
  if (it == cache.end()) {
    mot3d::sim::ScenarioOptions o;
    o.sequences = 1;
    o.frames = 100;
    o.cars = cars;
    o.tiles = tiled ? std::max(1, cars / 100) : 1;
    o.pedestrians = 0;
    o.crossing_pairs = 0;
    o.cyclists = 0;
    o.false_positives_per_frame = 5;
    const auto sim = mot3d::sim::simulate(o);
    it = cache.emplace(std::pair{cars, tiled}, frames_of(sequence_of("dense", sim[0].detections), 2)).first;
  }
  mot3d::TrackerConfig config =
      mot3d::find_preset(state.range(1) == 0 ? "kitti-2020" : "kitti-2022")->find("Car")->config;
  config.association = state.range(2) == 0 ? mot3d::Association::kSparse : mot3d::Association::kDense;
  std::size_t detections = 0;
  for (const auto& f : it->second) detections += f.size();
  run_frames(state, {it->second}, config);
  state.counters["dets/frame"] = static_cast<double>(detections) / static_cast<double>(it->second.size());
  state.counters["us/det"] =
      benchmark::Counter(static_cast<double>(detections) * 1e-6,
                         benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_TrackerDenseScene)
    ->ArgsProduct({{100, 1000, 4000}, {0, 1}, {0, 1}, {1, 0}})
    ->ArgNames({"cars", "giou", "dense", "tiled"})
    ->Unit(benchmark::kMillisecond);

}  // namespace
