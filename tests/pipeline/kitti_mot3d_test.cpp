// The goals of the kitti-mot3d presets on KITTI val (PointRCNN, 3D IoU 0.25, the default evaluation), and
// `mot3d tune` finding their parameters from the commands in docs/presets-and-tuning.md:
// - kitti-mot3d: better than kitti-2020 and kitti-2022 on every class in sAMOTA and HOTA, in fold and out of
//   fold;
// - kitti-mot3d-ego, with the real ego motion (the shared oxts): better than the AB3DMOT 2022 release with
//   its own ego compensation on every class in sAMOTA and HOTA, in fold and out of fold. The release's
//   figures are computed here from its tracks as `--compat ab3dmot-2022` writes them (Reference2022 checks
//   those against the release's own files and its published table).

#include <gtest/gtest.h>

#include <fmt/format.h>

#include "mot3d/pipeline/eval_run.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "mot3d/pipeline/tune.hpp"
#include "test_support.hpp"

namespace mot3d {
namespace {

namespace fs = std::filesystem;

constexpr const char* kClasses[3] = {"Car", "Pedestrian", "Cyclist"};

struct Figures {
  double samota[3], hota[3];  // car, pedestrian, cyclist
};

/// Every class of KITTI val tracked with `preset` into `out` (with the oxts when `oxts`, in `compat` when
/// given) and evaluated by default.
Figures figures_of(
    const fs::path& data, const char* preset, const fs::path& out, bool oxts = false, const char* compat = nullptr) {
  TrackRequest t;
  for (const char* c : kClasses) t.detections.push_back(data / fmt::format("kitti/detection/pointrcnn_{}_val", c));
  t.out = out;
  t.preset = preset;
  t.seqmap = data / "kitti/seqmap_val.txt";
  if (oxts) {
    t.oxts = data / "kitti/oxts/training";
    t.calib = data / "kitti/calib/training";
  }
  if (compat != nullptr) t.compat = compat;
  (void)run_tracking(t);
  EvalRequest e;
  e.gt_dir = data / "kitti/label_02";
  e.results_dir = t.out;
  e.seqmap = t.seqmap;
  const EvalRun run = run_evaluation(e);
  Figures f{};
  for (std::size_t c = 0; c < 3; ++c) {
    f.samota[c] = 100.0 * run.kitti[c].kitti.sAMOTA;
    f.hota[c] = 100.0 * eval::HotaResult::mean(run.kitti[c].families.combined.hota.HOTA);
  }
  return f;
}

TEST(KittiMot3d, BeatsKitti2020AndKitti2022OnEveryClassInSamotaAndHota) {
  MOT3D_REQUIRE_DATA(data);
  testing::TempDir dir;
  const Figures a = figures_of(data, "kitti-2020", dir / "kitti-2020");
  const Figures b = figures_of(data, "kitti-2022", dir / "kitti-2022");
  const Figures m = figures_of(data, "kitti-mot3d", dir / "kitti-mot3d");
  for (int c = 0; c < 3; ++c) {
    SCOPED_TRACE(c);
    EXPECT_GT(m.samota[c], std::max(a.samota[c], b.samota[c]));
    EXPECT_GT(m.hota[c], std::max(a.hota[c], b.hota[c]));
  }
  // The figures of docs/presets-and-tuning.md.
  EXPECT_NEAR(m.samota[0], 93.52, 0.005);
  EXPECT_NEAR(m.hota[1], 46.41, 0.005);
  EXPECT_NEAR(m.samota[2], 95.69, 0.005);
}

TEST(KittiMot3d, TuneReproducesTheCyclistParametersAndTheGoalHoldsOutOfFold) {
  MOT3D_REQUIRE_DATA(data);
  TuneRequest r;
  r.detections = {data / "kitti/detection/pointrcnn_Cyclist_val"};
  r.ground_truth = data / "kitti/label_02";
  r.seqmap = data / "kitti/seqmap_val.txt";
  r.preset = "kitti-2022";
  r.classes = {"Cyclist"};
  for (const char* p : {"min_hits=1,2,3", "max_age=2,4,6", "score_decay=0,1,2", "two_stage_score=-.inf,1,2"}) {
    r.parameters.push_back(parse_tune_parameter(p));
  }
  r.folds = 2;
  r.threads = 2;
  const TuneResult result = run_tuning(r);
  const TrackerConfig& shipped = find_preset("kitti-mot3d")->find("Cyclist")->config;
  const TrackerConfig& tuned = result.classes[0].config;
  EXPECT_EQ(tuned.min_hits, shipped.min_hits);
  EXPECT_EQ(tuned.max_age, shipped.max_age);
  EXPECT_EQ(tuned.score_decay, shipped.score_decay);
  EXPECT_EQ(tuned.two_stage_score, shipped.two_stage_score);
  // Out of fold, still past kitti-2022's 95.15 / 42.13 and kitti-2020's 87.27 / 47.77.
  EXPECT_GT(result.out_of_fold[0].primary, 95.15);
  EXPECT_GT(result.out_of_fold[0].hota, 47.77);
}

Figures release_figures(const fs::path& data) {
  testing::TempDir dir;
  return figures_of(data, "kitti-2022", dir.path() / "release", true, "ab3dmot-2022");
}

TEST(KittiMot3dEgo, BeatsTheReleaseWithItsPosesOnEveryClassInFold) {
  MOT3D_REQUIRE_DATA(data);
  testing::TempDir dir;
  const Figures release = release_figures(data);
  // The release's figures of the issue and docs/presets-and-tuning.md.
  EXPECT_NEAR(release.samota[0], 93.55, 0.005);
  EXPECT_NEAR(release.hota[1], 35.54, 0.005);
  EXPECT_NEAR(release.samota[2], 95.59, 0.005);
  const Figures m = figures_of(data, "kitti-mot3d-ego", dir.path() / "ego", true);
  for (std::size_t c = 0; c < 3; ++c) {
    SCOPED_TRACE(kClasses[c]);
    EXPECT_GT(m.samota[c], release.samota[c]);
    EXPECT_GT(m.hota[c], release.hota[c]);
  }
  EXPECT_NEAR(m.samota[0], 95.42, 0.005);
  EXPECT_NEAR(m.hota[1], 45.57, 0.005);
  EXPECT_NEAR(m.samota[2], 95.70, 0.005);
}

/// The request of docs/presets-and-tuning.md's search for one class, without its fields: KITTI val with the
/// oxts, from kitti-mot3d, the margin over kitti-2022 as the objective.
TuneRequest ego_request(const fs::path& data, const char* cls) {
  TuneRequest r;
  r.detections = {data / fmt::format("kitti/detection/pointrcnn_{}_val", cls)};
  r.ground_truth = data / "kitti/label_02";
  r.seqmap = data / "kitti/seqmap_val.txt";
  r.oxts = data / "kitti/oxts/training";
  r.calib = data / "kitti/calib/training";
  r.preset = "kitti-mot3d";
  r.baseline = "kitti-2022";
  r.classes = {cls};
  r.threads = 2;
  return r;
}

/// That search, with its fields and two folds.
TuneResult tune_class(const fs::path& data, const char* cls) {
  TuneRequest r = ego_request(data, cls);
  const std::vector<const char*> fields =
      std::string_view(cls) == "Pedestrian"
          ? std::vector<const char*>{"score_decay=0,0.5,1,2", "min_report_score=-.inf,0,1,2",
                                     "two_stage_score=-.inf,0,1,2"}
          : std::vector<const char*>{"min_hits=1,2,3", "max_age=2,4,6", "score_decay=0,1,2",
                                     "two_stage_score=-.inf,1,2"};
  for (const char* p : fields) r.parameters.push_back(parse_tune_parameter(p));
  r.folds = 2;
  return run_tuning(r);
}

/// One class a test. The sanitizer build (Debug) runs them over a hundred times slower than Release, where
/// the three take 7 s together: there the search's code is checked on Cyclist, the cheapest, and the
/// figures on every class in the Release run.
class KittiMot3dEgoSearch : public ::testing::TestWithParam<std::size_t> {};

TEST_P(KittiMot3dEgoSearch, FindsThePresetAndTheGoalHoldsOutOfFold) {
  MOT3D_REQUIRE_DATA(data);
  const std::size_t c = GetParam();
#ifndef NDEBUG
  if (c != 2) GTEST_SKIP() << "asserted in the Release build; the sanitizer build searches Cyclist only";
#endif
  const Figures release = release_figures(data);
  const Preset* shipped = find_preset("kitti-mot3d-ego");
  ASSERT_NE(shipped, nullptr);
  const TuneResult result = tune_class(data, kClasses[c]);
  const TrackerConfig& tuned = result.classes[0].config;
  const TrackerConfig& preset = shipped->find(kClasses[c])->config;
  EXPECT_EQ(tuned.min_hits, preset.min_hits);
  EXPECT_EQ(tuned.max_age, preset.max_age);
  EXPECT_EQ(tuned.score_decay, preset.score_decay);
  EXPECT_EQ(tuned.min_report_score, preset.min_report_score);
  EXPECT_EQ(tuned.two_stage_score, preset.two_stage_score);
  // Each half tracked with the parameters the other half chose: still past the release on both figures.
  ASSERT_EQ(result.out_of_fold.size(), 1u);
  EXPECT_GT(result.out_of_fold[0].primary, release.samota[c]);
  EXPECT_GT(result.out_of_fold[0].hota, release.hota[c]);
  // And past the baseline, kitti-2022 with the same (rigid) compensation, on both: a positive margin.
  ASSERT_EQ(result.baseline.size(), 1u);
  EXPECT_GT(result.out_of_fold[0].primary, result.baseline[0].primary);
  EXPECT_GT(result.out_of_fold[0].hota, result.baseline[0].hota);
  EXPECT_GT(result.out_of_fold[0].objective, 0.0);
}

INSTANTIATE_TEST_SUITE_P(EveryClass,
                         KittiMot3dEgoSearch,
                         ::testing::Values(0u, 1u, 2u),
                         [](const ::testing::TestParamInfo<std::size_t>& p) { return std::string(kClasses[p.param]); });

TEST(KittiMot3dEgo, TheMarginObjectiveNeedsAKnownBaselineOfTheDataset) {
  MOT3D_REQUIRE_DATA(data);
  TuneRequest r = ego_request(data, "Car");
  r.parameters.push_back(parse_tune_parameter("min_hits=1,3"));
  r.baseline = "no-such-preset";
  EXPECT_THROW((void)run_tuning(r), std::invalid_argument);
  r.baseline = "nuscenes-2022";
  EXPECT_THROW((void)run_tuning(r), std::invalid_argument);
}

}  // namespace
}  // namespace mot3d
