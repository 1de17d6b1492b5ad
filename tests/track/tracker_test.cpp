#include "mot3d/track/tracker.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <set>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"

namespace mot3d {
namespace {

constexpr double kPi = std::numbers::pi;

Detection car_at(double x, double z, double yaw = 0.0, double score = 0.9) {
  Detection d;
  d.box = Box3D{x, 1.6, z, yaw, 4.0, 1.8, 1.5};
  d.score = score;
  d.class_id = 2;
  d.bbox_2d = {100, 100, 200, 150};
  d.alpha = 0.1;
  return d;
}

std::vector<std::int64_t> ids(std::span<const Track> tracks) {
  std::vector<std::int64_t> out;
  for (const Track& t : tracks) out.push_back(t.id);
  return out;
}

TEST(Tracker, FollowsAMovingCarAndLearnsItsVelocity) {
  Tracker tracker;
  std::int64_t id = 0;
  for (int f = 0; f < 20; ++f) {
    const Detection d = car_at(0.0, 10.0 + 1.0 * f);
    const auto out = tracker.update(std::span(&d, 1));
    ASSERT_EQ(out.size(), 1u) << "frame " << f;
    if (f == 0) id = out[0].id;
    EXPECT_EQ(out[0].id, id);
  }
  EXPECT_NEAR(tracker.live_tracks()[0].velocity.z(), 1.0, 0.05);
  EXPECT_NEAR(tracker.live_tracks()[0].box.z, 29.0, 0.05);
}

TEST(Tracker, BirthIsReportedAfterMinHitsOnceTheWarmupIsOver) {
  Tracker tracker;  // min_hits 3, max_age 2
  for (int f = 0; f < 3; ++f) EXPECT_TRUE(tracker.update({}).empty());
  const Detection d = car_at(0, 20);
  EXPECT_TRUE(tracker.update(std::span(&d, 1)).empty());  // hits 1
  EXPECT_EQ(tracker.live_tracks().size(), 1u);
  EXPECT_EQ(tracker.live_tracks()[0].status, TrackStatus::kTentative);
  EXPECT_TRUE(tracker.update(std::span(&d, 1)).empty());  // hits 2
  const auto out = tracker.update(std::span(&d, 1));      // hits 3
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].hits, 3);
  EXPECT_EQ(out[0].status, TrackStatus::kConfirmed);
}

TEST(Tracker, EveryTrackIsReportedInTheFirstMinHitsFrames) {
  Tracker tracker;
  const Detection a = car_at(0, 20);
  EXPECT_EQ(tracker.update(std::span(&a, 1)).size(), 1u);  // frame 1 <= min_hits
  const std::vector<Detection> two{car_at(0, 20), car_at(10, 40)};
  EXPECT_EQ(tracker.update(two).size(), 2u);  // frame 2: the new one too
}

TEST(Tracker, CoastsOneFrameAtItsPredictionThenDies) {
  Tracker tracker;
  for (int f = 0; f < 5; ++f) {
    const Detection d = car_at(0, 10.0 + f);
    tracker.update(std::span(&d, 1));
  }
  const std::int64_t id = tracker.live_tracks()[0].id;
  auto out = tracker.update({});  // missed 1 < max_age 2: reported at the prediction
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, id);
  EXPECT_EQ(out[0].time_since_update, 1);
  EXPECT_EQ(out[0].status, TrackStatus::kCoasting);
  EXPECT_NEAR(out[0].box.z, 15.0, 0.1);
  EXPECT_DOUBLE_EQ(out[0].detection.box.z, 14.0);  // carries the last matched detection
  out = tracker.update({});                        // missed 2 = max_age: deleted
  EXPECT_TRUE(out.empty());
  EXPECT_TRUE(tracker.live_tracks().empty());
  const Detection back = car_at(0, 17);
  tracker.update(std::span(&back, 1));
  EXPECT_GT(tracker.live_tracks()[0].id, id);  // a new track, never a reused ID
}

TEST(Tracker, ReconnectsAfterAOneFrameGap) {
  Tracker tracker;
  for (int f = 0; f < 5; ++f) {
    const Detection d = car_at(0, 10.0 + f);
    tracker.update(std::span(&d, 1));
  }
  const std::int64_t id = tracker.live_tracks()[0].id;
  tracker.update({});
  const Detection d = car_at(0, 16.0);
  const auto out = tracker.update(std::span(&d, 1));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, id);
}

