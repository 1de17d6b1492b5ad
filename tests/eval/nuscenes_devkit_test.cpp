#include "mot3d/eval/nuscenes_devkit.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>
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

DevkitRun evaluate(const std::filesystem::path& root, const std::string& results, bool compat, int threads = 1) {
  DevkitRun r{io::read_nuscenes_dataset(root, "v1.0-trainval"), {}};
  const auto scenes = io::scenes_in_split(r.dataset, "val");
  const auto tracks = io::read_nuscenes_submission(root / results, io::NuscenesSubmissionKind::kTracking);
  io::check_submission_covers(tracks, root / results, r.dataset, scenes);
  NuscenesDevkitOptions o;
  o.compat_interpolation = compat;
  o.threads = threads;
  r.result = evaluate_nuscenes_tracking(r.dataset, scenes, tracks, o);
  return r;
}

/// Each (metric, value) of the class's label metrics, exactly (counts and halves of frames).
void expect_label_metrics(const NuscenesClassResult& r, std::initializer_list<std::pair<const char*, double>> want) {
  for (const auto& [metric, value] : want) EXPECT_EQ(r.label_metric(metric), value) << metric;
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

// Classes evaluated side by side: the same figures, the same files, in the devkit's class order.
TEST(NuscenesDevkit, ThreadsChangeNoFigure) {
  MOT3D_REQUIRE_DATA(data);
  const auto root = data / "reference/nuscenes_devkit_synth";
  for (const bool compat : {true, false}) {
    const DevkitRun one = evaluate(root, "results_trk.json", compat, 1);
    for (const int threads : {2, 3, 16}) {
      const DevkitRun many = evaluate(root, "results_trk.json", compat, threads);
      EXPECT_EQ(many.result.details_json(), one.result.details_json()) << threads << " threads";
      EXPECT_EQ(many.result.summary_json(0.0), one.result.summary_json(0.0)) << threads << " threads";
      EXPECT_EQ(many.result.hota_idf1_json(), one.result.hota_idf1_json()) << threads << " threads";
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

namespace mot3d::eval {
namespace {

// A hand-made gap: one car driving along x at 8 m/s, annotated at 0, 4, 8 and 12 m in four samples half a
// second apart, its two middle boxes with no lidar or radar point (so the devkit drops them and fills the
// gap back in), and a tracker that follows it exactly. The correct linear fill puts the car at 4 and 8 m;
// the devkit's swapped weights (issue #1141) give the left box the weight (t_right - t) / (t_right - t_left):
// 2/3 of the way at 0.5 s (8 m) and 1/3 at 1.0 s (4 m), mirrored. Then each middle frame's GT is 4 m
// from the track, beyond the 2 m threshold: a miss and a false positive each.
io::NuscenesDataset gap_dataset() {
  const std::map<std::string, std::string> tables = testing::nuscenes_scene_tables(4, "scene-0103");
  std::unordered_map<std::string, std::string> t(tables.begin(), tables.end());
  t["instance"] = R"([{"token": "car", "category_token": "c1"}])";
  std::string anns = "[";
  for (int k = 0; k < 4; ++k) {
    const int points = (k == 1 || k == 2) ? 0 : 50;
    anns += fmt::format(
        R"({}{{"token": "a{}", "sample_token": "p{}", "instance_token": "car", "attribute_tokens": [],
            "translation": [{}, 10, 0.8], "size": [1.8, 4.4, 1.5], "rotation": [1, 0, 0, 0], "num_lidar_pts": {}, "num_radar_pts": 0}})",
        k == 0 ? "" : ", ", k, k, 4 * k, points);
  }
  t["sample_annotation"] = anns + "]";
  return io::parse_nuscenes_dataset(t, "v1.0-mini");
}

io::NuscenesSubmission gap_tracks() {
  std::string results;
  for (int k = 0; k < 4; ++k) {
    results += fmt::format(
        R"({}"p{}": [{{"sample_token": "p{}", "translation": [{}, 10, 0.8], "size": [1.8, 4.4, 1.5], "rotation": [1, 0, 0, 0],
            "velocity": [8, 0], "tracking_id": "t1", "tracking_name": "car", "tracking_score": 0.9}}])",
        k ? ", " : "", k, k, 4 * k);
  }
  return io::parse_nuscenes_submission(fmt::format(R"({{"meta": {{}}, "results": {{{}}}}})", results), "gap.json",
                                       io::NuscenesSubmissionKind::kTracking);
}

