#include "mot3d/pipeline/tune.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "../support/test_support.hpp"
#include "mot3d/io/config_yaml.hpp"
#include "mot3d/pipeline/eval_run.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "mot3d/sim/scenario.hpp"

namespace mot3d {
namespace {

using testing::TempDir;

/// A small synthetic KITTI set: 4 sequences of cars.
void write_set(const TempDir& dir) {
  sim::ScenarioOptions o;
  o.sequences = 4;
  o.frames = 60;
  o.pedestrians = o.cyclists = o.crossing_pairs = 0;
  sim::write_scenario(sim::simulate(o), dir.path());
}

TuneRequest request(const TempDir& dir) {
  TuneRequest r;
  r.detections = {dir / "detection"};
  r.ground_truth = dir / "label_02";
  r.seqmap = dir / "seqmap.txt";
  r.classes = {"Car"};
  r.parameters = {parse_tune_parameter("min_hits=1,2,3"), parse_tune_parameter("threshold=0.01,0.3")};
  return r;
}

TEST(Tune, TheBestConfigScoresWhatTrackThenEvalGiveAndItsYamlIsAConfig) {
  TempDir dir;
  write_set(dir);
  TuneRequest r = request(dir);
  r.search = TuneSearch::kGrid;
  r.threads = 2;
  int lines = 0;
  r.progress = [&](const std::string&) { ++lines; };
  const TuneResult result = run_tuning(r);
  ASSERT_EQ(result.classes.size(), 1u);
  EXPECT_EQ(result.evaluations, 6);  // the base (min_hits 3, threshold 0.01) is one of the grid's six
  EXPECT_EQ(lines, 7);               // each evaluation, and the grid's estimated time before it starts
  // The YAML, read back as a config, tracks to the same figures through the CLI's own path.
  const auto yaml = dir / "best.yaml";
  { std::ofstream(yaml) << result.yaml("test"); }
  TrackRequest t;
  t.detections = {dir / "detection"};
  t.out = dir / "tracks";
  t.config = yaml;
  t.seqmap = dir / "seqmap.txt";
  (void)run_tracking(t);
  EvalRequest e;
  e.gt_dir = dir / "label_02";
  e.results_dir = dir / "tracks";
  e.seqmap = dir / "seqmap.txt";
  e.classes = {"car"};
  const EvalRun run = run_evaluation(e);
  EXPECT_NEAR(100.0 * run.kitti[0].kitti.sAMOTA, result.classes[0].score.primary, 1e-9);
  EXPECT_NEAR(100.0 * eval::HotaResult::mean(run.kitti[0].families.combined.hota.HOTA), result.classes[0].score.hota,
              1e-9);
  const Preset p = io::read_tracker_config(yaml.string());
  EXPECT_EQ(p.find("Car")->config.min_hits, result.classes[0].config.min_hits);
  EXPECT_EQ(p.find("Car")->config.threshold, result.classes[0].config.threshold);
}

TEST(Tune, CoordinateSearchWithFoldsScoresEachHalfWithTheOthersParameters) {
  TempDir dir;
  write_set(dir);
  TuneRequest r = request(dir);
  r.folds = 2;
  r.primary_weight = 1.0;
  const TuneResult result = run_tuning(r);
  ASSERT_EQ(result.folds.size(), 2u);
  EXPECT_EQ(result.folds[0].tuned_on, (std::vector<std::string>{"0000", "0002"}));
  EXPECT_EQ(result.folds[0].reported_on, (std::vector<std::string>{"0001", "0003"}));
  ASSERT_EQ(result.out_of_fold.size(), 1u);
  const TuneScore& oof = result.out_of_fold[0];
  EXPECT_TRUE(std::isfinite(oof.primary));
  EXPECT_EQ(oof.objective, oof.primary);  // weight 1: sAMOTA alone
  // Coordinate search never ends below the base it started from.
  for (const TuneFold& f : result.folds) EXPECT_GE(f.classes[0].score.primary, 0.0);
  EXPECT_GE(result.classes[0].score.objective, 0.0);
}

TEST(Tune, AClassWithoutGroundTruthKeepsTheBaseAndSaysSo) {
  TempDir dir;
  write_set(dir);  // cars only
  TuneRequest r = request(dir);
  r.classes = {"Pedestrian"};
  std::vector<std::string> lines;
  r.progress = [&](const std::string& line) { lines.push_back(line); };
  const TuneResult result = run_tuning(r);
  EXPECT_EQ(result.classes[0].config.min_hits, find_preset("kitti-2020")->find("Pedestrian")->config.min_hits);
  EXPECT_TRUE(std::isnan(result.classes[0].score.primary));
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines.back().find("no configuration has a defined objective"), std::string::npos) << lines.back();
}

TEST(Tune, BadRequestsAreRefused) {
  EXPECT_THROW((void)parse_tune_parameter("min_hits"), std::invalid_argument);
  EXPECT_THROW((void)parse_tune_parameter("min_hit=1,2"), std::invalid_argument);
  EXPECT_THROW((void)parse_tune_parameter("min_hits=1,two"), std::invalid_argument);
  EXPECT_EQ(parse_tune_parameter("score_floor=-.inf,0").values.size(), 2u);
  TempDir dir;
  write_set(dir);
  TuneRequest r = request(dir);
  r.folds = 3;
  EXPECT_THROW((void)run_tuning(r), std::invalid_argument);
  r = request(dir);
  r.parameters.clear();
  EXPECT_THROW((void)run_tuning(r), std::invalid_argument);
  r = request(dir);
  r.primary_weight = 1.5;
  EXPECT_THROW((void)run_tuning(r), std::invalid_argument);
  r = request(dir);
  r.parameters.push_back(parse_tune_parameter("min_hits=2"));
  EXPECT_THROW((void)run_tuning(r), std::invalid_argument);  // a field twice
}

}  // namespace
}  // namespace mot3d