TEST(Tracker, OrientationCorrectionFlipsABackToFrontDetection) {
  TrackerConfig with;
  TrackerConfig without;
  without.orientation_correction = false;
  Tracker a(with), b(without);
  for (int f = 0; f < 5; ++f) {
    const Detection d = car_at(0, 20, 0.2);
    a.update(std::span(&d, 1));
    b.update(std::span(&d, 1));
  }
  const Detection flipped = car_at(0, 20, 0.2 - kPi);
  const Track ta = a.update(std::span(&flipped, 1))[0];
  const Track tb = b.update(std::span(&flipped, 1))[0];
  // With correction the track is turned by pi first, so the update agrees with the detection and the
  // state is not dragged through a wrong heading: it takes the detection's yaw.
  EXPECT_NEAR(ta.box.yaw, 0.2 - kPi, 1e-6);
  // Without it the filter averages two opposite headings: the yaw lands far from both.
  EXPECT_GT(std::abs(tb.box.yaw - 0.2), 1.0);
  EXPECT_GT(std::abs(tb.box.yaw - (0.2 - kPi)), 1.0);
  EXPECT_GE(tb.box.yaw, -kPi);
  EXPECT_LT(tb.box.yaw, kPi);
}

TEST(Tracker, YawIsUnwrappedAcrossPlusMinusPi) {
  Tracker tracker;
  for (int f = 0; f < 6; ++f) {
    const double yaw = (f % 2 == 0) ? kPi - 0.01 : -kPi + 0.01;  // the same heading, either side of pi
    const Detection d = car_at(0, 20, yaw);
    const auto out = tracker.update(std::span(&d, 1));
    ASSERT_EQ(out.size(), 1u);
    EXPECT_GT(std::abs(out[0].box.yaw), kPi - 0.05) << "frame " << f;
  }
}

TEST(Tracker, IdsArePositiveUniqueAndStartAtFirstId) {
  Tracker tracker(TrackerConfig{}, 100);
  std::set<std::int64_t> seen;
  for (int f = 0; f < 30; ++f) {
    std::vector<Detection> dets;
    for (int k = 0; k < 4; ++k) dets.push_back(car_at(20.0 * k + 7.0 * (f % 3), 10.0 + 15.0 * (f % 2)));
    tracker.update(dets);
    for (const Track& t : tracker.live_tracks()) {
      EXPECT_GE(t.id, 100);
      seen.insert(t.id);
    }
  }
  EXPECT_EQ(tracker.next_id(), 100 + static_cast<std::int64_t>(seen.size()));  // every ID used once
  tracker.reset(7);
  EXPECT_TRUE(tracker.live_tracks().empty());
  EXPECT_EQ(tracker.frame_count(), 0);
  const Detection d = car_at(0, 10);
  EXPECT_EQ(ids(tracker.update(std::span(&d, 1))), (std::vector<std::int64_t>{7}));
}

TEST(Tracker, ThresholdRejectsWeakMatches) {
  TrackerConfig c;
  c.threshold = 0.5;
  Tracker tracker(c);
  const Detection a = car_at(0, 20);
  tracker.update(std::span(&a, 1));
  const Detection shifted = car_at(0, 22.5);  // overlaps, but IoU (1.5 / 4 of the length) < 0.5
  const auto out = tracker.update(std::span(&shifted, 1));
  EXPECT_EQ(tracker.live_tracks().size(), 2u);
  EXPECT_EQ(out.size(), 2u);
}

