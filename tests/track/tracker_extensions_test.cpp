// The tracker's settings beyond AB3DMOT (TrackerConfig's second half), each rule on hand-made frames.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <unordered_set>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "alloc_counter.hpp"
#include "mot3d/filter/kalman_filter.hpp"
#include "mot3d/filter/motion_model.hpp"
#include "mot3d/geometry/overlap.hpp"
#include "mot3d/track/tracker.hpp"

namespace mot3d {
namespace {

Detection car_at(double x, double z, double score = 0.9, double yaw = 0.0) {
  Detection d;
  d.box = Box3D{x, 1.6, z, yaw, 4.0, 1.8, 1.5};
  d.score = score;
  return d;
}

FrameContext at(double seconds) {
  FrameContext c;
  c.timestamp = seconds;
  return c;
}

FrameContext moved(const RigidTransform& ego_motion) {
  FrameContext c;
  c.ego_motion = ego_motion;
  return c;
}

TrackerConfig reporting_at_once() {
  TrackerConfig c;
  c.min_hits = 1;
  return c;
}

TEST(ScoreFloor, DetectionsBelowItStartNothing) {
  TrackerConfig c = reporting_at_once();
  c.score_floor = 0.5;
  Tracker t(c);
  const std::vector<Detection> dets{car_at(0, 20, 0.3), car_at(10, 20, 0.5)};
  const auto out = t.update(dets);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].box.x, 10.0);
  EXPECT_EQ(t.live_tracks().size(), 1u);
}

TEST(Nms, TheWeakerOfTwoOverlappingDetectionsIsDropped) {
  TrackerConfig c = reporting_at_once();
  c.nms_threshold = 0.5;
  Tracker t(c);
  // 0.2 m apart along the length: BEV IoU 3.8 / 4.2 = 0.905. The third is 10 m away.
  const std::vector<Detection> dets{car_at(0.2, 20, 0.6), car_at(0, 20, 0.8), car_at(10, 20, 0.1)};
  const auto out = t.update(dets);
  ASSERT_EQ(out.size(), 2u);
  std::vector<double> scores;
  for (const Track& k : out) scores.push_back(k.score);
  std::sort(scores.begin(), scores.end());
  EXPECT_EQ(scores, (std::vector<double>{0.1, 0.8}));
}

TEST(Nms, ATieKeepsTheEarlierAndABarelyTouchingPairSurvives) {
  TrackerConfig c = reporting_at_once();
  c.nms_threshold = 0.5;
  Tracker t(c);
  // Equal scores: the first one stays. Then a pair 3 m apart along the length: IoU 1/7 < 0.5, both stay.
  std::vector<Detection> dets{car_at(0.2, 20, 0.7), car_at(0, 20, 0.7)};
  dets[0].tag = 1;
  dets[1].tag = 2;
  auto out = t.update(dets);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].detection.tag, 1);
  Tracker u(c);
  const std::vector<Detection> apart{car_at(0, 20, 0.7), car_at(3, 20, 0.6)};
  EXPECT_EQ(u.update(apart).size(), 2u);
}

// The grid-based suppression against the rule written out over every pair: a crowd of 800 boxes of mixed
// sizes, headings and scores (ties included), many overlapping and a third with a near copy, at several
// thresholds.
TEST(Nms, KeepsWhatTestingEveryPairKeeps) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Detection> dets;
  for (int i = 0; i < 600; ++i) {
    Detection d = car_at(25 * u(rng), 25 * u(rng), std::round(10 * u(rng)) / 10, 6.3 * u(rng));
    d.box.l = 0.3 + 5 * u(rng);
    d.box.w = 0.3 + 2 * u(rng);
    d.tag = static_cast<std::int64_t>(dets.size());
    dets.push_back(d);
    if (i % 3 == 0) {  // a near copy, as a detector without NMS gives: IoU about 0.8
      d.box.x += 0.05 * d.box.l;
      d.score = std::round(10 * u(rng)) / 10;
      d.tag = static_cast<std::int64_t>(dets.size());
      dets.push_back(d);
    }
  }
  for (const double threshold : {0.05, 0.3, 0.7}) {
    std::vector<int> order(dets.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return dets[a].score > dets[b].score || (dets[a].score == dets[b].score && a < b); });
    std::vector<char> keep(dets.size(), 1);
    for (std::size_t i = 0; i < order.size(); ++i) {
      if (!keep[order[i]]) continue;
      for (std::size_t k = i + 1; k < order.size(); ++k) {
        if (iou_bev(dets[order[i]].box, dets[order[k]].box) > threshold) keep[order[k]] = 0;
      }
    }
    std::vector<int> expected;
    for (std::size_t i = 0; i < dets.size(); ++i) {
      if (keep[i]) expected.push_back(static_cast<int>(i));
    }
    TrackerConfig c = reporting_at_once();
    c.nms_threshold = threshold;
    Tracker t(c);
    std::vector<int> kept;
    for (const Track& k : t.update(dets)) kept.push_back(static_cast<int>(k.detection.tag));
    std::sort(kept.begin(), kept.end());
    EXPECT_EQ(kept, expected) << "threshold " << threshold;
    EXPECT_LT(expected.size(), dets.size() * 9 / 10) << "the crowd should overlap at " << threshold;
  }
}

TEST(Nms, ScaledFootprintsSuppressNearDuplicateSmallBoxes) {
  // Two pedestrian-sized boxes (0.8 x 0.6 m) whose footprints are 0.1 m apart: BEV IoU 0, both kept. Scaled
  // by 2 (1.6 x 1.2 m, centres 0.9 m apart) they overlap by 0.7 x 1.2 m: IoU 0.84 / 3.0 = 0.28 > 0.2.
  const auto ped = [](double x, double score) {
    Detection d = car_at(x, 10, score);
    d.box.l = 0.8;
    d.box.w = 0.6;
    d.box.h = 1.7;
    return d;
  };
  const std::vector<Detection> dets{ped(0.0, 0.5), ped(0.9, 0.9)};
  TrackerConfig c = reporting_at_once();
  c.nms_threshold = 0.2;
  EXPECT_EQ(Tracker(c).update(dets).size(), 2u);
  c.nms_scale = 2.0;
  Tracker scaled(c);
  const auto out = scaled.update(dets);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].score, 0.9);
  EXPECT_EQ(out[0].box.l, 0.8);  // the track keeps the detection's own size
  c.nms_scale = 0.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