TEST(NuscenesDevkit, AGapOfTwoKeyFramesIsFilledCorrectlyByDefaultAndMirroredInCompat) {
  const io::NuscenesDataset d = gap_dataset();
  const auto scenes = io::scenes_in_split(d, "mini_val");
  const io::NuscenesSubmission tracks = gap_tracks();
  const NuscenesClassResult right = evaluate_nuscenes_tracking(d, scenes, tracks).classes[2];
  ASSERT_EQ(right.name, "car");
  expect_label_metrics(right,
                       {{"gt", 4}, {"tp", 4}, {"fp", 0}, {"fn", 0}, {"frag", 0}, {"mota", 1}, {"motp", 0}, {"lgd", 0}});
  EXPECT_DOUBLE_EQ(right.label_metric("amota"), 1.0);  // every threshold 0.9, MOTAR 1
  // Tracked exactly: HOTA and IDF1 are 1 too.
  EXPECT_DOUBLE_EQ(right.HOTA, 1.0);
  EXPECT_DOUBLE_EQ(right.IDF1, 1.0);
  NuscenesDevkitOptions compat;
  compat.compat_interpolation = true;
  const NuscenesClassResult devkit = evaluate_nuscenes_tracking(d, scenes, tracks, compat).classes[2];
  EXPECT_EQ(devkit.label_metric("tp"), 2);
  EXPECT_EQ(devkit.label_metric("fp"), 2);
  EXPECT_EQ(devkit.label_metric("fn"), 2);
  EXPECT_EQ(devkit.label_metric("ids"), 0);
  EXPECT_EQ(devkit.label_metric("frag"), 1);
  EXPECT_EQ(devkit.label_metric("mota"), 0.0);   // 1 - (2 + 0 + 2) / 4
  EXPECT_EQ(devkit.label_metric("lgd"), 1.0);    // two frames unmatched, half a second each
  EXPECT_EQ(devkit.label_metric("motar"), 0.0);  // 1 - ((2 + 2) - 0.5 * 4) / (0.5 * 4)
  EXPECT_DOUBLE_EQ(devkit.label_metric("amota"), 0.0);
  // Two of four frames matched, at distance 0: DetA = 2 / (2 + 2 + 2) at every alpha; the one ID pair has
  // TPA 2, FNA 2, FPA 2: AssA 1/3 too; IDF1 = 2 IDTP / (2 IDTP + IDFN + IDFP) = 4 / 8.
  EXPECT_NEAR(devkit.DetA, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(devkit.AssA, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(devkit.HOTA, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(devkit.IDF1, 0.5, 1e-12);
  // Recall 0.5 at most: the 22 grid points above it are unreached (NaN), the 18 from 0.1 to 0.5 at 0.9.
  const auto& confidence = devkit.detail("confidence");
  EXPECT_EQ(std::count_if(confidence.begin(), confidence.end(), [](double c) { return std::isnan(c); }), 22);
  EXPECT_DOUBLE_EQ(confidence.back(), 0.9);
}

TEST(NuscenesDevkit, NumpysArithmeticIsReproduced) {
  using namespace nuscenes_detail;
  // np.linspace(0.1, 1, 40).round(12)[:3] and its last; np.interp at and between points and to the right.
  const std::vector<double> grid = recall_grid(0.1, 1.0, 40);
  EXPECT_EQ(grid.size(), 40u);
  EXPECT_EQ(grid[1], 0.123076923077);
  EXPECT_EQ(grid[39], 1.0);
  const std::vector<double> xp{0.25, 0.5, 0.75}, fp{0.9, 0.6, 0.3};
  EXPECT_EQ(numpy_interp(0.5, xp, fp, 0.0), 0.6);
  EXPECT_EQ(numpy_interp(0.1, xp, fp, 0.0), 0.9);
  EXPECT_EQ(numpy_interp(0.8, xp, fp, 0.0), 0.0);
  EXPECT_EQ(numpy_interp(0.625, xp, fp, 0.0), 0.44999999999999996);  // numpy's arithmetic
  // np.add.reduce of 1 / (i + 3) for i in 0..8 (numpy 1.24: 1.5198773448773446; one by one: ...448).
  std::vector<double> v;
  for (int i = 0; i < 9; ++i) v.push_back(1.0 / (i + 3));
  double sequential = 0.0;
  for (const double x : v) sequential += x;
  EXPECT_EQ(numpy_sum(v), 1.5198773448773446);
  EXPECT_EQ(sequential, 1.5198773448773448);
}

}  // namespace
}  // namespace mot3d::eval

namespace mot3d::eval {
namespace {

// One car followed by hand, ten frames: found in 0-1, a far box in 2-4 (three misses, three false
// positives), found in 5, found by another ID in 6 (a switch), no box in 7, that other ID in 8-9. By
// motmetrics' definitions: 5 matches, 1 switch, 4 misses, 3 FP; tracked 6 of 10 (neither MT nor ML); FRAG
// 2 (tracked then lost at 2 and at 7, found again after each); TID 0 (found at once); LGD 3 frames (2-4)
// of 0.5 s. A second scene holds two cars 1 m apart with two boxes near both, which the assignment pairs
// the short way (0.4 + 0.2 m, not 1.0 + 1.2 m): two more matches, MOTP over all eight.
TEST(NuscenesDevkit, EventsOfOneObjectGiveMotmetricsFragTidAndLgd) {
  using nuscenes_detail::FrameBox;
  using nuscenes_detail::Scene;
  const auto box = [](double x, std::string id) { return FrameBox{Eigen::Vector3d(x, 0, 0), std::move(id), 0, 1.0}; };
  Scene g, p;
  for (int k = 0; k < 10; ++k) {
    g.timestamps.push_back(500'000 * k);
    p.timestamps.push_back(500'000 * k);
    g.frames.push_back({box(10.0 * k, "car")});
    std::vector<FrameBox> f;
    if (k <= 1 || k == 5) f.push_back(box(10.0 * k + 0.5, "a"));
    if (k >= 2 && k <= 4) f.push_back(box(10.0 * k + 5.0, "a"));
    if (k == 6 || k >= 8) f.push_back(box(10.0 * k + 0.5, "b"));
    p.frames.push_back(std::move(f));
  }
  NuscenesDevkitOptions o;
  const NuscenesClassResult one = nuscenes_detail::evaluate_scenes({g}, {p}, 0, "car", o);
  expect_label_metrics(
      one, {{"tp", 5}, {"ids", 1}, {"fn", 4}, {"fp", 3}, {"mt", 0}, {"ml", 0}, {"frag", 2}, {"tid", 0}, {"lgd", 1.5}});
  EXPECT_NEAR(one.label_metric("motp"), 0.5, 1e-12);

  Scene g2, p2;
  g2.timestamps = p2.timestamps = {0};
  g2.frames.push_back({box(0.0, "B"), box(1.0, "C")});
  p2.frames.push_back({box(0.4, "b"), box(1.2, "c")});
  const NuscenesClassResult two = nuscenes_detail::evaluate_scenes({g, g2}, {p, p2}, 0, "car", o);
  EXPECT_EQ(two.label_metric("tp"), 7);
  EXPECT_EQ(two.label_metric("ids"), 1);
  EXPECT_NEAR(two.label_metric("motp"), (6 * 0.5 + 0.4 + 0.2) / 8.0, 1e-12);
}

}  // namespace
}  // namespace mot3d::eval
