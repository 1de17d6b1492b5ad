// The kitti-mot3d preset's goal on KITTI val (PointRCNN, 3D IoU 0.25, the default evaluation): better than
// kitti-2020 and kitti-2022 on every class in sAMOTA and HOTA, and `mot3d tune` reproducing a class's
// parameters out of fold from the command in docs/presets-and-tuning.md.

#include <gtest/gtest.h>

#include "mot3d/pipeline/eval_run.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "mot3d/pipeline/tune.hpp"
#include "test_support.hpp"

namespace mot3d {
namespace {

struct Figures {
  double samota[3], hota[3];  // car, pedestrian, cyclist
};

Figures figures_of(const std::filesystem::path& data, const char* preset, const testing::TempDir& dir) {
  TrackRequest t;
  const auto det = data / "kitti/detection";
  t.detections = {det / "pointrcnn_Car_val", det / "pointrcnn_Pedestrian_val", det / "pointrcnn_Cyclist_val"};
  t.out = dir / preset;
  t.preset = preset;
  t.seqmap = data / "kitti/seqmap_val.txt";
  (void)run_tracking(t);
  EvalRequest e;
  e.gt_dir = data / "kitti/label_02";
  e.results_dir = t.out;
  e.seqmap = t.seqmap;
  const EvalRun run = run_evaluation(e);
  Figures f{};
  for (int c = 0; c < 3; ++c) {
    f.samota[c] = 100.0 * run.kitti[static_cast<std::size_t>(c)].kitti.sAMOTA;
    f.hota[c] = 100.0 * eval::HotaResult::mean(run.kitti[static_cast<std::size_t>(c)].families.combined.hota.HOTA);
  }
  return f;
}

TEST(KittiMot3d, BeatsKitti2020AndKitti2022OnEveryClassInSamotaAndHota) {
  MOT3D_REQUIRE_DATA(data);
  testing::TempDir dir;
  const Figures a = figures_of(data, "kitti-2020", dir);
  const Figures b = figures_of(data, "kitti-2022", dir);
  const Figures m = figures_of(data, "kitti-mot3d", dir);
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
  r.gt_dir = data / "kitti/label_02";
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
  EXPECT_GT(result.out_of_fold[0].samota, 95.15);
  EXPECT_GT(result.out_of_fold[0].hota, 47.77);
}

}  // namespace
}  // namespace mot3d