TEST(SizeWindow, ATrackReportsTheMedianSizeOfItsLastMatchesWhileItsFilterIsUntouched) {
  // One car seen with lengths 4.0, 6.0 (a bad box) and 4.2: with a window of 3 it reports 4.0, 5.0 (the
  // mean of the middle two of two), then 4.2; without, the filter's estimate, pulled towards 6.
  TrackerConfig c = reporting_at_once();
  c.size_window = 3;
  Tracker smoothed(c), plain(reporting_at_once());
  std::vector<double> lengths, filtered;
  for (const double l : {4.0, 6.0, 4.2}) {
    Detection d = car_at(0, 20);
    d.box.l = l;
    lengths.push_back(smoothed.update(std::vector<Detection>{d})[0].box.l);
    filtered.push_back(plain.update(std::vector<Detection>{d})[0].box.l);
  }
  EXPECT_EQ(lengths, (std::vector<double>{4.0, 5.0, 4.2}));
  EXPECT_GT(filtered[2], 4.4);
  EXPECT_EQ(smoothed.state(0), plain.state(0));  // the filter sees the detections as before
  // Coasting: the window stays, the centre follows the prediction.
  const Track coasting = smoothed.update({})[0];
  EXPECT_EQ(coasting.box.l, 4.2);
  EXPECT_EQ(coasting.box.z, plain.update({})[0].box.z);
  c.size_window = kMaxSizeWindow + 1;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.size_window = 0;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

TEST(AlignedOverlap, HeadingsAreSetAsideAndSparseEqualsDense) {
  // A track whose detection turns by 90 degrees in place (a 4 x 1.8 x 1.5 m car): IoU 4.86 / 16.74 = 0.29,
  // the hull an octagon of 16 - 4 x 0.605 m^2, GIoU 3D 0.29 - (20.37 - 16.74) / 20.37 = 0.11, so a threshold
  // of 0.2 loses it; aligned, both footprints are the same rectangle and the GIoU is 1.
  TrackerConfig c = reporting_at_once();
  c.metric = AffinityMetric::kGiou3d;
  c.threshold = 0.2;
  for (const bool aligned : {false, true}) {
    c.aligned_overlap = aligned;
    Tracker t(c);
    (void)t.update(std::vector<Detection>{car_at(0, 20, 0.9, 0.0)});
    const auto out = t.update(std::vector<Detection>{car_at(0, 20, 0.9, std::numbers::pi / 2)});
    std::set<std::int64_t> ids;
    for (const Track& k : out) ids.insert(k.id);
    EXPECT_EQ(ids.size(), aligned ? 1u : 2u) << aligned;
  }
  // A crowded frame sequence: the sparse candidate pairs give the dense matrix's tracks.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-15.0, 15.0), yaw(-3.1, 3.1);
  c.threshold = -0.3;
  TrackerConfig dense = c;
  dense.association = Association::kDense;
  Tracker a(c), b(dense);
  std::vector<Detection> dets;
  for (int k = 0; k < 40; ++k) dets.push_back(car_at(u(rng), 30 + u(rng), 0.9, yaw(rng)));
  for (int f = 0; f < 10; ++f) {
    for (Detection& d : dets) {
      d.box.x += 0.3 * (u(rng) / 15.0);
      d.box.yaw = yaw(rng);
    }
    const auto ra = a.update(dets);
    const std::vector<Track> copy(ra.begin(), ra.end());
    const auto rb = b.update(dets);
    ASSERT_EQ(copy.size(), rb.size());
    for (std::size_t k = 0; k < copy.size(); ++k) EXPECT_EQ(copy[k].id, rb[k].id);
  }
}

TEST(HeadingWindow, ATrackReportsTheMeanHeadingOfItsLastMatchesABackToFrontOneIncluded) {
  // Headings 0.2, 0 and 0.2 + pi (seen back to front): with a window of 3 the track reports their mean
  // modulo pi, 0.4 / 3, in the direction its filter points (the last detection flipped it, so 0.4 / 3 - pi);
  // its filter is that of a tracker without the window.
  TrackerConfig c = reporting_at_once();
  c.heading_window = 3;
  Tracker smoothed(c), plain(reporting_at_once());
  double reported = 0.0;
  for (const double yaw : {0.2, 0.0, 0.2 + std::numbers::pi}) {
    const std::vector<Detection> d{car_at(0, 20, 0.9, yaw)};
    reported = smoothed.update(d)[0].box.yaw;
    (void)plain.update(d);
  }
  EXPECT_NEAR(reported, 0.4 / 3.0 - std::numbers::pi, 1e-12);
  EXPECT_LT(std::abs(wrap_angle(plain.live_tracks()[0].box.yaw - reported)), std::numbers::pi / 2);
  EXPECT_EQ(smoothed.state(0), plain.state(0));
  EXPECT_NE(plain.live_tracks()[0].box.yaw, reported);
  c.heading_window = 0;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

TEST(RoGdiou, TracksByItAndValidatesItsThresholdAgainstItsWeights) {
  // A car driving 1 m a frame keeps one ID under ro_gdiou_bev at 0; a car 10 m on (Ro-GDIoU about -1.6)
  // starts a new one.
  TrackerConfig c = reporting_at_once();
  c.metric = AffinityMetric::kRoGdiouBev;
  c.threshold = 0.0;
  Tracker t(c);
  std::set<std::int64_t> ids;
  for (int f = 0; f < 5; ++f) {
    for (const Track& k : t.update(std::vector<Detection>{car_at(0, 20 + f)})) ids.insert(k.id);
  }
  EXPECT_EQ(ids.size(), 1u);
  (void)t.update(std::vector<Detection>{car_at(0, 40)});
  EXPECT_EQ(t.next_id(), 3);
  c.threshold = -2.0;  // the floor with weights 1 and 1: no pair could fail it
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.ro_gdiou_area_weight = 2.0;
  EXPECT_NO_THROW(validate(c));
  c.ro_gdiou_centre_weight = -1.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

TEST(TwoStage, ALowScoreDetectionKeepsATrackAliveButStartsNone) {
  TrackerConfig c = reporting_at_once();
  c.two_stage_score = 0.5;
  Tracker t(c);
  const std::vector<Detection> first{car_at(0, 20, 0.9)};
  const std::int64_t id = t.update(first)[0].id;
  // The confident car is gone; a weak detection where it stands, and a weak one far away.
  const std::vector<Detection> weak{car_at(30, 20, 0.2), car_at(0.1, 20, 0.3)};
  const auto out = t.update(weak);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, id);
  EXPECT_EQ(out[0].time_since_update, 0);
  EXPECT_EQ(out[0].score, 0.3);
  EXPECT_EQ(t.live_tracks().size(), 1u);
}

TEST(TwoStage, ConfidentDetectionsAreMatchedFirst) {
  // One track, and two detections on it: one stage (Hungarian on 3D IoU) takes the closer weak one; two
  // stages give it to the confident one, and the weak one, left over, starts nothing.
  TrackerConfig c = reporting_at_once();
  const std::vector<Detection> first{car_at(0, 20, 0.9)};
  const std::vector<Detection> next{car_at(0.05, 20, 0.2), car_at(0.6, 20, 0.9)};
  Tracker one(c);
  one.update(first);
  const auto a = one.update(next);
  ASSERT_EQ(a.size(), 2u);  // the confident one starts a track
  c.two_stage_score = 0.5;
  Tracker two(c);
  two.update(first);
  const auto b = two.update(next);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].detection.score, 0.9);
}

