#include "mot3d/eval/nuscenes_devkit.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/test_support.hpp"

namespace mot3d::eval {
namespace {

using testing::read_text;

/// Python's json module writes NaN as a bare NaN; nlohmann reads it after a textual swap.
nlohmann::json read_devkit_json(const std::filesystem::path& p) {
  std::string text = read_text(p);
  for (std::size_t at = text.find("NaN"); at != std::string::npos; at = text.find("NaN", at)) {
    text.replace(at, 3, "null");
  }
  return nlohmann::json::parse(text);
}

bool is_count(std::string_view metric) {
  for (const char* m : {"gt", "tp", "fp", "fn", "ids", "frag", "mt", "ml"}) {
    if (metric == m) return true;
  }
  return false;
}

void expect_figure(const nlohmann::json& expected, double actual, std::string_view metric, const std::string& where) {
  if (expected.is_null()) {
    EXPECT_TRUE(std::isnan(actual)) << where << ": the devkit writes NaN, mot3d " << actual;
    return;
  }
  const double e = expected.get<double>();
  if (is_count(metric)) {
    EXPECT_EQ(actual, e) << where;
  } else {
    EXPECT_NEAR(actual, e, 1e-9 * std::max(1.0, std::abs(e))) << where;
  }
}

struct DevkitRun {
  io::NuscenesDataset dataset;
  NuscenesTrackingResult result;
};

DevkitRun evaluate(const std::filesystem::path& root, const std::string& results, bool compat) {
  DevkitRun r{io::read_nuscenes_dataset(root, "v1.0-trainval"), {}};
  const auto scenes = io::scenes_in_split(r.dataset, "val");
  const auto tracks = io::read_nuscenes_submission(root / results, io::NuscenesSubmissionKind::kTracking);
  io::check_submission_covers(tracks, root / results, r.dataset, scenes);
  NuscenesDevkitOptions o;
  o.compat_interpolation = compat;
  r.result = evaluate_nuscenes_tracking(r.dataset, scenes, tracks, o);
  return r;
}

void expect_summary(const NuscenesTrackingResult& result, const nlohmann::json& ref) {
  for (const char* m : kNuscenesSummaryMetrics) {
    for (const NuscenesClassResult& c : result.classes) {
      expect_figure(ref["label_metrics"][m][c.name], c.label_metric(m), m, std::string(m) + " " + c.name);
    }
    expect_figure(ref[m], result.mean(m), m, std::string("mean ") + m);
  }
}

// ../shared/data/reference/nuscenes_devkit_synth: the official devkit's metrics_summary.json and
// metrics_details.json for results_trk.json (its README says how they were made). With the devkit's
// interpolation every figure equals the devkit's: counts exactly, rates to 1e-9, NaN where it writes NaN.
TEST(NuscenesDevkit, ReproducesTheDevkitsSummaryAndDetailsOnTheSyntheticRoot) {
  MOT3D_REQUIRE_DATA(data);
  const auto root = data / "reference/nuscenes_devkit_synth";
  const DevkitRun run = evaluate(root, "results_trk.json", /*compat=*/true);
  expect_summary(run.result, read_devkit_json(root / "metrics_summary.json"));
  const nlohmann::json details = read_devkit_json(root / "metrics_details.json");
  for (const NuscenesClassResult& c : run.result.classes) {
    for (const char* m : kNuscenesDetailMetrics) {
      const auto& values = c.detail(m);
      ASSERT_EQ(values.size(), details[c.name][m].size());
      for (std::size_t k = 0; k < values.size(); ++k) {
        expect_figure(details[c.name][m][k], values[k], m, c.name + " " + m + "[" + std::to_string(k) + "]");
      }
    }
  }
}

// The same submission without any bicycle: bicycle gets the devkit's worst values (AMOTA 0, AMOTP 2).
TEST(NuscenesDevkit, AClassWithGroundTruthButNoPredictionGetsTheWorstValues) {
  MOT3D_REQUIRE_DATA(data);
  const auto root = data / "reference/nuscenes_devkit_synth";
  const DevkitRun run = evaluate(root, "results_trk_nobicycle.json", /*compat=*/true);
  expect_summary(run.result, read_devkit_json(root / "metrics_summary_nobicycle.json"));
}

// The default mode puts the interpolation weights the right way round: the devkit with that one change
// (the fix of nuscenes-devkit issue #1141) gives metrics_summary_interp_corrected.json.
TEST(NuscenesDevkit, TheDefaultModeInterpolatesGapsCorrectly) {
  MOT3D_REQUIRE_DATA(data);
  const auto root = data / "reference/nuscenes_devkit_synth";
  const DevkitRun run = evaluate(root, "results_trk.json", /*compat=*/false);
  expect_summary(run.result, read_devkit_json(root / "metrics_summary_interp_corrected.json"));
}

}  // namespace
}  // namespace mot3d::eval
