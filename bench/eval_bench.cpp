// The 3D evaluation of KITTI val Car (all 40 recall points), as `mot3d eval` runs it.

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include <benchmark/benchmark.h>

#include "mot3d/eval/evaluation.hpp"
#include "mot3d/io/kitti_tracking.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/evaluate_folders.hpp"

namespace {

namespace fs = std::filesystem;

fs::path data_dir() {
  const char* env = std::getenv("MOT3D_DATA");
  return (env != nullptr && *env != '\0') ? fs::path(env) : fs::path(MOT3D_DEFAULT_DATA_DIR);
}

void run(benchmark::State& state, mot3d::eval::MatchMode mode, bool include_reading) {
  const fs::path d = data_dir();
  if (!fs::is_directory(d / "reference/ab3dmot_2020_car_val")) {
    state.SkipWithError("KITTI data not found: set MOT3D_DATA");
    return;
  }
  const auto seqmap = mot3d::io::read_seqmap((d / "kitti/seqmap_val.txt").string());
  auto seqs = mot3d::read_eval_folders(d / "kitti/label_02", d / "reference/ab3dmot_2020_car_val", seqmap);
  mot3d::eval::EvalOptions o;
  o.mode = mode;
  o.threshold = mot3d::eval::default_threshold(mode);
  o.compat = mot3d::eval::Compat::kAb3dmot2020;
  for (auto _ : state) {
    if (include_reading) {
      seqs = mot3d::read_eval_folders(d / "kitti/label_02", d / "reference/ab3dmot_2020_car_val", seqmap);
    }
    benchmark::DoNotOptimize(mot3d::eval::evaluate_class(seqs, mot3d::eval::eval_class("car"), o));
  }
}

void BM_EvalCarVal3d(benchmark::State& state) { run(state, mot3d::eval::MatchMode::kIou3d, false); }
void BM_EvalCarVal3dWithReading(benchmark::State& state) { run(state, mot3d::eval::MatchMode::kIou3d, true); }
void BM_EvalCarVal2d(benchmark::State& state) { run(state, mot3d::eval::MatchMode::kIou2d, false); }
BENCHMARK(BM_EvalCarVal3d)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EvalCarVal3dWithReading)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EvalCarVal2d)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// HOTA + CLEAR MOT + Identity (TrackEval's work) for car and pedestrian in 2D, on the reference tracks.
void BM_FamiliesCarPedVal2d(benchmark::State& state) {
  const fs::path d = data_dir();
  if (!fs::is_directory(d / "reference/ab3dmot_2020_car_val")) {
    state.SkipWithError("KITTI data not found: set MOT3D_DATA");
    return;
  }
  const auto seqmap = mot3d::io::read_seqmap((d / "kitti/seqmap_val.txt").string());
  const auto seqs = mot3d::read_eval_folders(d / "kitti/label_02", d / "reference/ab3dmot_2020_car_val", seqmap);
  mot3d::eval::EvalOptions o;
  o.mode = mot3d::eval::MatchMode::kIou2d;
  o.threshold = 0.5;
  for (auto _ : state) {
    for (const char* c : {"car", "pedestrian"}) {
      benchmark::DoNotOptimize(mot3d::eval::evaluate_families(seqs, mot3d::eval::eval_class(c), o));
    }
  }
}
BENCHMARK(BM_FamiliesCarPedVal2d)->Unit(benchmark::kMillisecond);

// Every family (CLEAR at all 40 recall points, HOTA, Identity) for Car in 3D, files read included.
void BM_AllFamiliesCarVal3dWithReading(benchmark::State& state) {
  const fs::path d = data_dir();
  if (!fs::is_directory(d / "reference/ab3dmot_2020_car_val")) {
    state.SkipWithError("KITTI data not found: set MOT3D_DATA");
    return;
  }
  const auto seqmap = mot3d::io::read_seqmap((d / "kitti/seqmap_val.txt").string());
  for (auto _ : state) {
    const auto seqs = mot3d::read_eval_folders(d / "kitti/label_02", d / "reference/ab3dmot_2020_car_val", seqmap);
    benchmark::DoNotOptimize(mot3d::eval::evaluate_all(seqs, mot3d::eval::eval_class("car"), {}, false));
  }
}
BENCHMARK(BM_AllFamiliesCarVal3dWithReading)->Unit(benchmark::kMillisecond);

// HOTA and Identity when every box is its own track: KITTI sequence 0020's car labels as results, each row a
// new ID, copies shifted by 0.3 m added for state.range(0) tracks a box (1: 5.5k IDs, 3: 16.5k IDs). The
// dense (GT + tracker IDs)^2 identity problem took 20 s and 4.9 GB at 16.5k IDs; the sparse one is linear.
void BM_FamiliesEveryBoxItsOwnTrack(benchmark::State& state) {
  const fs::path d = data_dir();
  if (!fs::is_directory(d / "kitti/label_02")) {
    state.SkipWithError("KITTI data not found: set MOT3D_DATA");
    return;
  }
  mot3d::eval::EvalSequence s;
  s.name = "0020";
  s.ground_truth = mot3d::io::read_kitti_tracking((d / "kitti/label_02/0020.txt").string());
  std::int64_t id = 0;
  int last = 0;
  const std::vector<double> shifts{0.0, 0.3, -0.3};
  for (std::int64_t copy = 0; copy < state.range(0); ++copy) {
    const double shift = shifts.at(static_cast<std::size_t>(copy));
    for (mot3d::io::KittiObject o : s.ground_truth) {
      if (o.type != "Car") continue;
      o.track_id = id++;
      o.box.x += shift;
      o.score = 1.0;
      last = std::max(last, o.frame);
      s.tracks.push_back(o);
    }
  }
  std::stable_sort(s.tracks.begin(), s.tracks.end(), [](const auto& a, const auto& b) { return a.frame < b.frame; });
  s.n_frames = last + 2;
  const std::vector<mot3d::eval::EvalSequence> seqs{s};
  for (auto _ : state) {
    benchmark::DoNotOptimize(mot3d::eval::evaluate_families(seqs, mot3d::eval::eval_class("car"), {}));
  }
  state.counters["tracker_ids"] = static_cast<double>(id);
}
BENCHMARK(BM_FamiliesEveryBoxItsOwnTrack)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);

}  // namespace