TEST(ConfidenceLifeCycle, ACoastingTrackFadesIsHiddenThenDies) {
  TrackerConfig c = reporting_at_once();
  c.max_age = 100;
  c.score_decay = 0.3;
  c.min_report_score = 0.5;
  c.min_track_score = 0.2;
  Tracker t(c);
  const std::vector<Detection> first{car_at(0, 20, 0.9)};
  ASSERT_EQ(t.update(first).size(), 1u);
  auto out = t.update({});  // 0.6: reported, coasting
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].score, 0.6, 1e-12);
  EXPECT_EQ(out[0].status, TrackStatus::kCoasting);
  EXPECT_TRUE(t.update({}).empty());  // 0.3: alive, not reported
  ASSERT_EQ(t.live_tracks().size(), 1u);
  EXPECT_TRUE(t.update({}).empty());  // 0.0: below 0.2, dead
  EXPECT_TRUE(t.live_tracks().empty());
}

TEST(ConfidenceLifeCycle, AMatchRestoresTheDetectionsScore) {
  TrackerConfig c = reporting_at_once();
  c.max_age = 5;
  c.score_decay = 0.25;
  Tracker t(c);
  const std::vector<Detection> d{car_at(0, 20, 0.9)};
  t.update(d);
  EXPECT_NEAR(t.update({})[0].score, 0.65, 1e-12);
  const std::vector<Detection> again{car_at(0, 20, 0.7)};
  EXPECT_EQ(t.update(again)[0].score, 0.7);
}

TEST(DetectionVelocity, ATrackStartsWithTheDetectorsVelocity) {
  TrackerConfig c = reporting_at_once();
  c.detection_velocity = true;
  c.velocity_variance = 0.01;
  Tracker t(c);
  Detection d = car_at(0, 20);
  d.velocity = Eigen::Vector2d(10.0, -5.0);  // m/s; frame_period 0.1 s: (1, -0.5) m a frame
  const std::vector<Detection> dets{d};
  const auto out = t.update(dets);
  EXPECT_EQ(out[0].velocity.x(), 1.0);
  EXPECT_EQ(out[0].velocity.z(), -0.5);
  const auto coast = t.update({});
  ASSERT_EQ(coast.size(), 1u);
  EXPECT_DOUBLE_EQ(coast[0].box.x, 1.0);
  EXPECT_DOUBLE_EQ(coast[0].box.z, 19.5);
  // Off, the velocity is ignored: the track starts still.
  Tracker plain(reporting_at_once());
  EXPECT_EQ(plain.update(dets)[0].velocity.x(), 0.0);
}

TEST(DetectionVelocity, EachUpdateFusesItAsAMeasurement) {
  // A car standing still whose detector says 5 m/s: after the update the velocity lies between the box's
  // evidence (0) and the detector's (0.5 m a frame), pulled towards the detector by its small variance.
  TrackerConfig c = reporting_at_once();
  c.detection_velocity = true;
  c.velocity_variance = 1e-4;
  Tracker t(c);
  const std::vector<Detection> still{car_at(0, 20)};
  t.update(still);
  Detection d = car_at(0, 20);
  d.velocity = Eigen::Vector2d(5.0, 0.0);
  const std::vector<Detection> dets{d};
  const double vx = t.update(dets)[0].velocity.x();
  EXPECT_GT(vx, 0.45);
  EXPECT_LT(vx, 0.5);
  Tracker without(reporting_at_once());
  without.update(still);
  EXPECT_EQ(without.update(dets)[0].velocity.x(), 0.0);
}

TEST(DetectionVelocity, ANonFiniteVelocityIsRefused) {
  Tracker t(reporting_at_once());
  Detection d = car_at(0, 20);
  d.velocity = Eigen::Vector2d(std::nan(""), 0.0);
  const std::vector<Detection> dets{d};
  EXPECT_THROW(t.update(dets), std::invalid_argument);
  EXPECT_EQ(t.frame_count(), 0);
}

TEST(TimeAware, APredictionSpansTheRealTimeStep) {
  TrackerConfig c = reporting_at_once();
  c.detection_velocity = true;
  c.time_aware = true;
  c.frame_period = 0.5;
  Tracker t(c);
  Detection d = car_at(0, 20);
  d.velocity = Eigen::Vector2d(2.0, 0.0);  // 1 m a step
  const std::vector<Detection> dets{d};
  t.update(dets, at(10.0));
  // 0.75 s later: 1.5 steps, 1.5 m.
  const auto out = t.update({}, at(10.75));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_DOUBLE_EQ(out[0].box.x, 1.5);
  // Without time_aware the same frame is one step.
  c.time_aware = false;
  Tracker u(c);
  u.update(dets, at(10.0));
  EXPECT_DOUBLE_EQ(u.update({}, at(10.75))[0].box.x, 1.0);
}

TEST(TimeAware, TimeMustMoveForward) {
  TrackerConfig c = reporting_at_once();
  c.time_aware = true;
  Tracker t(c);
  const std::vector<Detection> dets{car_at(0, 20)};
  t.update(dets, at(1.0));
  EXPECT_THROW(t.update(dets, at(1.0)), std::invalid_argument);
  EXPECT_THROW(t.update(dets, at(std::nan(""))), std::invalid_argument);
  EXPECT_EQ(t.frame_count(), 1);
  EXPECT_NO_THROW(t.update(dets, at(1.1)));
}

/// current_from_previous for an ego that drives `forward` metres along its z axis and turns by `yaw`
/// about its y axis (KITTI's camera: y down, so a positive rotation turns left as seen from above).
RigidTransform ego_step(double forward, double yaw) {
  RigidTransform world_from_previous;  // the previous frame is the world
  RigidTransform world_from_current;
  world_from_current.rotation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  world_from_current.translation = Eigen::Vector3d(0, 0, forward);
  return world_from_current.inverse() * world_from_previous;
}

