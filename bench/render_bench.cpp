// Drawing tracking results: bird's-eye views of KITTI val Car at 800 x 800, the camera overlay on a KITTI
// image, and PNG encoding on its own (the speed goals exclude it for the camera).

#include <cstdlib>
#include <filesystem>

#include <benchmark/benchmark.h>

#include "mot3d/io/kitti_calib.hpp"
#include "mot3d/pipeline/track_sequences.hpp"
#include "mot3d/render/draw.hpp"

namespace {

namespace fs = std::filesystem;

fs::path data_dir() {
  const char* env = std::getenv("MOT3D_DATA");
  return (env != nullptr && *env != '\0') ? fs::path(env) : fs::path(MOT3D_DEFAULT_DATA_DIR);
}

/// Every frame of KITTI val Car's tracks (kitti-2020), as scenes with the detections, sequence by sequence.
const std::vector<std::vector<mot3d::render::FrameScene>>& car_val_scenes() {
  static const auto scenes = [] {
    const auto seqs = mot3d::read_detection_folders({data_dir() / "kitti/detection/pointrcnn_Car_val"},
                                                    mot3d::kitti_dataset(), std::nullopt);
    mot3d::TrackRunOptions options;
    options.classes = {*mot3d::find_preset("kitti-2020")->find("Car")};
    const mot3d::TrackRunResult r = mot3d::track_sequences(seqs, options);
    std::vector<std::vector<mot3d::render::FrameScene>> out;
    for (std::size_t s = 0; s < seqs.size(); ++s) {
      std::vector<mot3d::render::FrameScene> frames(static_cast<std::size_t>(r.sequences[s].frames));
      const int first = r.sequences[s].first_frame;
      for (std::size_t f = 0; f < frames.size(); ++f) frames[f].frame = first + static_cast<int>(f);
      for (const auto& o : r.sequences[s].objects) {
        frames[static_cast<std::size_t>(o.frame - first)].tracks.push_back({o.box, o.id, "Car"});
      }
      for (const auto& d : seqs[s].detections) {
        const int k = d.frame - first;
        if (k >= 0 && k < static_cast<int>(frames.size())) {
          frames[static_cast<std::size_t>(k)].detections.push_back({d.detection.box, -1, "Car"});
        }
      }
      out.push_back(std::move(frames));
    }
    return out;
  }();
  return scenes;
}

void BM_RenderBevKittiCarVal(benchmark::State& state) {
  const auto& seqs = car_val_scenes();
  const mot3d::render::BevRenderer bev(mot3d::render::BevView{});
  mot3d::render::Canvas canvas(800, 800);
  std::int64_t frames = 0;
  for (auto _ : state) {
    for (const auto& seq : seqs) {
      mot3d::render::Trails trails(20);
      for (const auto& scene : seq) {
        trails.add(scene);
        bev.draw(scene, trails, {}, canvas);
        ++frames;
      }
    }
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderBevKittiCarVal)->Unit(benchmark::kMillisecond);

void BM_RenderCameraOverlay(benchmark::State& state) {
  // KITTI testing 0003, frame 17 (1242 x 375), with val Car's busiest frame of tracks drawn on it.
  const fs::path root = data_dir() / "kitti";
  const mot3d::render::Canvas image = mot3d::render::Canvas::from_png(root / "image_02/testing/0003/000017.png");
  const auto calib = mot3d::io::read_kitti_calib((root / "calib/testing/0003.txt").string());
  const mot3d::render::FrameScene* busiest = nullptr;
  for (const auto& seq : car_val_scenes()) {
    for (const auto& scene : seq) {
      if (busiest == nullptr || scene.tracks.size() > busiest->tracks.size()) busiest = &scene;
    }
  }
  mot3d::render::Canvas canvas = image;
  for (auto _ : state) {
    canvas.paste(image, 0, 0);  // a fresh picture every frame, as when each frame's image is read
    mot3d::render::draw_camera(canvas, calib.P2, *busiest);
  }
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["boxes"] = static_cast<double>(busiest->tracks.size() + busiest->detections.size());
}
BENCHMARK(BM_RenderCameraOverlay)->Unit(benchmark::kMillisecond);

void BM_EncodePngBev(benchmark::State& state) {
  const auto& seq = car_val_scenes().front();
  const mot3d::render::BevRenderer bev(mot3d::render::BevView{});
  mot3d::render::Trails trails(20);
  for (std::size_t f = 0; f < 60 && f < seq.size(); ++f) trails.add(seq[f]);
  const mot3d::render::Canvas canvas = bev.draw(seq[std::min<std::size_t>(59, seq.size() - 1)], trails);
  for (auto _ : state) benchmark::DoNotOptimize(canvas.png().size());
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EncodePngBev)->Unit(benchmark::kMillisecond);

}  // namespace
