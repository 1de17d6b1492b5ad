// The sparse association (BEV grid, gates, assignment on candidate pairs) against the full-matrix path
// kept as its oracle: the same tracks, bit for bit, on every KITTI detection set, on synthetic dense
// scenes and on random scenes built to sit on the gates' edges.

#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mot3d/geometry/bev_grid.hpp"
#include "mot3d/pipeline/track_sequences.hpp"
#include "mot3d/sim/scenario.hpp"
#include "mot3d/track/presets.hpp"
#include "mot3d/track/tracker.hpp"
#include "test_support.hpp"

namespace mot3d {
namespace {

// The full proof runs in optimised builds (CI's Release pass); the unoptimised sanitizer pass, some 50
// times slower on this code, runs a slice of each test so that it finishes within its time limit.
#ifdef NDEBUG
constexpr bool kFull = true;
#else
constexpr bool kFull = false;
#endif

using Frames = std::vector<std::vector<Detection>>;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_track(const Track& a, const Track& b) {
  const Box3D &p = a.box, &q = b.box;
  return a.id == b.id && a.hits == b.hits && a.age == b.age && a.time_since_update == b.time_since_update &&
         a.status == b.status && a.detection.tag == b.detection.tag && same_bits(p.x, q.x) && same_bits(p.y, q.y) &&
         same_bits(p.z, q.z) && same_bits(p.yaw, q.yaw) && same_bits(p.l, q.l) && same_bits(p.w, q.w) &&
         same_bits(p.h, q.h) && same_bits(a.velocity.x(), b.velocity.x()) &&
         same_bits(a.velocity.y(), b.velocity.y()) && same_bits(a.velocity.z(), b.velocity.z());
}

/// Runs both paths over the frames; returns "" when every frame reports the same tracks, else the first
/// difference.
std::string compare_paths(const Frames& frames, TrackerConfig config) {
  config.association = Association::kSparse;
  Tracker sparse(config);
  config.association = Association::kDense;
  Tracker dense(config);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto a = sparse.update(frames[f]);
    const auto b = dense.update(frames[f]);
    if (a.size() != b.size()) return fmt::format("frame {}: {} tracks sparse, {} dense", f, a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      if (!same_track(a[k], b[k]))
        return fmt::format("frame {}: track {} differs (id {} vs {})", f, k, a[k].id, b[k].id);
    }
  }
  if (sparse.next_id() != dense.next_id()) return "next IDs differ";
  return {};
}

Frames frames_of(const std::vector<io::FrameDetection>& detections, int class_id) {
  Frames frames;
  std::int64_t tag = 0;
  for (const io::FrameDetection& d : detections) {
    if (d.detection.class_id != class_id) continue;
    if (frames.size() <= static_cast<std::size_t>(d.frame)) frames.resize(static_cast<std::size_t>(d.frame) + 1);
    Detection det = d.detection;
    det.tag = tag++;
    frames[static_cast<std::size_t>(d.frame)].push_back(det);
  }
  return frames;
}

TEST(SparseAssociation, EqualsTheFullMatrixOnEveryKittiSetAndPreset) {
  MOT3D_REQUIRE_DATA(data);
  const std::vector<std::pair<std::string, int>> classes{{"Car", 2}, {"Pedestrian", 1}, {"Cyclist", 3}};
  const std::vector<std::string> presets{"kitti-2020", "kitti-paper", "kitti-2022"};
  int set = 0;
  for (const auto& [name, id] : classes) {
    for (const std::string split : {"val", "test"}) {
      const auto dir = data / "kitti/detection" / fmt::format("pointrcnn_{}_{}", name, split);
      const auto seqs = read_detection_folders({dir}, kitti_dataset(), std::nullopt);
      ASSERT_FALSE(seqs.empty()) << dir;
      for (std::size_t p = 0; p < presets.size(); ++p) {
        if (!kFull && p != static_cast<std::size_t>(set) % presets.size()) continue;  // a slice: one preset a set
        const TrackerConfig config = find_preset(presets[p])->find(name)->config;
        for (std::size_t k = 0; k < seqs.size() && (kFull || k < 3); ++k) {
          const std::string diff = compare_paths(frames_of(seqs[k].detections, id), config);
          ASSERT_EQ(diff, "") << dir.filename() << " " << seqs[k].name << " " << presets[p];
        }
      }
      ++set;
    }
  }
}

/// Every metric with both algorithms, at thresholds that make matches hard and easy (`all`), or at one
/// threshold each.
std::vector<TrackerConfig> metric_configs(bool all) {
  std::vector<TrackerConfig> out;
  const std::vector<std::pair<AffinityMetric, std::vector<double>>> thresholds{
      {AffinityMetric::kIou3d, {0.01, 0.3}},        {AffinityMetric::kIouBev, {0.01, 0.5}},
      {AffinityMetric::kGiou3d, {-0.2, -0.7, 0.3}}, {AffinityMetric::kGiouBev, {-0.5, 0.1}},
      {AffinityMetric::kDist3d, {1.0, 4.0}},        {AffinityMetric::kDistBev, {2.0}},
      {AffinityMetric::kMahalanobis, {3.0, 11.0}}};
  for (const auto& [metric, values] : thresholds) {
    for (std::size_t k = 0; k < (all ? values.size() : 1); ++k) {
      const double t = values[k];
      for (const MatchAlgorithm a : {MatchAlgorithm::kHungarian, MatchAlgorithm::kGreedy}) {
        TrackerConfig c;
        c.metric = metric;
        c.threshold = t;
        c.algorithm = a;
        c.max_age = 3;
        out.push_back(c);
      }
    }
  }
  return out;
}

TEST(SparseAssociation, EqualsTheFullMatrixOnSyntheticDenseScenes) {
  // Packed: 300 cars on one road (boxes on top of each other, a dozen overlaps each); tiled: 600 cars
  // over 6 roads side by side (the benchmark's constant density).
  for (const int tiles : {1, 6}) {
    sim::ScenarioOptions o;
    o.sequences = 1;
    o.frames = kFull ? 15 : 6;
    o.cars = kFull ? (tiles == 1 ? 300 : 600) : (tiles == 1 ? 80 : 150);
    o.tiles = tiles;
    o.pedestrians = 0;
    o.crossing_pairs = 0;
    o.cyclists = 0;
    o.false_positives_per_frame = 5;
    const Frames frames = frames_of(sim::simulate(o).front().detections, 2);
    for (const TrackerConfig& c : metric_configs(false)) {
      EXPECT_EQ(compare_paths(frames, c), "")
          << tiles << " tiles, " << to_string(c.metric) << " " << c.threshold << " " << to_string(c.algorithm);
    }
  }
}

/// Boxes of every shape (slivers, squares, tall and flat), scattered so that many pairs sit near each
/// gate's edge, moving at random so that tracks coast, die and are reborn; with `scores`, each detection
/// scores in [0, 1) (else the default).
Frames random_scene(std::mt19937& rng, bool scores) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double spread = 4.0 + 30.0 * u(rng);
  const int objects = 5 + static_cast<int>(rng() % 40);
  std::vector<Box3D> boxes(static_cast<std::size_t>(objects));
  std::vector<std::array<double, 2>> velocity(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    Box3D& b = boxes[i];
    b = {spread * u(rng),    1.6 + 0.5 * u(rng), spread * u(rng),   6.3 * u(rng) - 3.15,
         0.1 + 6.0 * u(rng), 0.1 + 3.0 * u(rng), 0.2 + 3.0 * u(rng)};
    velocity[i] = {u(rng) - 0.5, u(rng) - 0.5};
  }
  Frames frames(12);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      if (u(rng) < 0.2) continue;  // missed
      Detection d;
      d.box = boxes[i];
      d.box.x += velocity[i][0] * static_cast<double>(f) + 0.3 * (u(rng) - 0.5);
      d.box.z += velocity[i][1] * static_cast<double>(f) + 0.3 * (u(rng) - 0.5);
      d.box.yaw += 0.2 * (u(rng) - 0.5);
      d.tag = static_cast<std::int64_t>(i);
      if (scores) d.score = u(rng);
      frames[f].push_back(d);
    }
  }
  return frames;
}