TEST(EgoMotion, AStandingCarKeepsItsIdWhileTheEgoTurns) {
  // A car standing 25 m ahead; the ego turns 20 degrees a frame. In the sensor's frame the car sweeps
  // 8.7 m a frame: without the ego's motion each frame is a new track, with it one track all along.
  const RigidTransform step = ego_step(1.0, 20.0 * std::numbers::pi / 180.0);
  Box3D car{0.0, 1.6, 25.0, 0.3, 4.0, 1.8, 1.5};
  std::vector<std::vector<Detection>> frames;
  for (int f = 0; f < 5; ++f) {
    Detection d;
    d.box = car;
    d.score = 0.9;
    frames.push_back({d});
    car = transform_box(step, car);
  }
  Tracker with(reporting_at_once()), without(reporting_at_once());
  std::vector<std::int64_t> ids_with, ids_without;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    FrameContext ctx;
    if (f > 0) ctx.ego_motion = step;
    for (const Track& k : with.update(frames[f], ctx)) {
      if (k.time_since_update == 0) ids_with.push_back(k.id);
    }
    for (const Track& k : without.update(frames[f])) {
      if (k.time_since_update == 0) ids_without.push_back(k.id);
    }
  }
  EXPECT_EQ(ids_with, (std::vector<std::int64_t>(5, 1)));
  EXPECT_EQ(ids_without, (std::vector<std::int64_t>{1, 2, 3, 4, 5}));
  // The track sits where the detection is, heading included.
  const Track& last = with.live_tracks()[0];
  EXPECT_NEAR(last.box.x, frames.back()[0].box.x, 1e-9);
  EXPECT_NEAR(last.box.z, frames.back()[0].box.z, 1e-9);
  EXPECT_NEAR(last.box.yaw, frames.back()[0].box.yaw, 1e-9);
}

TEST(EgoMotion, AMovingTracksVelocityTurnsWithTheAxes) {
  TrackerConfig c = reporting_at_once();
  c.detection_velocity = true;
  c.velocity_variance = 1e-6;
  Tracker t(c);
  Detection d = car_at(0, 20);
  d.velocity = Eigen::Vector2d(10.0, 0.0);  // 1 m a frame along x
  const std::vector<Detection> dets{d};
  t.update(dets);
  const RigidTransform turn = ego_step(0.0, std::numbers::pi / 2.0);  // a quarter turn, standing
  const auto out = t.update({}, moved(turn));
  ASSERT_EQ(out.size(), 1u);
  const Eigen::Vector3d v = turn.rotation * Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_NEAR(out[0].velocity.x(), v.x(), 1e-9);
  EXPECT_NEAR(out[0].velocity.z(), v.z(), 1e-9);
  // Predicted in the old frame to (1, 20), then moved.
  const Eigen::Vector3d p = turn.apply(Eigen::Vector3d(1.0, 1.6, 20.0));
  EXPECT_NEAR(out[0].box.x, p.x(), 1e-9);
  EXPECT_NEAR(out[0].box.z, p.z(), 1e-9);
}

TEST(EgoMotion, AnIsotropicCovarianceComesThroughATurnBitForBitAndAnotherTurns) {
  // The same noise on the three axes keeps each axis's position and velocity alike and apart, so
  // J P J^T = P exactly: the covariance is kept as it is, not scattered with the rotation's rounding (which
  // would break the pattern the structured gain and its memo serve). A detector velocity (x and z, not y)
  // breaks the symmetry, and then the covariance is turned.
  const RigidTransform turn = ego_step(0.5, 0.3);
  const auto run = [&](const TrackerConfig& c, bool turning) {
    Tracker t(c);
    for (double z : {20.0, 21.0, 22.0}) {
      Detection d = car_at(1.0, z);
      if (c.detection_velocity) d.velocity = Eigen::Vector2d(2.0, 5.0);
      (void)t.update(std::vector<Detection>{d});
    }
    (void)t.update({}, turning ? moved(turn) : FrameContext{});
    return t.covariance(0);
  };
  const TrackerConfig plain = reporting_at_once();
  const Eigen::MatrixXd turned = run(plain, true), still = run(plain, false);
  EXPECT_EQ(std::memcmp(turned.data(), still.data(), sizeof(double) * 100), 0);
  EXPECT_EQ(still(0, 2), 0.0);
  EXPECT_EQ(still(7, 9), 0.0);

  TrackerConfig with_velocity = reporting_at_once();
  with_velocity.detection_velocity = true;
  const Eigen::MatrixXd p = run(with_velocity, false), q = run(with_velocity, true);
  Eigen::MatrixXd j = Eigen::MatrixXd::Identity(10, 10);
  j.block<3, 3>(0, 0) = turn.rotation;
  j.block<3, 3>(7, 7) = turn.rotation;
  EXPECT_NE(q(7, 9), 0.0);  // vx and vz now correlated
  EXPECT_TRUE(q.isApprox(j * p * j.transpose(), 1e-12));
}

TEST(EgoMotion, ANonRigidMotionIsRefused) {
  Tracker t;
  RigidTransform bad;
  bad.rotation(0, 0) = 2.0;
  EXPECT_THROW(t.update({}, moved(bad)), std::invalid_argument);
  bad.rotation = Eigen::Matrix3d::Identity();
  bad.translation.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(t.update({}, moved(bad)), std::invalid_argument);
  EXPECT_EQ(t.frame_count(), 0);
}

TEST(CentreMotion, MovesTheCentreAloneAsTheAb3dmot2022ReleaseDoes) {
  // Two trackers fed the same frames, one with a centre motion on the third: its tracks' centres are the
  // other's moved by the map (which need not be rigid), and the heading, the velocity and the covariance
  // are the other's, bit for bit.
  Tracker moved_one(reporting_at_once()), still(reporting_at_once());
  for (double z : {20.0, 21.0}) {
    const std::vector<Detection> dets{car_at(2.0, z, 0.9, 0.3)};
    (void)moved_one.update(dets);
    (void)still.update(dets);
  }
  FrameContext c;
  c.centre_motion = AffineTransform{};
  c.centre_motion->linear = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix() * 1.001;
  c.centre_motion->translation = Eigen::Vector3d(0.5, 0.0, -1.0);
  (void)moved_one.update({}, c);
  (void)still.update({});
  ASSERT_EQ(moved_one.live_tracks().size(), 1u);
  const Eigen::VectorXd a = moved_one.state(0), b = still.state(0);
  EXPECT_TRUE(a.head<3>().isApprox(c.centre_motion->apply(b.head<3>()), 1e-15));
  EXPECT_EQ(a.tail(a.size() - 3), b.tail(b.size() - 3));
  EXPECT_EQ(moved_one.covariance(0), still.covariance(0));
  EXPECT_EQ(moved_one.live_tracks()[0].box.yaw, still.live_tracks()[0].box.yaw);
  EXPECT_DOUBLE_EQ(moved_one.live_tracks()[0].box.x, a(0));
}