TEST(Tracker, DistanceAndMahalanobisMetricsTrackToo) {
  for (const AffinityMetric m : {AffinityMetric::kDist3d, AffinityMetric::kDistBev, AffinityMetric::kMahalanobis,
                                 AffinityMetric::kGiou3d, AffinityMetric::kGiouBev, AffinityMetric::kIouBev}) {
    for (const MatchAlgorithm alg : {MatchAlgorithm::kHungarian, MatchAlgorithm::kGreedy}) {
      TrackerConfig c;
      c.metric = m;
      c.algorithm = alg;
      c.threshold = m == AffinityMetric::kMahalanobis ? 5.0
                    : is_distance(m)                  ? 2.0
                    : m == AffinityMetric::kIouBev    ? 0.1
                                                      : -0.5;
      Tracker tracker(c);
      std::set<std::int64_t> seen;
      for (int f = 0; f < 15; ++f) {
        const std::vector<Detection> dets{car_at(-6, 10.0 + 0.8 * f), car_at(6, 40.0 - 0.8 * f)};
        for (const Track& t : tracker.update(dets)) seen.insert(t.id);
      }
      EXPECT_EQ(seen.size(), 2u) << to_string(m) << " " << to_string(alg);
    }
  }
}

TEST(Tracker, AngularVelocityVariantHasAnElevenDimensionalState) {
  TrackerConfig c;
  c.angular_velocity = true;
  Tracker tracker(c);
  for (int f = 0; f < 10; ++f) {
    const Detection d = car_at(0, 20, 0.05 * f);
    tracker.update(std::span(&d, 1));
  }
  EXPECT_EQ(tracker.state(0).size(), 11);
  EXPECT_EQ(tracker.covariance(0).rows(), 11);
  EXPECT_NEAR(tracker.state(0)(10), 0.05, 0.01);
}

TEST(Tracker, RejectsInvalidDetectionsWithoutChangingState) {
  Tracker tracker;
  const Detection ok = car_at(0, 10);
  tracker.update(std::span(&ok, 1));
  Detection nan = car_at(0, 10);
  nan.box.z = std::nan("");
  Detection negative = car_at(0, 10);
  negative.box.w = -1.0;
  Detection inf_score = car_at(0, 10);
  inf_score.score = INFINITY;
  Detection zero = car_at(0, 10);
  zero.box.l = 0.0;  // a box without volume has no IoU with anything: the readers refuse it too
  for (const Detection& bad : {nan, negative, inf_score, zero}) {
    const std::vector<Detection> frame{ok, bad};
    EXPECT_THROW(tracker.update(frame), std::invalid_argument);
  }
  EXPECT_EQ(tracker.frame_count(), 1);
  EXPECT_EQ(tracker.live_tracks().size(), 1u);
  EXPECT_EQ(detection_error(zero), "l must be positive, got 0");
  EXPECT_EQ(detection_error(negative), "w must be positive, got -1");
  EXPECT_EQ(detection_error(nan), "z must be finite, got nan");
  EXPECT_EQ(detection_error(inf_score), "score must be finite, got inf");
  EXPECT_EQ(detection_error(ok), "");
  try {
    const std::vector<Detection> frame{ok, zero};
    tracker.update(frame);
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "detection 1: l must be positive, got 0");
  }
}

TEST(Tracker, YawsManyTurnsOutOfRangeAreWrappedEveryFrame) {
  // A constant yaw of 0.5 + 6 pi: the single 2 pi step of AB3DMOT would leave it out of range for frames.
  Tracker tracker;
  const Detection d = car_at(0, 10, 0.5 + 6 * kPi);
  for (int f = 0; f < 6; ++f) {
    for (const Track& t : tracker.update(std::span(&d, 1))) {
      EXPECT_GE(t.box.yaw, -kPi) << "frame " << f;
      EXPECT_LT(t.box.yaw, kPi) << "frame " << f;
      EXPECT_NEAR(t.box.yaw, 0.5, 1e-9) << "frame " << f;
    }
  }
  // Within one turn the first frame keeps the detection's yaw, as AB3DMOT does; later frames are in range.
  Tracker near;
  const Detection e = car_at(0, 10, kPi + 0.01);
  EXPECT_EQ(near.update(std::span(&e, 1))[0].box.yaw, kPi + 0.01);
  EXPECT_NEAR(near.update(std::span(&e, 1))[0].box.yaw, kPi + 0.01 - 2 * kPi, 1e-9);
}