TEST(SparseAssociation, EqualsTheFullMatrixOnRandomScenesAroundTheGates) {
  std::mt19937 rng(5);
  for (int scene = 0; scene < (kFull ? 40 : 3); ++scene) {
    const Frames frames = random_scene(rng, false);
    for (const TrackerConfig& c : metric_configs(true)) {
      ASSERT_EQ(compare_paths(frames, c), "")
          << "scene " << scene << ", " << to_string(c.metric) << " " << c.threshold << " " << to_string(c.algorithm);
    }
  }
}

TEST(SparseAssociation, TheSecondStageEqualsItsFullBlock) {
  // Two stages (SimpleTrack's): the detections scoring below two_stage_score only extend the tracks the
  // first stage left unmatched. Sparse, that block is a frame of its own matched on its candidate pairs;
  // dense, it is scored whole. Every metric, both algorithms, a low and a high score split.
  std::mt19937 rng(17);
  int second_stage_matches = 0;
  for (int scene = 0; scene < (kFull ? 30 : 3); ++scene) {
    const Frames frames = random_scene(rng, true);
    for (TrackerConfig c : metric_configs(false)) {
      for (const double split : {0.3, 0.7}) {
        c.two_stage_score = split;
        ASSERT_EQ(compare_paths(frames, c), "") << "scene " << scene << ", " << to_string(c.metric) << " "
                                                << c.threshold << " " << to_string(c.algorithm) << " split " << split;
      }
    }
    // The second stage is reached: some low-score detection extends a track.
    TrackerConfig c;
    c.metric = AffinityMetric::kGiou3d;
    c.threshold = -0.5;
    c.two_stage_score = 0.7;
    c.min_hits = 1;
    Tracker t(c);
    for (const auto& frame : frames) {
      for (const Track& k : t.update(frame)) {
        if (k.time_since_update == 0 && k.detection.score < 0.7) ++second_stage_matches;
      }
    }
  }
  EXPECT_GT(second_stage_matches, 50);
}