TEST(CentreMotion, ANonFiniteOneOrOneWithAnEgoMotionIsRefused) {
  Tracker t(reporting_at_once());
  (void)t.update(std::vector<Detection>{car_at(0, 20)});
  FrameContext c;
  c.centre_motion = AffineTransform{};
  c.centre_motion->translation.x() = std::nan("");
  EXPECT_THROW((void)t.update({}, c), std::invalid_argument);
  c.centre_motion->translation.x() = 0.0;
  c.ego_motion = RigidTransform{};
  EXPECT_THROW((void)t.update({}, c), std::invalid_argument);
  EXPECT_EQ(t.frame_count(), 1);  // refused before anything changed
}

TEST(YawUnwrap, WithoutItTheFilterAveragesAcrossTheWrap) {
  // A track heading at 3.1 rad and a detection at -3.1 rad: 0.08 rad apart across the wrap.
  const std::vector<Detection> first{car_at(0, 20, 0.9, 3.1)};
  const std::vector<Detection> next{car_at(0, 20, 0.9, -3.1)};
  TrackerConfig c = reporting_at_once();
  c.orientation_correction = false;
  Tracker with(c);
  with.update(first);
  EXPECT_GT(std::abs(with.update(next)[0].box.yaw), 3.0);  // stays by the wrap
  c.yaw_unwrap = false;
  Tracker without(c);
  without.update(first);
  // Averaged the long way round, through 0 (the paper's row (d)): 3.1 + 11/12 (-6.2) = -2.58, half a radian off.
  EXPECT_NEAR(without.update(next)[0].box.yaw, 3.1 - 11.0 / 12.0 * 6.2, 1e-9);
}

/// A car on a circle of radius 20 m at 1 m a frame, heading along the arc (KITTI yaw: the length axis is
/// (cos yaw, -sin yaw) in x-z).
Detection on_circle(int f) {
  const double w = 0.05;  // rad a frame
  const double th = w * f;
  // x = R sin th, z = R cos th - R: moving (cos th, -sin th), heading yaw = th.
  return car_at(20.0 * std::sin(th), 40.0 + 20.0 * std::cos(th) - 20.0, 0.9, th);
}

TEST(ConstantAcceleration, ACoastingAcceleratingCarKeepsAccelerating) {
  // A car pulling away at 0.05 m per frame^2 (z = 20 + 0.025 f^2), seen for 40 frames, then coasting 5:
  // the constant-acceleration track stays with it where the constant-velocity one falls behind.
  TrackerConfig cv = reporting_at_once();
  cv.max_age = 10;
  TrackerConfig ca = cv;
  ca.motion_model = MotionModel::kConstantAcceleration;
  Tracker a(cv), b(ca);
  const auto at = [](int f) { return car_at(0, 20.0 + 0.025 * f * f); };
  for (int f = 0; f < 40; ++f) {
    const std::vector<Detection> d{at(f)};
    a.update(d);
    b.update(d);
  }
  for (int f = 40; f < 45; ++f) {
    a.update({});
    b.update({});
  }
  const double truth = at(44).box.z;
  EXPECT_LT(std::abs(b.live_tracks()[0].box.z - truth), 0.2);
  EXPECT_GT(std::abs(a.live_tracks()[0].box.z - truth), 0.8);
  // The 13-D state: the acceleration along z is the car's, the velocity its speed at frame 44.
  const Eigen::VectorXd x = b.state(0);
  ASSERT_EQ(x.size(), 13);
  EXPECT_NEAR(x(12), 0.05, 0.01);
  EXPECT_NEAR(b.live_tracks()[0].velocity.z(), 0.05 * 44, 0.2);
  ca.angular_velocity = true;
  EXPECT_THROW(validate(ca), std::invalid_argument);
  ca.angular_velocity = false;
  ca.offline_smoothing = true;
  EXPECT_THROW(validate(ca), std::invalid_argument);
}

TEST(Ctrv, ACoastingTurningCarStaysOnItsArc) {
  TrackerConfig cv = reporting_at_once();
  cv.max_age = 10;
  TrackerConfig ctrv = cv;
  ctrv.motion_model = MotionModel::kConstantTurnRate;
  Tracker a(cv), b(ctrv);
  for (int f = 0; f < 40; ++f) {
    const std::vector<Detection> d{on_circle(f)};
    a.update(d);
    b.update(d);
  }
  // Five frames without detections: the constant-velocity track runs off on the tangent.
  for (int f = 40; f < 45; ++f) {
    a.update({});
    b.update({});
  }
  const Detection truth = on_circle(44);
  const auto error = [&](const Tracker& t) {
    const Box3D& p = t.live_tracks()[0].box;
    return std::hypot(p.x - truth.box.x, p.z - truth.box.z);
  };
  EXPECT_LT(error(b), 0.3);
  EXPECT_GT(error(a), 1.0);
  // Its velocity is along the heading at the car's speed.
  EXPECT_NEAR(b.live_tracks()[0].velocity.norm(), 20.0 * 2.0 * std::sin(0.025), 0.05);
}

