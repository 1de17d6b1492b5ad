// The batch pipeline on KITTI's 29 Car test sequences (PointRCNN), by phase and whole, on 1 or 2 threads:
// what `mot3d track --threads N` does. Wall time (the work is spread over threads).

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <benchmark/benchmark.h>

#include "mot3d/io/detections.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "mot3d/pipeline/track_sequences.hpp"

namespace {

namespace fs = std::filesystem;

fs::path data_dir() {
  const char* env = std::getenv("MOT3D_DATA");
  return (env != nullptr && *env != '\0') ? fs::path(env) : fs::path(MOT3D_DEFAULT_DATA_DIR);
}

fs::path car_test() { return data_dir() / "kitti/detection/pointrcnn_Car_test"; }

/// A scratch output folder, removed at exit.
struct OutDir {
  fs::path path = fs::temp_directory_path() / ("mot3d_pipeline_bench_" + std::to_string(::getpid()));
  OutDir() { fs::create_directories(path / "data"); }
  ~OutDir() { fs::remove_all(path); }
};

mot3d::TrackRunOptions car_options(int threads) {
  mot3d::TrackRunOptions o;
  o.classes = {*mot3d::find_preset("kitti-2020")->find("Car")};
  o.threads = threads;
  return o;
}

void set_frames(benchmark::State& state, std::int64_t frames) {
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_PipelineRead(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto seqs = mot3d::read_detection_folders({car_test()}, mot3d::kitti_dataset(), std::nullopt, threads);
    benchmark::DoNotOptimize(seqs.data());
  }
}

void BM_PipelineTrack(benchmark::State& state) {
  const auto seqs = mot3d::read_detection_folders({car_test()}, mot3d::kitti_dataset(), std::nullopt);
  const mot3d::TrackRunOptions options = car_options(static_cast<int>(state.range(0)));
  std::int64_t frames = 0;
  for (auto _ : state) {
    const mot3d::TrackRunResult r = mot3d::track_sequences(seqs, options);
    frames = r.frames;
  }
  set_frames(state, frames);
}

void BM_PipelineWrite(benchmark::State& state) {
  const auto seqs = mot3d::read_detection_folders({car_test()}, mot3d::kitti_dataset(), std::nullopt);
  const mot3d::TrackRunOptions options = car_options(1);
  const mot3d::TrackRunResult r = mot3d::track_sequences(seqs, options);
  const OutDir out;
  for (auto _ : state) mot3d::write_kitti_results(r, options.classes, out.path, static_cast<int>(state.range(0)));
}

void BM_PipelineWhole(benchmark::State& state) {
  const OutDir out;
  mot3d::TrackRequest request;
  request.detections = {car_test()};
  request.out = out.path;
  request.classes = {"Car"};
  request.threads = static_cast<int>(state.range(0));
  std::int64_t frames = 0;
  for (auto _ : state) frames = mot3d::run_tracking(request).result.frames;
  set_frames(state, frames);
}

/// Parsing alone: the 29 files' text already in memory, as the reader gets it.
void BM_ParseDetections(benchmark::State& state) {
  std::vector<std::pair<std::string, std::string>> files;
  std::int64_t bytes = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(car_test())) {
    std::ostringstream text;
    text << std::ifstream(e.path(), std::ios::binary).rdbuf();
    files.emplace_back(e.path().string(), text.str());
    bytes += static_cast<std::int64_t>(files.back().second.size());
  }
  for (auto _ : state) {
    for (const auto& [name, text] : files) {
      auto dets = mot3d::io::parse_ab3dmot_detections(text, name, mot3d::kitti_dataset());
      benchmark::DoNotOptimize(dets.data());
    }
  }
  state.SetBytesProcessed(state.iterations() * bytes);
}

/// Formatting alone: every sequence's result rows into its file's text.
void BM_FormatResults(benchmark::State& state) {
  const auto seqs = mot3d::read_detection_folders({car_test()}, mot3d::kitti_dataset(), std::nullopt);
  const mot3d::TrackRunOptions options = car_options(1);
  const mot3d::TrackRunResult r = mot3d::track_sequences(seqs, options);
  std::int64_t bytes = 0;
  for (auto _ : state) {
    bytes = 0;
    for (const mot3d::SequenceTracks& s : r.sequences) {
      const std::string text = mot3d::format_kitti_results(s, options.classes);
      bytes += static_cast<std::int64_t>(text.size());
      benchmark::DoNotOptimize(text.data());
    }
  }
  state.SetBytesProcessed(state.iterations() * bytes);
}

BENCHMARK(BM_ParseDetections)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FormatResults)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PipelineRead)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PipelineTrack)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PipelineWrite)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PipelineWhole)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace
