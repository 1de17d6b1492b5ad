// The offline mode's smoother (track/smoother.hpp): a Rauch-Tung-Striebel pass over a finished track.

#include "mot3d/track/smoother.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "mot3d/track/tracker.hpp"

namespace mot3d {
namespace {

// A car driving 1 m a frame along z, seen with a deterministic +-0.4 m error along x.
std::vector<SmootherFrame> noisy_drive(int n) {
  std::vector<SmootherFrame> frames(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    frames[static_cast<std::size_t>(k)].measurement = Eigen::Vector3d(k % 2 == 0 ? 0.4 : -0.4, 1.6, 20.0 + k);
  }
  return frames;
}

TEST(Smoother, ItsLastFrameIsTheFiltersAndEveryEarlierOneUsesTheLaterDetections) {
  const std::vector<SmootherFrame> frames = noisy_drive(30);
  const std::vector<Eigen::Vector3d> smoothed = smooth_centres(frames, MotionNoise{});
  ASSERT_EQ(smoothed.size(), frames.size());
  // The tracker's own filter on the same detections (min_hits 1 reports each frame's estimate).
  TrackerConfig config;
  config.min_hits = 1;
  Tracker tracker(config);
  std::vector<double> filtered_x;
  for (const SmootherFrame& f : frames) {
    Detection d;
    d.box = Box3D{f.measurement->x(), f.measurement->y(), f.measurement->z(), 0.0, 4.0, 1.8, 1.5};
    filtered_x.push_back(tracker.update(std::vector<Detection>{d})[0].box.x);
  }
  EXPECT_NEAR(smoothed.back().x(), filtered_x.back(), 1e-9);
  EXPECT_NEAR(smoothed.back().z(), tracker.live_tracks()[0].box.z, 1e-9);
  // In the middle of the track the smoother averages the zig-zag out far better than the filter.
  double smoothed_error = 0.0, filtered_error = 0.0;
  for (std::size_t k = 5; k < 25; ++k) {
    smoothed_error += std::abs(smoothed[k].x());
    filtered_error += std::abs(filtered_x[k]);
  }
  EXPECT_LT(smoothed_error, 0.5 * filtered_error);
}

TEST(Smoother, CoastingFramesAreBridgedByTheDetectionsOnBothSides) {
  std::vector<SmootherFrame> frames(11);
  for (int k : {0, 1, 2, 3, 7, 8, 9, 10}) frames[static_cast<std::size_t>(k)].measurement = Eigen::Vector3d(0, 0, k);
  const std::vector<Eigen::Vector3d> s = smooth_centres(frames, MotionNoise{});
  for (int k = 4; k < 7; ++k) EXPECT_NEAR(s[static_cast<std::size_t>(k)].z(), k, 0.05) << k;
}

TEST(Smoother, TheEgosMotionIsPartOfTheTransition) {
  // A car standing still in the world, seen from an ego turning 0.1 rad and driving 2 m a frame: in each
  // frame's coordinates the detections move, in the world they do not, so the smoothed centres are the
  // exact detections.
  RigidTransform step;
  step.rotation = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  step.translation = Eigen::Vector3d(0.0, 0.0, -2.0);
  std::vector<SmootherFrame> frames(12);
  Eigen::Vector3d p(3.0, 1.6, 40.0);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    if (k > 0) {
      p = step.apply(p);
      frames[k].ego_motion = step;
    }
    frames[k].measurement = p;
  }
  const std::vector<Eigen::Vector3d> s = smooth_centres(frames, MotionNoise{});
  for (std::size_t k = 0; k < frames.size(); ++k) EXPECT_LT((s[k] - *frames[k].measurement).norm(), 1e-6) << k;
}

TEST(Smoother, RefusesWhatItCannotSmooth) {
  std::vector<SmootherFrame> frames(3);
  EXPECT_THROW((void)smooth_centres(frames, MotionNoise{}), std::invalid_argument);  // no birth detection
  frames[0].measurement = Eigen::Vector3d::Zero();
  frames[1].step = 0.0;
  EXPECT_THROW((void)smooth_centres(frames, MotionNoise{}), std::invalid_argument);
  EXPECT_TRUE(smooth_centres({}, MotionNoise{}).empty());
  TrackerConfig c;
  c.offline_smoothing = true;
  c.motion_model = MotionModel::kConstantTurnRate;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

}  // namespace
}  // namespace mot3d
