// mot3d_scale_plot: tracking cost against scene size, as a table and two PNG plots.
//
//   build/bench/mot3d_scale_plot [--out docs] [--frames 40]
//
// Scenes are `mot3d simulate --sequences 1 --cars N --tiles N/100 --pedestrians 0 --cyclists 0
// --false-positives 5`: N cars over N/100 roads side by side, so the density of boxes stays that of 100
// cars on one road while the frame grows. Car is tracked with kitti-2020 (3D IoU, Hungarian) and with
// kitti-2022's GIoU 3D (greedy, and Hungarian as that preset has it), sparse (the default) and, up to
// 1,000 cars (500 for GIoU Hungarian), with the full-matrix path for comparison. Each point
// is the best of 3 runs (1 when a run takes over a second) of the tracker over all frames (detections
// made and split beforehand). Writes scale_fps.png and scale_us_per_detection.png.

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "../src/report/plot.hpp"
#include "mot3d/sim/scenario.hpp"
#include "mot3d/track/presets.hpp"
#include "mot3d/track/tracker.hpp"

namespace {

using Frames = std::vector<std::vector<mot3d::Detection>>;

Frames scene(int cars, int frames) {
  mot3d::sim::ScenarioOptions o;
  o.sequences = 1;
  o.frames = frames;
  o.cars = cars;
  o.tiles = std::max(1, cars / 100);
  o.pedestrians = 0;
  o.crossing_pairs = 0;
  o.cyclists = 0;
  o.false_positives_per_frame = 5;
  Frames out(static_cast<std::size_t>(frames));
  const auto sim = mot3d::sim::simulate(o);
  for (const auto& d : sim.front().detections) {
    if (d.detection.class_id == 2) out[static_cast<std::size_t>(d.frame)].push_back(d.detection);
  }
  return out;
}

/// Seconds per frame, best of three runs (one when a run takes over a second).
double seconds_per_frame(const Frames& frames, const mot3d::TrackerConfig& config) {
  double best = 1e300;
  for (int run = 0; run < 3; ++run) {
    mot3d::Tracker tracker(config);
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& f : frames) tracker.update(f);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (best > 1.0) break;
  }
  return best / static_cast<double>(frames.size());
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path out = "docs";
  int n_frames = 100;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--out") {
      out = argv[i + 1];
    } else if (a == "--frames") {
      n_frames = std::max(5, std::atoi(argv[i + 1]));
    } else {
      fmt::print(stderr, "usage: mot3d_scale_plot [--out DIR] [--frames N]\n");
      return 2;
    }
  }
  struct Line {
    std::string name, preset;
    mot3d::MatchAlgorithm algorithm;
    mot3d::Association association;
    int max_cars;
    mot3d::report::Series fps, us;
  };
  using A = mot3d::Association;
  using M = mot3d::MatchAlgorithm;
  std::vector<Line> lines{{"3D IoU, Hungarian, sparse", "kitti-2020", M::kHungarian, A::kSparse, 1 << 30, {}, {}},
                          {"3D IoU, Hungarian, full matrix", "kitti-2020", M::kHungarian, A::kDense, 1000, {}, {}},
                          {"GIoU 3D, greedy, sparse", "kitti-2022", M::kGreedy, A::kSparse, 1 << 30, {}, {}},
                          {"GIoU 3D, greedy, full matrix", "kitti-2022", M::kGreedy, A::kDense, 1000, {}, {}},
                          {"GIoU 3D, Hungarian, sparse", "kitti-2022", M::kHungarian, A::kSparse, 1 << 30, {}, {}},
                          {"GIoU 3D, Hungarian, full matrix", "kitti-2022", M::kHungarian, A::kDense, 500, {}, {}}};
  fmt::print("{:>6} {:>10}  {:<34} {:>12} {:>10}\n", "cars", "dets/frame", "association", "frames/s", "us/det");
  for (const int cars : {100, 250, 500, 1000, 2000, 4000}) {
    const Frames frames = scene(cars, n_frames);
    double dets = 0.0;
    for (const auto& f : frames) dets += static_cast<double>(f.size());
    dets /= static_cast<double>(frames.size());
    for (Line& l : lines) {
      if (cars > l.max_cars) continue;
      mot3d::TrackerConfig c = mot3d::find_preset(l.preset)->find("Car")->config;
      c.association = l.association;
      c.algorithm = l.algorithm;
      const double s = seconds_per_frame(frames, c);
      fmt::print("{:>6} {:>10.0f}  {:<34} {:>12.0f} {:>10.2f}\n", cars, dets, l.name, 1.0 / s, s / dets * 1e6);
      l.fps.x.push_back(dets);
      l.fps.y.push_back(1.0 / s);
      l.us.x.push_back(dets);
      l.us.y.push_back(s / dets * 1e6);
    }
  }
  mot3d::report::Plot fps{
      "Tracking speed against scene size (single thread)", "detections per frame", "frames per second", {}, false, {}};
  mot3d::report::Plot us{"Cost per detection against scene size (single thread)",
                         "detections per frame",
                         "microseconds per detection",
                         {},
                         false,
                         {}};
  fps.unit_x = us.unit_x = false;
  for (Line& l : lines) {
    l.fps.name = l.us.name = l.name;
    fps.series.push_back(l.fps);
    us.series.push_back(l.us);
  }
  std::filesystem::create_directories(out);
  mot3d::report::write_png(fps, out / "scale_fps.png");
  mot3d::report::write_png(us, out / "scale_us_per_detection.png");
  fmt::print("plots: {}, {}\n", (out / "scale_fps.png").string(), (out / "scale_us_per_detection.png").string());
  return 0;
}