TEST(Ctrv, RefusesTheSettingsItCannotUse) {
  TrackerConfig c;
  c.motion_model = MotionModel::kConstantTurnRate;
  EXPECT_NO_THROW(validate(c));
  c.angular_velocity = true;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.angular_velocity = false;
  c.detection_velocity = true;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

/// The slip of a 4 m car's centre on a bend of radius 20 m: the centre, midway along a wheelbase of 3.2 m,
/// moves at this angle off the heading, sin(slip) = 1.6 / 20 (the bicycle's geometry).
const double kSlip = std::asin(1.6 / 20.0);

/// A 4 m car whose centre runs on a circle of radius 20 m (constant curvature), its speed v0 + a f metres a
/// frame: the bicycle's motion. Its direction of travel is the distance over the radius, its heading that
/// less the slip.
Detection on_curve(int f, double v0, double a) {
  const double th = (v0 * f + 0.5 * a * f * f) / 20.0;
  return car_at(20.0 * std::sin(th), 40.0 + 20.0 * std::cos(th) - 20.0, 0.9, th - kSlip);
}

/// A car turning 0.05 rad a frame whose speed grows 0.02 m a frame, 0.5 m a frame at f = 0: CTRA's motion.
/// Its position is the integral of its velocity, here by the midpoint rule on 1,000 slices a frame.
Detection turning_and_accelerating(int f) {
  double x = 0.0, z = 40.0;
  const int slices = 1000 * f;
  for (int k = 0; k < slices; ++k) {
    const double t = (k + 0.5) / 1000.0;
    const double v = 0.5 + 0.02 * t, th = 0.05 * t;
    x += v * std::cos(th) / 1000.0;
    z -= v * std::sin(th) / 1000.0;
  }
  return car_at(x, z, 0.9, 0.05 * f);
}

/// The position error of tracker t's first track against `truth` after `coast` frames without detections.
template <typename Truth>
std::vector<double> coasting_errors(const std::vector<MotionModel>& models, Truth truth, int seen, int coast) {
  std::vector<double> out;
  for (const MotionModel m : models) {
    TrackerConfig c = reporting_at_once();
    c.max_age = 10;
    c.motion_model = m;
    Tracker t(c);
    for (int f = 0; f < seen; ++f) {
      const std::vector<Detection> d{truth(f)};
      t.update(d);
    }
    for (int f = 0; f < coast; ++f) t.update({});
    const Box3D& p = t.live_tracks()[0].box;
    const Box3D& q = truth(seen + coast - 1).box;
    out.push_back(std::hypot(p.x - q.x, p.z - q.z));
  }
  return out;
}

TEST(Ctra, ACoastingTurningAcceleratingCarStaysOnItsPath) {
  // Seen for 40 frames, then five frames without detections: CTRA keeps turning and speeding up, CTRV keeps
  // turning at the last speed, the constant-velocity track runs off on the tangent.
  const std::vector<double> e = coasting_errors(
      {MotionModel::kConstantTurnRateAcceleration, MotionModel::kConstantTurnRate, MotionModel::kConstantVelocity},
      turning_and_accelerating, 40, 5);
  EXPECT_LT(e[0], 0.15);
  EXPECT_GT(e[1], 0.25);
  EXPECT_GT(e[2], 1.0);
}

TEST(Ctra, WithoutAccelerationItIsCtrv) {
  // At a constant speed CTRA learns no acceleration and follows the arc as CTRV does (its quadrature within
  // a millimetre of CTRV's closed form over the five coasting frames).
  const auto circle = [](int f) { return on_circle(f); };
  const std::vector<double> e =
      coasting_errors({MotionModel::kConstantTurnRateAcceleration, MotionModel::kConstantTurnRate}, circle, 40, 5);
  EXPECT_LT(e[0], 0.3);
  EXPECT_NEAR(e[0], e[1], 0.05);
  TrackerConfig c = reporting_at_once();
  c.motion_model = MotionModel::kConstantTurnRateAcceleration;
  Tracker t(c);
  for (int f = 0; f < 40; ++f) {
    const std::vector<Detection> d{on_circle(f)};
    t.update(d);
  }
  const Eigen::VectorXd x = t.state(0);
  ASSERT_EQ(x.size(), 11);
  EXPECT_NEAR(x(7), 20.0 * 2.0 * std::sin(0.025), 0.02);  // speed along the heading, m a frame
  EXPECT_NEAR(x(9), 0.05, 0.005);                         // turn rate, rad a frame
  EXPECT_NEAR(x(10), 0.0, 0.005);                         // acceleration
}

TEST(Bicycle, ABrakingCarOnABendKeepsItsCurvature) {
  // A car braking on a bend of radius 20 m (1 m a frame, slowing 0.015 m a frame^2), seen for 40 frames,
  // then five without detections: the bicycle turns by the distance travelled, so its turn slows with the car.
  const auto braking = [](int f) { return on_curve(f, 1.0, -0.015); };
  const std::vector<double> e = coasting_errors(
      {MotionModel::kBicycle, MotionModel::kConstantTurnRateAcceleration, MotionModel::kConstantVelocity}, braking, 40,
      5);
  EXPECT_LT(e[0], 0.15);
  EXPECT_LT(e[0], e[2]);
}

TEST(Bicycle, ItLearnsTheSteeringOfABend) {
  // The steering that turns the car's centre on the 20 m bend: tan(steering) = 2 tan(slip). The yaw is
  // measured with AB3DMOT's variance of 1 rad^2, so it takes the filter a hundred frames to learn it.
  TrackerConfig c = reporting_at_once();
  c.motion_model = MotionModel::kBicycle;
  Tracker t(c);
  for (int f = 0; f < 120; ++f) {
    const std::vector<Detection> d{on_curve(f, 0.7, 0.0)};
    t.update(d);
  }
  const Eigen::VectorXd x = t.state(0);
  ASSERT_EQ(x.size(), 11);
  EXPECT_NEAR(x(7), 0.7, 0.01);
  EXPECT_NEAR(x(9), std::atan(2.0 * std::tan(kSlip)), 0.015);
  EXPECT_NEAR(x(10), 0.0, 0.005);
  // Its velocity is along the direction of travel, the heading plus the slip.
  const Track& k = t.live_tracks()[0];
  const double travel = std::atan2(-k.velocity.z(), k.velocity.x());
  EXPECT_NEAR(std::remainder(travel - k.box.yaw - kSlip, 2.0 * std::numbers::pi), 0.0, 0.01);
}

TEST(Bicycle, AStandingCarDoesNotTurn) {
  // A car that braked to a stop on a bend (1 m a frame, slowing 0.05 m a frame^2, at rest from frame 20)
  // and stood for twenty frames: the bicycle keeps its steering, but a vehicle at rest does not turn, so
  // twenty coasting frames later its heading is where it stopped. CTRA's turn rate outlives the motion.
  const auto drift = [](MotionModel m) {
    TrackerConfig c = reporting_at_once();
    c.max_age = 30;
    c.motion_model = m;
    Tracker t(c);
    const auto stopping = [](int f) { return on_curve(std::min(f, 20), 1.0, -0.05); };
    for (int f = 0; f < 40; ++f) {
      const std::vector<Detection> d{stopping(f)};
      t.update(d);
    }
    if (m == MotionModel::kBicycle) {
      EXPECT_GT(std::abs(t.state(0)(9)), 0.03);  // still steered
    }
    for (int f = 0; f < 20; ++f) t.update({});
    return std::abs(t.live_tracks()[0].box.yaw - stopping(20).box.yaw);
  };
  const double bicycle = drift(MotionModel::kBicycle), ctra = drift(MotionModel::kConstantTurnRateAcceleration);
  EXPECT_LT(bicycle, 0.01);
  EXPECT_GT(ctra, 0.03);
}

TEST(Ctra, FlippedTracksOfEveryHeadingModelKeepMovingTheSameWay) {
  // The detector sees the car back to front: the track turns by pi and its speed (and acceleration, and the
  // bicycle's steering) change sign, so it keeps moving the same way.
  for (const MotionModel m :
       {MotionModel::kConstantTurnRate, MotionModel::kConstantTurnRateAcceleration, MotionModel::kBicycle}) {
    TrackerConfig c = reporting_at_once();
    c.motion_model = m;
    Tracker t(c);
    for (int f = 0; f < 10; ++f) {
      const std::vector<Detection> d{car_at(0.5 * f, 20)};
      t.update(d);
    }
    const std::vector<Detection> back{car_at(5.0, 20, 0.9, std::numbers::pi - 0.01)};
    const Track k = t.update(back)[0];
    EXPECT_GT(k.velocity.x(), 0.4) << to_string(m);
    EXPECT_NEAR(std::abs(k.box.yaw), std::numbers::pi, 0.05) << to_string(m);
    // One more frame moving on: still forward in x.
    const std::vector<Detection> next{car_at(5.5, 20, 0.9, std::numbers::pi - 0.01)};
    EXPECT_GT(t.update(next)[0].velocity.x(), 0.4) << to_string(m);
  }
}

TEST(Ctra, RefusesTheSettingsItCannotUse) {
  for (const MotionModel m : {MotionModel::kConstantTurnRateAcceleration, MotionModel::kBicycle}) {
    TrackerConfig c;
    c.motion_model = m;
    EXPECT_NO_THROW(validate(c));
    EXPECT_EQ(parse_motion_model(to_string(m)), m);
    for (auto edit : std::vector<void (*)(TrackerConfig&)>{[](TrackerConfig& k) { k.angular_velocity = true; },
                                                           [](TrackerConfig& k) { k.detection_velocity = true; },
                                                           [](TrackerConfig& k) { k.offline_smoothing = true; }}) {
      TrackerConfig bad = c;
      edit(bad);
      EXPECT_THROW(validate(bad), std::invalid_argument) << to_string(m);
    }
  }
}

/// Two frames of a car moving 1 m a frame along z, tracked on dist_3d: the track is born at z = 20 with no
/// velocity, and the second frame's detection is at z = 21. Returns the live tracks' IDs after the second
/// frame: {1} when the detection updated the track, {1, 2} when it started a second one.
std::vector<std::int64_t> second_frame_ids(double back_predict, double threshold, bool detector_velocity) {
  TrackerConfig c = reporting_at_once();
  c.metric = AffinityMetric::kDist3d;
  c.threshold = threshold;
  c.back_predict = back_predict;
  Tracker t(c);
  Detection a = car_at(0, 20), b = car_at(0, 21);
  if (detector_velocity) a.velocity = b.velocity = Eigen::Vector2d(0.0, 10.0);  // 10 m/s: 1 m a 0.1 s step
  const std::vector<Detection> first{a}, second{b};
  t.update(first);
  t.update(second);
  std::vector<std::int64_t> ids;
  for (const Track& k : t.live_tracks()) ids.push_back(k.id);
  return ids;
}

TEST(BackPredict, TheDetectionMovedBackByItsVelocityMeetsTheTrackWhereItWas) {
  // The new track's filter has no velocity yet: predicted, it stays at 20, 1 m from the detection, beyond
  // the 0.5 m gate, and a second track is born. One step back, the detection moved back by its own
  // velocity is at 20, where the track was: they match.
  EXPECT_EQ(second_frame_ids(0.0, 0.5, true), (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(second_frame_ids(1.0, 0.5, true), (std::vector<std::int64_t>{1}));
  // Without a detector velocity the detection stays where it is, 1 m from where the track was.
  EXPECT_EQ(second_frame_ids(1.0, 0.5, false), (std::vector<std::int64_t>{1, 2}));
}

TEST(BackPredict, TheWeightMixesTheTwoCosts) {
  // At w = 0.5 the distance is 0.5 * 1 m (predicted) + 0.5 * 0 m (one step back) = 0.5 m.
  EXPECT_EQ(second_frame_ids(0.5, 0.55, true), (std::vector<std::int64_t>{1}));
  EXPECT_EQ(second_frame_ids(0.5, 0.45, true), (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(second_frame_ids(0.6, 0.45, true), (std::vector<std::int64_t>{1}));  // 0.4 m
}

TEST(BackPredict, AMovingTrackIsTakenBackByItsOwnVelocity) {
  // A car at 1 m a frame with its detector's velocity, on a 0.5 m gate. One step back, each frame, the
  // detection is where the car was, and so is the track taken back from its prediction by its filter's
  // velocity: one track follows the car. (Were the track left at its prediction, the two would be 1 m
  // apart.) Predicted alone, the new track has no velocity yet and loses the car at once.
  for (const double w : {0.0, 1.0}) {
    TrackerConfig c = reporting_at_once();
    c.metric = AffinityMetric::kDist3d;
    c.threshold = 0.5;
    c.back_predict = w;
    Tracker t(c);
    for (int f = 0; f < 10; ++f) {
      std::vector<Detection> d{car_at(0, 20 + f)};
      d[0].velocity = Eigen::Vector2d(0.0, 10.0);
      t.update(d);
    }
    EXPECT_EQ(t.live_tracks().back().id, w == 0.0 ? 10 : 1) << w;
  }
}

TEST(BackPredict, IsValidated) {
  TrackerConfig c;
  for (const double bad : {-0.1, 1.5, std::nan("")}) {
    c.back_predict = bad;
    EXPECT_THROW(validate(c), std::invalid_argument) << bad;
  }
  c.back_predict = 0.5;
  EXPECT_NO_THROW(validate(c));
  c.metric = AffinityMetric::kMahalanobis;
  c.threshold = 3.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

TEST(Extensions, AWarmUpdateAllocatesNothingWithEverySettingOn) {
  for (const MotionModel model :
       {MotionModel::kConstantVelocity, MotionModel::kConstantTurnRate, MotionModel::kConstantAcceleration,
        MotionModel::kConstantTurnRateAcceleration, MotionModel::kBicycle}) {
    const bool ctrv = moves_along_heading(model);
    TrackerConfig c = reporting_at_once();
    c.score_floor = 0.1;
    c.nms_threshold = 0.5;
    c.nms_scale = 1.2;
    c.size_window = 5;
    c.heading_window = 4;
    c.two_stage_score = 0.5;
    c.score_decay = 0.1;
    c.min_report_score = 0.2;
    c.min_track_score = 0.0;
    c.time_aware = true;
    c.detection_velocity = !ctrv;
    c.back_predict = 0.3;
    c.motion_model = model;
    Tracker tracker(c);
    std::vector<Detection> dets;
    for (int k = 0; k < 10; ++k) {
      dets.push_back(car_at(-20.0 + 5.0 * k, 30, k % 3 == 0 ? 0.3 : 0.9));
      dets.back().velocity = Eigen::Vector2d(0.0, 5.0);
    }
    dets.push_back(car_at(-19.8, 30, 0.2));  // suppressed by NMS
    const RigidTransform step = ego_step(0.2, 0.01);
    const auto frame = [&](int f) {
      for (std::size_t k = 0; k < 10; ++k) dets[k].box.z = 30.0 + 0.5 * f;
      return std::span<const Detection>(dets.data(), f % 3 == 0 ? 8 : 11);
    };
    FrameContext ctx;
    ctx.ego_motion = step;
    for (int f = 0; f < 40; ++f) {
      ctx.timestamp = 0.1 * f + (f % 2) * 0.01;  // uneven steps
      tracker.update(frame(f), ctx);
    }
    tracker.reset();
    const long before = mot3d::testing::allocation_count();
    for (int f = 0; f < 40; ++f) {
      ctx.timestamp = 0.1 * f + (f % 2) * 0.01;
      tracker.update(frame(f), ctx);
    }
    EXPECT_EQ(mot3d::testing::allocation_count() - before, 0) << to_string(model);
  }
}

TEST(Extensions, OffByDefaultAndValidated) {
  const TrackerConfig c;
  EXPECT_FALSE(c.time_aware);
  EXPECT_FALSE(c.detection_velocity);
  EXPECT_EQ(c.nms_threshold, 1.0);
  EXPECT_EQ(c.score_decay, 0.0);
  for (auto edit : std::vector<void (*)(TrackerConfig&)>{
           [](TrackerConfig& k) { k.frame_period = 0.0; }, [](TrackerConfig& k) { k.velocity_variance = -1.0; },
           [](TrackerConfig& k) { k.score_floor = std::nan(""); }, [](TrackerConfig& k) { k.nms_threshold = 0.0; },
           [](TrackerConfig& k) { k.nms_threshold = 1.5; }, [](TrackerConfig& k) { k.score_decay = -0.1; },
           [](TrackerConfig& k) { k.min_track_score = std::nan(""); }}) {
    TrackerConfig k;
    edit(k);
    EXPECT_THROW(validate(k), std::invalid_argument);
  }
}

/// Each track's covariance, replayed by a KalmanFilter of its own through the track's hits and misses:
/// the tracker holds one covariance for the tracks whose histories give the same bits, and steps it
/// by its cached successors, so this is the property it rests on. Standing cars 10 m apart, each detected with
/// probability 0.6, give the histories a random shape, and enough of them that the tracker's store of
/// shared covariances (1,024 nodes) fills and later ones are computed per track: the test counts the
/// distinct covariances to show it. A second sequence follows on the tracker reset, whose store stays
/// full. With time_aware, gaps of two frame periods step some frames by 2, which the shared steps do not
/// cover.
template <int N>
void expect_covariances_of_own_filters(TrackerConfig c, bool gaps) {
  using Filter = KalmanFilter<N, 7>;
  constexpr int kCars = 300, kFrames = 120;
  c.max_age = 60;  // no track dies: a car's track is its history from its first detection
  c.time_aware = gaps;
  c.frame_period = 0.125;  // binary: the timestamps' differences over it are the steps exactly
  const ConstantVelocityModel<N> model(c.noise);
  const typename Filter::Sensor sensor(model.h, model.r);
  const auto transition = [&](double step) {
    typename Filter::StateCov f = model.f;
    for (int i = 0; i < 3; ++i) f(i, 7 + i) = step;
    if constexpr (N == 13) {
      for (int i = 0; i < 3; ++i) {
        f(i, 10 + i) = 0.5 * step * step;
        f(7 + i, 10 + i) = step;
      }
    }
    return typename Filter::Transition(f, model.q * step);
  };
  Tracker tracker(c);
  std::vector<std::optional<Filter>> own(kCars);
  std::unordered_set<std::string> distinct;  // the covariances' bytes
  const auto remember = [&](const typename Filter::StateCov& p) {
    distinct.emplace(reinterpret_cast<const char*>(p.data()), sizeof(double) * N * N);
  };
  std::mt19937 rng(29);
  std::bernoulli_distribution detected(0.6), gap(0.3);
  double time = 0.0;
  for (int f = 0; f < 2 * kFrames; ++f) {
    if (f == kFrames) {  // a second sequence on the tracker reset: the store's nodes stay
      tracker.reset();
      own.assign(kCars, std::nullopt);
    }
    const double step = gaps && f > 0 && gap(rng) ? 2.0 : 1.0;
    time += step * c.frame_period;
    std::vector<Detection> dets;
    std::vector<int> seen;
    for (int k = 0; k < kCars; ++k) {
      if (!detected(rng)) continue;
      dets.push_back(car_at(10.0 * k, 20.0));  // standing: every detection matches its car's track
      seen.push_back(k);
    }
    FrameContext context;
    context.timestamp = time;
    tracker.update(dets, context);
    std::vector<bool> hit(kCars, false);
    for (const int k : seen) hit[static_cast<std::size_t>(k)] = true;
    for (int k = 0; k < kCars; ++k) {
      std::optional<Filter>& kf = own[static_cast<std::size_t>(k)];
      if (kf) {
        kf->predict(transition(step));
        remember(kf->p());
        if (hit[static_cast<std::size_t>(k)]) {
          kf->update(to_measurement(car_at(0, 0).box), sensor);  // P does not depend on z
          remember(kf->p());
        }
      } else if (hit[static_cast<std::size_t>(k)]) {
        kf.emplace(Filter::State::Zero(), model.p0);
      }
    }
    const std::span<const Track> live = tracker.live_tracks();
    ASSERT_EQ(static_cast<int>(live.size()),
              static_cast<int>(std::count_if(own.begin(), own.end(), [](const auto& o) { return o.has_value(); })));
    for (std::size_t i = 0; i < live.size(); ++i) {
      const auto k = static_cast<std::size_t>(std::lround(live[i].box.x / 10.0));
      ASSERT_LT(k, own.size());
      ASSERT_TRUE(own[k].has_value());
      const Eigen::MatrixXd expected = own[k]->p();
      ASSERT_TRUE(tracker.covariance(i) == expected) << "frame " << f << ", car " << k;
    }
  }
  EXPECT_GT(distinct.size(), 4u * 1024u) << "the scene no longer fills the tracker's store";
}

TEST(TrackerCovariances, SharedCovariancesAreEachTracksOwnToTheBit) {
  expect_covariances_of_own_filters<10>(TrackerConfig{}, false);
  TrackerConfig ca;
  ca.motion_model = MotionModel::kConstantAcceleration;
  expect_covariances_of_own_filters<13>(ca, false);
}

TEST(TrackerCovariances, StepsOtherThanOneAreTheTracksOwnAndRejoin) {
  expect_covariances_of_own_filters<10>(TrackerConfig{}, true);
}

}  // namespace
}  // namespace mot3d
