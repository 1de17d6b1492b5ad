// mot3d tune on Waymo data: each configuration tracked and scored as `mot3d track --format waymo` and
// `mot3d eval --format waymo` would, folds over the contexts, bad requests refused before a search.

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "../support/test_support.hpp"
#include "mot3d/io/waymo.hpp"
#include "mot3d/pipeline/tune.hpp"
#include "mot3d/pipeline/waymo_eval.hpp"
#include "mot3d/pipeline/waymo_track.hpp"
#include "mot3d/sim/waymo_scenario.hpp"

namespace mot3d {
namespace {

using testing::TempDir;

void write_set(const TempDir& dir, int contexts = 4) {
  sim::WaymoScenarioOptions o;
  o.seed = 7;
  o.contexts = contexts;
  o.frames = 40;
  (void)sim::write_waymo_scenario(o, dir.path());
}

TuneRequest request(const TempDir& dir) {
  TuneRequest r;
  r.format = TuneFormat::kWaymo;
  r.detections = {dir / "detections.bin"};
  r.ground_truth = dir / "gt.bin";
  r.poses = dir / "poses";
  r.classes = {"Vehicle"};
  r.parameters = {parse_tune_parameter("max_age=1,3"), parse_tune_parameter("min_hits=1,3")};
  return r;
}

/// Each type's LEVEL_2 MOTA and HOTA (fractions, in Label.Type order) of `t` tracked and its tracks
/// evaluated against `ground_truth`, through the CLI's path.
std::vector<std::pair<double, double>> track_then_eval(const WaymoTrackRequest& t,
                                                       const std::filesystem::path& ground_truth) {
  (void)run_waymo_tracking(t);
  WaymoEvalRequest e;
  e.ground_truth = ground_truth;
  e.results = t.out;
  e.identity = true;
  const WaymoEvalRun run = run_waymo_evaluation(e);
  std::vector<std::pair<double, double>> out;
  for (const eval::WaymoIdentityFigures& f : run.identity) {
    double mota = NAN;
    for (const eval::WaymoBreakdown& b : run.breakdowns) {
      if (b.type == f.type && b.range < 0 && b.level == 2) mota = static_cast<double>(b.mota);
    }
    out.emplace_back(mota, eval::HotaResult::mean(f.hota.HOTA));
  }
  return out;
}

TEST(TuneWaymo, TheBestConfigScoresWhatTrackThenEvalGive) {
  TempDir dir;
  write_set(dir);
  TuneRequest r = request(dir);
  r.search = TuneSearch::kGrid;
  r.threads = 2;
  const TuneResult result = run_tuning(r);
  EXPECT_EQ(result.dataset, "waymo");
  EXPECT_EQ(result.primary, "MOTA/L2");
  ASSERT_EQ(result.classes.size(), 1u);
  EXPECT_EQ(result.evaluations, 5);  // the waymo preset's base (max_age 2, min_hits 3) and the grid's four
  const TunedClass& best = result.classes[0];
  EXPECT_GT(best.score.primary, 30.0);  // a tracker, not noise
  EXPECT_NEAR(best.score.objective, 0.5 * best.score.primary + 0.5 * best.score.hota, 1e-12);

  const auto yaml = dir / "best.yaml";
  { std::ofstream(yaml) << result.yaml("test"); }
  WaymoTrackRequest t;
  t.detections = dir / "detections.bin";
  t.poses = dir / "poses";
  t.config = yaml;
  t.classes = {"Vehicle"};
  t.out = dir / "tracks.bin";
  const auto [mota, hota] = track_then_eval(t, dir / "gt.bin").at(0);  // Vehicle
  EXPECT_DOUBLE_EQ(best.score.primary, 100.0 * mota);
  EXPECT_DOUBLE_EQ(best.score.hota, 100.0 * hota);
}

TEST(TuneWaymo, FoldsSplitTheContextsInNameOrderAndScoreOutOfFold) {
  TempDir dir;
  write_set(dir, 5);
  TuneRequest r = request(dir);
  r.folds = 2;
  r.primary_weight = 1.0;  // MOTA alone
  const TuneResult result = run_tuning(r);
  ASSERT_EQ(result.folds.size(), 2u);
  EXPECT_EQ(result.folds[0].tuned_on.size(), 3u);
  EXPECT_EQ(result.folds[1].tuned_on.size(), 2u);
  EXPECT_EQ(result.folds[0].tuned_on, result.folds[1].reported_on);
  EXPECT_LT(result.folds[0].tuned_on[0], result.folds[1].tuned_on[0]);
  ASSERT_EQ(result.out_of_fold.size(), 1u);
  EXPECT_TRUE(std::isfinite(result.out_of_fold[0].primary));
  EXPECT_EQ(result.out_of_fold[0].objective, result.out_of_fold[0].primary);
  // When both folds chose the whole set's config, out of fold is the whole set's figure.
  if (result.folds[0].classes[0].chosen == result.classes[0].chosen &&
      result.folds[1].classes[0].chosen == result.classes[0].chosen) {
    EXPECT_DOUBLE_EQ(result.out_of_fold[0].primary, result.classes[0].score.primary);
  }
}

TEST(TuneWaymo, BadRequestsAreRefusedBeforeASearch) {
  TempDir dir;
  write_set(dir, 2);
  {
    TuneRequest r = request(dir);
    r.seqmap = dir / "seqmap.txt";
    EXPECT_THROW((void)run_tuning(r), std::invalid_argument);
  }
  {
    TuneRequest r = request(dir);
    r.compat = "ab3dmot-2020";
    EXPECT_THROW((void)run_tuning(r), std::invalid_argument);
  }
  {
    TuneRequest r = request(dir);
    r.preset = "kitti-2020";  // another dataset's classes
    EXPECT_THROW((void)run_tuning(r), std::invalid_argument);
  }
  {
    TuneRequest r = request(dir);
    r.format = TuneFormat::kKitti;  // the waymo preset on KITTI-format data
    r.preset = "waymo";
    r.detections = {dir.path()};
    r.ground_truth = dir.path();
    r.seqmap = dir / "gt.bin";
    EXPECT_THROW((void)run_tuning(r), std::invalid_argument);
  }
  {
    // Detections of a context the ground truth lacks: the error names it.
    std::vector<io::WaymoObject> d = io::read_waymo_objects(dir / "detections.bin");
    d.front().context_name = "elsewhere";
    io::write_waymo_objects(dir / "other.bin", d);
    TuneRequest r = request(dir);
    r.detections = {dir / "other.bin"};
    r.poses.reset();
    try {
      (void)run_tuning(r);
      ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("context elsewhere is not in the ground truth"), std::string::npos)
          << e.what();
    }
  }
  {
    // Ground truth of TYPE_UNKNOWN alone: nothing to score.
    std::vector<io::WaymoObject> g = io::read_waymo_objects(dir / "gt.bin");
    for (io::WaymoObject& o : g) o.type = io::WaymoType::kUnknown;
    io::write_waymo_objects(dir / "unknown.bin", g);
    TuneRequest r = request(dir);
    r.ground_truth = dir / "unknown.bin";
    EXPECT_THROW((void)run_tuning(r), std::invalid_argument);
  }
  {
    TuneRequest r = request(dir);
    r.folds = 2;
    write_set(dir, 1);  // one context: nothing to fold
    EXPECT_THROW((void)run_tuning(r), std::invalid_argument);
  }
}

// waymo-mot3d was tuned on mot3d's own simulated sets; waymo_synth comes from another generator (the shared
// data's README), so tracking its simulated tracker's boxes as detections is a check the tuning never saw.
TEST(WaymoMot3d, BeatsTheWaymoPresetOnWaymoSynthOnEveryTypesMotaAndHota) {
  MOT3D_REQUIRE_DATA(data);
  const std::filesystem::path synth = data / "reference" / "waymo_synth";
  TempDir dir;
  const auto figures = [&](const char* preset) {
    WaymoTrackRequest t;
    t.detections = synth / "pred.bin";
    t.poses = synth / "poses";
    t.preset = preset;
    t.out = dir / (std::string(preset) + ".bin");
    return track_then_eval(t, synth / "gt.bin");
  };
  const auto base = figures("waymo");
  const auto tuned = figures("waymo-mot3d");
  ASSERT_EQ(tuned.size(), 4u);
  for (std::size_t t = 0; t < 4; ++t) {
    EXPECT_GT(tuned[t].first, base[t].first + 0.005) << "type " << t + 1;
    EXPECT_GT(tuned[t].second, base[t].second + 0.005) << "type " << t + 1;
  }
  // The figures of docs/presets-and-tuning.md (On the Waymo Open Dataset).
  const double mota[4] = {0.7078, 0.8568, 0.5089, 0.8079}, hota[4] = {0.72478, 0.73114, 0.57957, 0.67181};
  for (std::size_t t = 0; t < 4; ++t) {
    EXPECT_NEAR(tuned[t].first, mota[t], 5e-5) << "type " << t + 1;
    EXPECT_NEAR(tuned[t].second, hota[t], 5e-6) << "type " << t + 1;
  }
}

}  // namespace
}  // namespace mot3d
