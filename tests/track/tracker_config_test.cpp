#include "mot3d/track/tracker_config.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace mot3d {
namespace {

std::string error_of(const TrackerConfig& c) {
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(TrackerConfig, DefaultsAreValid) { EXPECT_EQ(error_of(TrackerConfig{}), ""); }

TEST(TrackerConfig, ThresholdRangesDependOnTheMetric) {
  TrackerConfig c;
  c.threshold = 0.0;
  EXPECT_EQ(error_of(c), "threshold for iou_3d must be in (0, 1], got 0");
  c.metric = AffinityMetric::kGiou3d;
  c.threshold = -0.5;
  EXPECT_EQ(error_of(c), "");
  c.threshold = -1.0;
  EXPECT_EQ(error_of(c), "threshold for giou_3d must be in (-1, 1], got -1");
  c.metric = AffinityMetric::kDist3d;
  c.threshold = -2.0;
  EXPECT_EQ(error_of(c), "threshold for dist_3d must be a positive distance, got -2");
  c.threshold = std::nan("");
  EXPECT_EQ(error_of(c), "threshold must be finite, got nan");
}

TEST(TrackerConfig, LifeCycleAndNoiseAreChecked) {
  TrackerConfig c;
  c.max_age = 0;
  EXPECT_EQ(error_of(c), "max_age must be at least 1, got 0");
  c = TrackerConfig{};
  c.noise.measurement_variance = 0.0;
  EXPECT_EQ(error_of(c), "noise.measurement_variance must be a positive number, got 0");
}

TEST(TrackerConfig, NamesRoundTrip) {
  for (const auto m :
       {AffinityMetric::kIou3d, AffinityMetric::kGiou3d, AffinityMetric::kIouBev, AffinityMetric::kGiouBev,
        AffinityMetric::kDist3d, AffinityMetric::kDistBev, AffinityMetric::kMahalanobis}) {
    EXPECT_EQ(parse_affinity_metric(to_string(m)), m);
  }
  EXPECT_EQ(parse_match_algorithm("greedy"), MatchAlgorithm::kGreedy);
  EXPECT_FALSE(parse_affinity_metric("iou"));
}

}  // namespace
}  // namespace mot3d
