#include "mot3d/eval/nuscenes_protocol.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace mot3d::eval {
namespace {

TEST(NuscenesProtocol, MotarByHand) {
  // P = 100 objects, 80 matches, 20 misses, 2 switches, 10 FP: r = 0.8,
  // MOTAR = 1 - (20 + 2 + 10 - 0.2 * 100) / (0.8 * 100) = 1 - 12 / 80.
  EXPECT_DOUBLE_EQ(motar(80, 20, 2, 10, 100), 1.0 - 12.0 / 80.0);
  // The (1 - r) P misses that a recall of r allows cost nothing: a perfect tracker at r = 0.5.
  EXPECT_DOUBLE_EQ(motar(50, 50, 0, 0, 100), 1.0);
  EXPECT_DOUBLE_EQ(motar(10, 10, 0, 500, 20), 0.0);  // clipped at 0
  EXPECT_TRUE(std::isnan(motar(0, 100, 0, 3, 100)));
}

TEST(NuscenesProtocol, InterpolationFollowsNumpy) {
  const std::vector<double> xp{0.1, 0.2, 0.4}, fp{0.9, 0.7, 0.3};
  EXPECT_DOUBLE_EQ(interp(0.05, xp, fp, 0.0), 0.9);  // left of the data: the first value
  EXPECT_DOUBLE_EQ(interp(0.15, xp, fp, 0.0), 0.8);
  EXPECT_DOUBLE_EQ(interp(0.3, xp, fp, 0.0), 0.5);
  EXPECT_DOUBLE_EQ(interp(0.4, xp, fp, 0.0), 0.3);
  EXPECT_DOUBLE_EQ(interp(0.5, xp, fp, 0.0), 0.0);  // right of the data: `right`
}

TEST(NuscenesProtocol, RecallGridIsLinspaceFromTenPercent) {
  // 8 TPs of 10 GT, scores 0.8 .. 0.1: recall reaches 0.8; grid points above it are not reached.
  std::vector<double> scores{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8};
  const auto grid = nuscenes_recall_grid(scores, 10, NuscenesOptions{});
  ASSERT_EQ(grid.size(), 40u);  // the devkit's np.linspace(0.1, 1, 40).round(12)
  EXPECT_DOUBLE_EQ(grid.front().recall_target, 0.1);
  EXPECT_DOUBLE_EQ(grid.back().recall_target, 1.0);
  int reached = 0;
  for (const auto& p : grid) reached += p.reached;
  EXPECT_EQ(reached, 31);  // 0.1 + k 0.9 / 39 <= 0.8 for k = 0 .. 30
  // recall 0.1 is the first TP's: its score exactly; 0.1 + 0.9 / 39 lies between 0.1 (0.8) and 0.2 (0.7).
  EXPECT_DOUBLE_EQ(grid.front().threshold, 0.8);
  EXPECT_NEAR(grid[1].threshold, 0.8 - 0.9 / 39 / 0.1 * 0.1, 1e-9);
  EXPECT_TRUE(std::isnan(grid.back().threshold));
}

io::KittiObject obj(int frame, std::int64_t id, double x, double z, double score = 1.0) {
  io::KittiObject o;
  o.frame = frame;
  o.track_id = id;
  o.type = "Car";
  o.box = Box3D{x, 1.6, z, 0.0, 4.0, 1.8, 1.5};
  o.bbox_2d = {100, 100, 200, 200};
  o.score = score;
  return o;
}

TEST(NuscenesProtocol, PerfectTrackingAndASwitch) {
  EvalSequence s;
  s.name = "0000";
  s.n_frames = 101;
  for (int f = 0; f < 100; ++f) {
    s.ground_truth.push_back(obj(f, 0, 0, 10 + 0.1 * f));
    s.tracks.push_back(obj(f, f < 50 ? 5 : 6, 0.5, 10 + 0.1 * f));  // 0.5 m off; new ID halfway
  }
  const NuscenesResult r = evaluate_nuscenes({s}, eval_class("car"));
  ASSERT_TRUE(r.has_ground_truth);
  EXPECT_EQ(r.best.switches, 1);
  EXPECT_EQ(r.best.matches, 99);
  EXPECT_EQ(r.best.FP, 0);
  EXPECT_NEAR(r.best.MOTP_m, 0.5, 1e-12);
  EXPECT_NEAR(r.best.MOTA, 0.99, 1e-12);
  // Scores are all 1, so every reached point keeps every track: MOTAR = 1 - (1 - 0.01 * 100) / 99 at r = 0.99.
  EXPECT_NEAR(r.best.MOTAR, 1.0 - (1.0 - 0.01 * 100) / 99.0, 1e-12);
  // 39 of the 40 points are reached (r <= 0.99); the last counts 0 (AMOTA) and 2 m (AMOTP).
  EXPECT_NEAR(r.AMOTA, 39.0 * r.best.MOTAR / 40.0, 1e-12);
  EXPECT_NEAR(r.AMOTP_m, (39 * 0.5 + 2.0) / 40.0, 1e-12);
}

TEST(NuscenesProtocol, DistanceThresholdDecidesMatches) {
  EvalSequence s;
  s.name = "0000";
  s.n_frames = 2;
  s.ground_truth.push_back(obj(0, 0, 0, 10));
  s.tracks.push_back(obj(0, 5, 2.5, 10));
  NuscenesOptions o;
  EXPECT_EQ(evaluate_nuscenes({s}, eval_class("car"), o).points.front().reached, false);
  o.distance_threshold_m = 3.0;
  const auto r = evaluate_nuscenes({s}, eval_class("car"), o);
  EXPECT_TRUE(r.points.front().reached);
  EXPECT_EQ(r.best.matches, 1);
}

}  // namespace
}  // namespace mot3d::eval