TEST(Tracker, IdsNeverOverflow) {
  EXPECT_THROW(Tracker(TrackerConfig{}, std::numeric_limits<std::int64_t>::max()), std::invalid_argument);
  Tracker last(TrackerConfig{}, kMaxTrackId);
  const std::vector<Detection> two{car_at(0, 10), car_at(20, 30)};
  EXPECT_THROW(last.update(two), std::overflow_error) << "two new tracks, one ID left";
  EXPECT_EQ(last.frame_count(), 0) << "refused before any state changed";
  const auto one = last.update(std::span(two.data(), 1));
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].id, kMaxTrackId);
  EXPECT_THROW(last.update(std::span(two.data(), 1)), std::overflow_error);
  EXPECT_NO_THROW(last.update({})) << "a frame without detections needs no ID";
}

TEST(Tracker, AMovedFromTrackerIsEmptyAndRefusesWork) {
  Tracker m;
  const Detection d = car_at(0, 10);
  m.update(std::span(&d, 1));
  Tracker n(std::move(m));
  EXPECT_EQ(n.live_tracks().size(), 1u);
  EXPECT_FALSE(m.valid());  // NOLINT(bugprone-use-after-move): the moved-from state is what is tested
  EXPECT_EQ(m.frame_count(), 0);
  EXPECT_EQ(m.next_id(), 0);
  EXPECT_TRUE(m.live_tracks().empty());
  EXPECT_EQ(m.config().min_hits, TrackerConfig{}.min_hits);
  EXPECT_THROW(m.update(std::span(&d, 1)), std::logic_error);
  EXPECT_THROW(m.reset(), std::logic_error);
  EXPECT_THROW((void)m.state(0), std::logic_error);
  const Tracker copy = m;  // copying an empty tracker gives an empty tracker
  EXPECT_FALSE(copy.valid());
  m = n;  // assigning makes it usable again
  EXPECT_TRUE(m.valid());
  EXPECT_EQ(m.update(std::span(&d, 1)).size(), 1u);
}

TEST(Tracker, InvalidConfigIsRejectedUpFront) {
  TrackerConfig c;
  c.min_hits = 0;
  EXPECT_THROW(Tracker{c}, std::invalid_argument);
  EXPECT_THROW(Tracker(TrackerConfig{}, 0), std::invalid_argument);
}

TEST(Tracker, CopiesAreIndependent) {
  Tracker a;
  const Detection d = car_at(0, 10);
  a.update(std::span(&d, 1));
  Tracker b = a;
  b.update({});
  b.update({});
  EXPECT_EQ(a.live_tracks().size(), 1u);
  EXPECT_TRUE(b.live_tracks().empty());
}

TEST(Tracker, WarmUpdateAllocatesNothing) {
  for (const AffinityMetric m : {AffinityMetric::kIou3d, AffinityMetric::kMahalanobis, AffinityMetric::kGiou3d}) {
    for (const MatchAlgorithm alg : {MatchAlgorithm::kHungarian, MatchAlgorithm::kGreedy}) {
      for (const Association assoc : {Association::kSparse, Association::kDense}) {
        TrackerConfig c;
        c.metric = m;
        c.algorithm = alg;
        c.association = assoc;
        c.threshold = m == AffinityMetric::kMahalanobis ? 5.0 : m == AffinityMetric::kGiou3d ? -0.5 : 0.01;
        Tracker tracker(c);
        std::vector<Detection> dets;
        for (int k = 0; k < 8; ++k) dets.push_back(car_at(-20.0 + 5.0 * k, 30));
        const auto frame = [&](int f) {
          for (int k = 0; k < 8; ++k) dets[k].box.z = 30.0 + 0.5 * f + (k % 2) * 0.2;
          // Vary the count but stay below the warm-up peak.
          return std::span<const Detection>(dets.data(), f % 3 == 0 ? 6 : 8);
        };
        // Warm: every buffer has held this sequence's largest frame (detections, tracks, candidate pairs).
        for (int f = 0; f < 40; ++f) tracker.update(frame(f));
        tracker.reset();
        const long before = mot3d::testing::allocation_count();
        for (int f = 0; f < 40; ++f) tracker.update(frame(f));
        EXPECT_EQ(mot3d::testing::allocation_count() - before, 0)
            << to_string(m) << " " << to_string(alg) << " " << to_string(assoc);
      }
    }
  }
}

}  // namespace
}  // namespace mot3d