TEST(BevGrid, FindsEveryPointWithinTheRadius) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BevGrid grid;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = static_cast<int>(rng() % 200);
    const double scale = trial % 3 == 0 ? 1e-3 : trial % 3 == 1 ? 50.0 : 1e5;
    std::vector<double> x(static_cast<std::size_t>(n)), z(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      x[i] = scale * u(rng);
      z[i] = trial % 7 == 0 ? 3.0 : scale * u(rng);  // all on one line now and then
    }
    grid.build(x, z, scale * (0.01 + std::abs(u(rng))));
    for (int q = 0; q < 20; ++q) {
      const double qx = 1.2 * scale * u(rng), qz = 1.2 * scale * u(rng), r = scale * std::abs(u(rng));
      std::vector<int> seen(static_cast<std::size_t>(n), 0);
      grid.for_each_near(qx, qz, r, [&](int i) { ++seen[static_cast<std::size_t>(i)]; });
      for (int i = 0; i < n; ++i) {
        ASSERT_LE(seen[i], 1) << "point listed twice";
        const double dx = x[i] - qx, dz = z[i] - qz;
        if (dx * dx + dz * dz <= r * r) {
          ASSERT_EQ(seen[i], 1) << "trial " << trial << " point " << i << " missed";
        }
      }
    }
  }
}

TEST(BevGrid, EmptyAndFarQueries) {
  BevGrid grid;
  int calls = 0;
  grid.build({}, {}, 1.0);
  grid.for_each_near(0.0, 0.0, 10.0, [&](int) { ++calls; });
  EXPECT_EQ(calls, 0);
  const std::vector<double> x{0.0, 1.0}, z{0.0, 1.0};
  grid.build(x, z, 0.5);
  grid.for_each_near(1e6, -1e6, 1.0, [&](int) { ++calls; });  // may visit an edge cell, never misses
  grid.for_each_near(0.0, 0.0, 0.0, [&](int i) { calls += i == 0 ? 100 : 0; });
  EXPECT_GE(calls, 100);
}

}  // namespace
}  // namespace mot3d
