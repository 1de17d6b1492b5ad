#include "mot3d/eval/kitti_eval.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "mot3d/eval/metric_families.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d::eval {
namespace {

/// A car box at (x, z) with a 2D box tall enough to count (100 px), as a GT row or a tracker row.
io::KittiObject obj(
    int frame, std::int64_t id, double x, double z, const std::string& type = "Car", double score = 1.0) {
  io::KittiObject o;
  o.frame = frame;
  o.track_id = id;
  o.type = type;
  o.box = Box3D{x, 1.6, z, 0.0, 4.0, 1.8, 1.5};
  o.bbox_2d = {100.0 + 10 * x, 100.0, 200.0 + 10 * x, 200.0};
  o.score = score;
  return o;
}

EvalSequence seq(int frames, std::vector<io::KittiObject> gt, std::vector<io::KittiObject> trk) {
  EvalSequence s;
  s.name = "0000";
  s.gt_file = "gt/0000.txt";
  s.results_file = "res/0000.txt";
  s.first_frame = 0;
  s.n_frames = frames + 1;  // the devkit's count: last_frame_plus_one - first + 1
  s.ground_truth = std::move(gt);
  s.tracks = std::move(trk);
  return s;
}

ClearMetrics at_no_threshold(const std::vector<EvalSequence>& s, EvalOptions o = {}) {
  const ClassResult r = evaluate_class(s, eval_class("car"), o);
  EXPECT_TRUE(r.has_tracks);
  // The first recall point is past every trajectory here (one confidence), so the best pass is the full set.
  return r.best;
}

TEST(KittiEval, PerfectTrackingScoresOne) {
  std::vector<io::KittiObject> gt, trk;
  for (int f = 0; f < 100; ++f) {
    gt.push_back(obj(f, 0, 0, 10 + 0.1 * f));
    gt.push_back(obj(f, 1, 8, 30));
    trk.push_back(obj(f, 5, 0, 10 + 0.1 * f));
    trk.push_back(obj(f, 6, 8, 30));
  }
  const ClassResult r = evaluate_class({seq(100, gt, trk)}, eval_class("car"), {});
  EXPECT_DOUBLE_EQ(r.best.MOTA, 1.0);
  EXPECT_DOUBLE_EQ(r.best.MOTP, 1.0);
  EXPECT_EQ(r.best.TP, 200);
  EXPECT_EQ(r.best.FP, 0);
  EXPECT_EQ(r.best.FN, 0);
  EXPECT_EQ(r.best.IDS, 0);
  EXPECT_DOUBLE_EQ(r.best.MT, 1.0);
  // 200 TPs fill the whole grid: 40 points, sMOTA 1 at each.
  EXPECT_EQ(r.curve.size(), 40u);
  EXPECT_NEAR(r.sAMOTA, 1.0, 1e-12);
}

TEST(KittiEval, FewTruePositivesReachOnlyPartOfTheGrid) {
  // The reference's rule takes at most one threshold per TP: 20 TPs give 19 points (0.025 .. 0.475).
  std::vector<io::KittiObject> gt, trk;
  for (int f = 0; f < 20; ++f) {
    gt.push_back(obj(f, 0, 0, 10 + 0.1 * f));
    trk.push_back(obj(f, 5, 0, 10 + 0.1 * f));
  }
  const ClassResult r = evaluate_class({seq(20, gt, trk)}, eval_class("car"), {});
  EXPECT_EQ(r.curve.size(), 19u);
  EXPECT_NEAR(r.sAMOTA, 19.0 / 40.0, 1e-12);
}

TEST(KittiEval, IdSwitchAndFragmentation) {
  std::vector<io::KittiObject> gt, trk;
  for (int f = 0; f < 6; ++f) {
    gt.push_back(obj(f, 0, 0, 10 + f));
    trk.push_back(obj(f, f < 3 ? 7 : 8, 0, 10 + f));  // the tracker changes ID at frame 3
  }
  const ClearMetrics m = at_no_threshold({seq(6, gt, trk)});
  EXPECT_EQ(m.IDS, 1);
  EXPECT_EQ(m.FRAG, 1);  // an ID switch is also a fragmentation in the devkit
  EXPECT_EQ(m.TP, 6);
  EXPECT_NEAR(m.MOTA, 1.0 - 1.0 / 6.0, 1e-12);
}

TEST(KittiEval, IdChangeAcrossAGapIsAFragmentationNotASwitch) {
  std::vector<io::KittiObject> gt, trk;
  for (int f = 0; f < 7; ++f) {
    gt.push_back(obj(f, 0, 0, 10 + f));
    if (f != 3) trk.push_back(obj(f, f < 3 ? 7 : 8, 0, 10 + f));  // missed at 3, new ID after
  }
  const ClearMetrics m = at_no_threshold({seq(7, gt, trk)});
  EXPECT_EQ(m.IDS, 0);
  EXPECT_EQ(m.FRAG, 1);
  EXPECT_EQ(m.FN, 1);
}

TEST(KittiEval, SameIdAcrossAGapIsAFragmentation) {
  std::vector<io::KittiObject> gt, trk;
  for (int f = 0; f < 7; ++f) {
    gt.push_back(obj(f, 0, 0, 10 + f));
    if (f != 3) trk.push_back(obj(f, 7, 0, 10 + f));
  }
  const ClearMetrics m = at_no_threshold({seq(7, gt, trk)});
  EXPECT_EQ(m.IDS, 0);
  EXPECT_EQ(m.FRAG, 1);
}

TEST(KittiEval, IgnoredVanIsNeitherFnNorFp) {
  std::vector<io::KittiObject> gt, trk;
  for (int f = 0; f < 5; ++f) {
    gt.push_back(obj(f, 0, 0, 10 + f));
    gt.push_back(obj(f, 1, 8, 30, "Van"));  // a van nobody tracks: ignored, not a miss
    trk.push_back(obj(f, 5, 0, 10 + f));
    trk.push_back(obj(f, 6, -8, 30, "Van"));  // a tracker van matching nothing: ignored, not an FP
  }
  const ClearMetrics m = at_no_threshold({seq(5, gt, trk)});
  EXPECT_EQ(m.FN, 0);
  EXPECT_EQ(m.IFN, 5);
  EXPECT_EQ(m.FP, 0);
  EXPECT_EQ(m.ignored_tracker, 5);
  EXPECT_DOUBLE_EQ(m.MOTA, 1.0);
  EXPECT_EQ(m.gt_trajectories, 2);
}

TEST(KittiEval, MatchedVanCountsAsIgnoredTruePositive) {
  std::vector<io::KittiObject> gt{obj(0, 0, 0, 10, "Van")};
  std::vector<io::KittiObject> trk{obj(0, 5, 0, 10)};
  const ClearMetrics m = at_no_threshold({seq(1, gt, trk)});
  EXPECT_EQ(m.TP, 1);
  EXPECT_EQ(m.ITP, 1);
  EXPECT_EQ(m.FP, 0);
}

TEST(KittiEval, TrackerBoxInsideDontCareIsIgnored) {
  std::vector<io::KittiObject> gt{obj(0, 0, 0, 10)};
  io::KittiObject dc = obj(0, -1, 0, 0, "DontCare");
  dc.bbox_2d = {500, 100, 700, 300};
  gt.push_back(dc);
  io::KittiObject inside = obj(0, 6, 30, 50);
  inside.bbox_2d = {520, 120, 640, 260};  // entirely inside the DontCare region
  io::KittiObject half = obj(0, 7, -30, 50);
  half.bbox_2d = {650, 120, 790, 260};  // 50 / 140 of its width inside: not ignored
  const ClearMetrics m = at_no_threshold({seq(1, gt, {obj(0, 5, 0, 10), inside, half})});
  EXPECT_EQ(m.ignored_tracker, 1);
  EXPECT_EQ(m.FP, 1);
}

TEST(KittiEval, SmallTrackerBoxesAreIgnoredUnlessMatched) {
  io::KittiObject tiny = obj(0, 6, 30, 50);
  tiny.bbox_2d = {300, 100, 340, 125};  // 25 px tall: ignored (<= 25)
  io::KittiObject taller = obj(0, 7, -30, 50);
  taller.bbox_2d = {300, 100, 340, 126};  // 26 px: a false positive
  const ClearMetrics m = at_no_threshold({seq(1, {obj(0, 0, 0, 10)}, {obj(0, 5, 0, 10), tiny, taller})});
  EXPECT_EQ(m.ignored_tracker, 1);
  EXPECT_EQ(m.FP, 1);
}

TEST(KittiEval, TruncatedAndOccludedGroundTruthIsIgnored) {
  io::KittiObject truncated = obj(0, 0, 0, 10);
  truncated.truncated = 1;
  io::KittiObject occluded = obj(0, 1, 8, 30);
  occluded.occluded = 3;
  const ClearMetrics m = at_no_threshold({seq(1, {truncated, occluded, obj(0, 2, -8, 30)}, {obj(0, 5, -8, 30)})});
  EXPECT_EQ(m.IFN, 2);
  EXPECT_EQ(m.FN, 0);
  EXPECT_DOUBLE_EQ(m.MOTA, 1.0);
}

TEST(KittiEval, IouThresholdDecidesMatches) {
  // Shifted by 1.6 m along the 4 m length: 3D IoU = 2.4 / 5.6 = 0.4286.
  const std::vector<EvalSequence> s{seq(1, {obj(0, 0, 0, 10)}, {obj(0, 5, 1.6, 10)})};
  EvalOptions o;
  o.threshold = 0.25;
  EXPECT_EQ(at_no_threshold(s, o).TP, 1);
  EXPECT_NEAR(at_no_threshold(s, o).MOTP, 2.4 / 5.6, 1e-12);
  o.threshold = 0.5;
  EXPECT_EQ(at_no_threshold(s, o).TP, 0);
  EXPECT_EQ(at_no_threshold(s, o).FP, 1);
  o.mode = MatchMode::kDistance;
  o.threshold = 2.0;
  EXPECT_EQ(at_no_threshold(s, o).TP, 1);
  EXPECT_NEAR(at_no_threshold(s, o).MOTP, 1.0 - 1.6 / 2.0, 1e-12);
}

TEST(KittiEval, MaximumRecallBelowOneLeavesHighRecallPointsAtZero) {
  // Two GT trajectories; only one is ever tracked: the recall grid stops at 1/2 and sAMOTA counts the
  // missing points as 0.
  std::vector<io::KittiObject> gt, trk;
  for (int f = 0; f < 100; ++f) {
    gt.push_back(obj(f, 0, 0, 10 + 0.1 * f));
    gt.push_back(obj(f, 1, 8, 30));
    trk.push_back(obj(f, 5, 0, 10 + 0.1 * f, "Car", 0.9));
  }
  const ClassResult r = evaluate_class({seq(100, gt, trk)}, eval_class("car"), {});
  ASSERT_EQ(r.curve.size(), 20u);
  EXPECT_NEAR(r.curve.back().recall_point, 0.5, 1e-9);
  // At r = 0.5 with FN = 100 of 200: sMOTA = 1 - (100 - 0.5 * 200) / (0.5 * 200) = 1.
  EXPECT_NEAR(r.curve.back().sMOTA, 1.0, 1e-12);
  EXPECT_NEAR(r.sAMOTA, 20.0 / 40.0, 1e-12);
  EXPECT_NEAR(r.best.recall, 0.5, 1e-12);
}

TEST(KittiEval, ConfidenceThresholdsDropLowScoringTrajectories) {
  std::vector<io::KittiObject> gt, trk;
  for (int f = 0; f < 10; ++f) {
    gt.push_back(obj(f, 0, 0, 10 + f));
    trk.push_back(obj(f, 5, 0, 10 + f, "Car", 0.9));
    trk.push_back(obj(f, 6, -20, 40, "Car", 0.1));  // a false track with a low mean score
  }
  const ClassResult r = evaluate_class({seq(10, gt, trk)}, eval_class("car"), {});
  EXPECT_EQ(r.curve.front().FP, 0);  // the threshold 0.9 drops the false track
  EXPECT_DOUBLE_EQ(r.best.MOTA, 1.0);
  EXPECT_DOUBLE_EQ(r.best.threshold, 0.9);
}

TEST(KittiEval, CompatReproducesTheScoreDriftAndTheDefaultDoesNot) {
  // Eleven scores 0.10 .. 0.20: summed left to right and divided, the mean is 0.15; the reference then
  // sums eleven copies of that mean and divides again, getting 0.14999999999999997 -- below the threshold
  // 0.15 that was taken from this very trajectory, which is therefore dropped at its own threshold.
  const std::vector<double> scores{0.10, 0.11, 0.12, 0.13, 0.14, 0.15, 0.16, 0.17, 0.18, 0.19, 0.20};
  std::vector<io::KittiObject> gt, trk;
  for (int f = 0; f < 11; ++f) {
    gt.push_back(obj(f, 0, 0, 10 + 0.1 * f));
    trk.push_back(obj(f, 5, 0, 10 + 0.1 * f, "Car", scores[f]));
  }
  double mean = 0.0;
  for (double s : scores) mean += s;
  mean /= 11.0;
  double again = 0.0;
  for (int k = 0; k < 11; ++k) again += mean;
  ASSERT_LT(again / 11.0, mean) << "the premise of this test: the re-averaged mean drifts down";
  EvalOptions compat;
  compat.compat = Compat::kAb3dmot2020;
  const ClassResult c = evaluate_class({seq(11, gt, trk)}, eval_class("car"), compat);
  const ClassResult d = evaluate_class({seq(11, gt, trk)}, eval_class("car"), {});
  ASSERT_EQ(c.curve.size(), 10u);
  ASSERT_EQ(d.curve.size(), 10u);
  EXPECT_DOUBLE_EQ(c.curve.front().threshold, mean);
  EXPECT_EQ(c.curve.front().TP, 0) << "compat drops the trajectory at its own threshold";
  EXPECT_EQ(d.curve.front().TP, 11) << "the default keeps it (inclusive threshold, one mean)";
  EXPECT_LT(c.sAMOTA, d.sAMOTA);
}

TEST(KittiEval, RecallThresholdsFollowTheReferenceRule) {
  // 4 TPs over 4 GT with 40 points: each TP moves recall by 0.25, so every score is taken.
  const auto t = recall_thresholds({0.4, 0.1, 0.3, 0.2}, 4, 40);
  ASSERT_EQ(t.size(), 3u);  // the first (zero-recall) point is dropped
  EXPECT_DOUBLE_EQ(t[0].first, 0.3);
  EXPECT_NEAR(t[0].second, 0.025, 1e-12);
  EXPECT_DOUBLE_EQ(t.back().first, 0.1);  // the last TP is always taken
  EXPECT_TRUE(recall_thresholds({}, 0, 40).empty());
}

TEST(KittiEval, DuplicateIdsAndFramesOutsideTheSeqmapAreErrors) {
  const auto error_of = [](const std::vector<io::KittiObject>& trk) {
    std::vector<io::KittiObject> t = trk;
    for (std::size_t i = 0; i < t.size(); ++i) t[i].line = static_cast<int>(i + 1);
    try {
      (void)evaluate_class({seq(3, {obj(0, 0, 0, 10)}, t)}, eval_class("car"), {});
    } catch (const io::ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of({obj(0, 5, 0, 10), obj(0, 5, 3, 10)}), "res/0000.txt:2: track id 5 appears twice in frame 0");
  EXPECT_EQ(error_of({obj(3, 5, 0, 10)}),
            "res/0000.txt:1:1: frame 3 is outside sequence 0000's range 0..2 in the seqmap");
  EXPECT_EQ(error_of({obj(0, 5, 0, 10, "Boat")}), "res/0000.txt:1:3: unknown object type \"Boat\" in tracking results");
  EXPECT_THROW((void)eval_class("boat"), std::invalid_argument);
}

TEST(KittiEval, ClassWithGroundTruthAndNoTracksScoresZeroWithEveryBoxMissed) {
  const ClassResult r = evaluate_class({seq(3, {obj(0, 0, 0, 10), obj(1, 0, 0, 10)}, {})}, eval_class("car"), {});
  EXPECT_TRUE(r.has_ground_truth);
  EXPECT_FALSE(r.has_tracks);
  EXPECT_EQ(r.sAMOTA, 0.0);
  EXPECT_EQ(r.AMOTA, 0.0);
  EXPECT_EQ(r.best.FN, 2);
  EXPECT_EQ(r.best.TP, 0);
  EXPECT_EQ(r.best.MOTA, 0.0);
  EXPECT_TRUE(std::isnan(r.best.MOTP)) << "no true positive: MOTP is undefined";
  EXPECT_EQ(r.best.recall, 0.0);
  EXPECT_TRUE(std::isnan(r.best.precision)) << "no tracker box: precision is undefined";
}

TEST(KittiEval, ClassWithoutGroundTruthHasUndefinedRatesAndCountsItsFalsePositives) {
  const ClassResult r = evaluate_class({seq(3, {}, {obj(0, 5, 0, 10), obj(1, 5, 0, 10)})}, eval_class("car"), {});
  EXPECT_FALSE(r.has_ground_truth);
  EXPECT_TRUE(r.has_tracks);
  EXPECT_TRUE(std::isnan(r.sAMOTA) && std::isnan(r.AMOTA) && std::isnan(r.AMOTP));
  EXPECT_TRUE(std::isnan(r.best.MOTA)) << "MOTA has no ground truth to divide by: undefined, not -inf";
  EXPECT_TRUE(std::isnan(r.best.recall));
  EXPECT_EQ(r.best.FP, 2);
  EXPECT_EQ(r.best.precision, 0.0);
}

TEST(KittiEval, ScoresFarBelowZeroCountInTheDefaultMode) {
  // Any finite score is a confidence: a shift of every score leaves the default mode's figures unchanged.
  std::vector<io::KittiObject> gt, trk;
  for (int f = 0; f < 5; ++f) {
    gt.push_back(obj(f, 0, 0, 10));
    trk.push_back(obj(f, 7, 0, 10, "Car", 0.5));
  }
  const ClassResult base = evaluate_class({seq(6, gt, trk)}, eval_class("car"), {});
  for (io::KittiObject& t : trk) *t.score -= 20000.0;
  const ClassResult shifted = evaluate_class({seq(6, gt, trk)}, eval_class("car"), {});
  EXPECT_EQ(base.best.TP, 5);
  EXPECT_EQ(shifted.best.TP, 5);
  EXPECT_EQ(shifted.sAMOTA, base.sAMOTA);
  EXPECT_EQ(shifted.best.MOTA, base.best.MOTA);
  EvalOptions compat;
  compat.compat = Compat::kAb3dmot2020;  // keeps the reference's -10000 sentinel: such tracks are never counted
  EXPECT_EQ(evaluate_class({seq(6, gt, trk)}, eval_class("car"), compat).best.TP, 0);
}

TEST(KittiEval, NegativeTrackIdsAreTrajectoriesLikeAnyOther) {
  std::vector<io::KittiObject> gt, trk;
  for (int f = 0; f < 4; ++f) {
    gt.push_back(obj(f, 3, 0, 10));
    trk.push_back(obj(f, -5, 0, 10));
  }
  const ClassResult r = evaluate_class({seq(5, gt, trk)}, eval_class("car"), {});
  EXPECT_EQ(r.best.TP, 4);
  EXPECT_EQ(r.best.MOTA, 1.0);
  // The same rule in HOTA, Identity and all-box CLEAR: the negative ID is one perfect trajectory.
  const FamilyResult f = evaluate_families({seq(5, gt, trk)}, eval_class("car"), {});
  EXPECT_DOUBLE_EQ(HotaResult::mean(f.combined.hota.HOTA), 1.0);
  EXPECT_DOUBLE_EQ(f.combined.identity.IDF1, 1.0);
  EXPECT_DOUBLE_EQ(f.combined.clear.MOTA, 1.0);
  EXPECT_EQ(f.combined.ids, 1);
}

TEST(KittiEval, ValidateRefusesUnusableThresholds) {
  for (const double t : {-1.0, 0.0, 1.5, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EvalOptions o;
    o.threshold = t;
    EXPECT_THROW(validate(o), std::invalid_argument) << t;
  }
  EvalOptions dist;
  dist.mode = MatchMode::kDistance;
  dist.threshold = 4.0;
  EXPECT_NO_THROW(validate(dist));
}

}  // namespace
}  // namespace mot3d::eval
