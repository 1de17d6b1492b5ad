// HOTA, Identity and all-box CLEAR on hand-made sequences whose values are computed by hand.

#include <cmath>

#include <gtest/gtest.h>

#include "mot3d/eval/clear_mot.hpp"
#include "mot3d/eval/hota.hpp"
#include "mot3d/eval/identity.hpp"

namespace mot3d::eval {
namespace {

/// A sequence from per-frame (gt ids, tracker ids); similarity 1 where gt index == tracker index in the
/// frame's lists (a perfect box), else 0.
MatchedSequence make(const std::vector<std::pair<std::vector<int>, std::vector<int>>>& frames, int n_gt, int n_trk) {
  MatchedSequence s;
  s.num_timesteps = static_cast<int>(frames.size());
  s.num_gt_ids = n_gt;
  s.num_tracker_ids = n_trk;
  for (const auto& [g, t] : frames) {
    s.gt_ids.push_back(g);
    s.tracker_ids.push_back(t);
    std::vector<double> sim(g.size() * t.size(), 0.0);
    for (std::size_t i = 0; i < g.size() && i < t.size(); ++i) sim[i * t.size() + i] = 1.0;
    s.similarity.push_back(SparseSimilarity::from_dense(static_cast<int>(g.size()), static_cast<int>(t.size()), sim));
    s.num_gt_dets += static_cast<std::int64_t>(g.size());
    s.num_tracker_dets += static_cast<std::int64_t>(t.size());
  }
  return s;
}

double mean_hota(const MatchedSequence& s) { return HotaResult::mean(hota(s).HOTA); }

TEST(Hota, PerfectTrackingIsOne) {
  std::vector<std::pair<std::vector<int>, std::vector<int>>> f(10, {{0}, {0}});
  const HotaResult h = hota(make(f, 1, 1));
  EXPECT_DOUBLE_EQ(HotaResult::mean(h.HOTA), 1.0);
  EXPECT_DOUBLE_EQ(HotaResult::mean(h.DetA), 1.0);
  EXPECT_DOUBLE_EQ(HotaResult::mean(h.AssA), 1.0);
  EXPECT_DOUBLE_EQ(HotaResult::mean(h.LocA), 1.0);
  EXPECT_DOUBLE_EQ(h.HOTA0, 1.0);
}

TEST(Hota, TrackSplitInTwo) {
  // One GT over 10 frames, tracker ID 0 for frames 0-4, ID 1 for 5-9. Every frame is a TP (DetA 1); each
  // TP's pair has |TPA| = 5, |FNA| = 5, |FPA| = 0: AssA = 1/2, HOTA = sqrt(1/2).
  std::vector<std::pair<std::vector<int>, std::vector<int>>> f;
  for (int t = 0; t < 10; ++t) f.push_back({{0}, {t < 5 ? 0 : 1}});
  const MatchedSequence s = make(f, 1, 2);
  const HotaResult h = hota(s);
  EXPECT_DOUBLE_EQ(HotaResult::mean(h.DetA), 1.0);
  EXPECT_NEAR(HotaResult::mean(h.AssA), 0.5, 1e-12);
  EXPECT_NEAR(HotaResult::mean(h.HOTA), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(HotaResult::mean(h.AssRe), 0.5, 1e-12);  // |TPA| / (|TPA| + |FNA|)
  EXPECT_NEAR(HotaResult::mean(h.AssPr), 1.0, 1e-12);  // |TPA| / (|TPA| + |FPA|)
  // Identity: the best one-to-one pairing keeps 5 of 10 frames: IDF1 = 5 / (5 + 0.5 * 5 + 0.5 * 5).
  const IdentityResult id = identity(s, 0.5);
  EXPECT_EQ(id.IDTP, 5);
  EXPECT_EQ(id.IDFN, 5);
  EXPECT_EQ(id.IDFP, 5);
  EXPECT_NEAR(id.IDF1, 0.5, 1e-12);
  // CLEAR: one switch, no fragmentation (tracked throughout).
  const ClearMotResult c = clear_mot(s, 0.5);
  EXPECT_EQ(c.IDSW, 1);
  EXPECT_EQ(c.Frag, 0);
  EXPECT_NEAR(c.MOTA, 0.9, 1e-12);
}

TEST(Hota, IdSwapHalfway) {
  // Two GT, two tracker IDs that swap objects at frame 5: each pair shares 5 of the 10 + 10 - 5 frames of
  // its two IDs: AssA = 5 / 15, HOTA = sqrt(1/3).
  std::vector<std::pair<std::vector<int>, std::vector<int>>> f;
  for (int t = 0; t < 10; ++t) f.push_back({{0, 1}, t < 5 ? std::vector<int>{0, 1} : std::vector<int>{1, 0}});
  const MatchedSequence s = make(f, 2, 2);
  EXPECT_NEAR(mean_hota(s), std::sqrt(1.0 / 3.0), 1e-12);
  EXPECT_EQ(clear_mot(s, 0.5).IDSW, 2);
}

TEST(Hota, FalsePositiveTrackHalvesDetA) {
  // A perfect track plus a tracker ID that never matches anything (10 FPs): DetA = 10 / (10 + 10), AssA 1.
  std::vector<std::pair<std::vector<int>, std::vector<int>>> f(10, {{0}, {0, 1}});
  const MatchedSequence s = make(f, 1, 2);
  const HotaResult h = hota(s);
  EXPECT_NEAR(HotaResult::mean(h.DetA), 0.5, 1e-12);
  EXPECT_NEAR(HotaResult::mean(h.AssA), 1.0, 1e-12);
  EXPECT_NEAR(HotaResult::mean(h.HOTA), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(HotaResult::mean(h.DetPr), 0.5, 1e-12);
  EXPECT_NEAR(HotaResult::mean(h.DetRe), 1.0, 1e-12);
}

TEST(Hota, TwoGtSharingOneTrack) {
  // GT 0 exists in frames 0-4, GT 1 in frames 5-9; one tracker ID follows both. For (GT 0, ID 0):
  // |TPA| = 5, |FNA| = 0, |FPA| = 5 (the ID's other frames): AssA = 1/2; the same for GT 1.
  std::vector<std::pair<std::vector<int>, std::vector<int>>> f;
  for (int t = 0; t < 10; ++t) f.push_back({{t < 5 ? 0 : 1}, {0}});
  const MatchedSequence s = make(f, 2, 1);
  const HotaResult h = hota(s);
  EXPECT_DOUBLE_EQ(HotaResult::mean(h.DetA), 1.0);
  EXPECT_NEAR(HotaResult::mean(h.AssA), 0.5, 1e-12);
  EXPECT_NEAR(HotaResult::mean(h.AssRe), 1.0, 1e-12);
  EXPECT_NEAR(HotaResult::mean(h.AssPr), 0.5, 1e-12);
}

TEST(Hota, LocalisationThresholdsCutMatches) {
  // Similarity 0.62: a TP for the 12 alphas 0.05 .. 0.60, a miss and an FP for the 7 above.
  MatchedSequence s = make({{{0}, {0}}}, 1, 1);
  s.similarity[0] = SparseSimilarity::from_dense(1, 1, {0.62});
  const HotaResult h = hota(s);
  int tp = 0;
  for (int a = 0; a < kHotaAlphas; ++a) tp += h.TP[a] > 0;
  EXPECT_EQ(tp, 12);
  EXPECT_NEAR(h.LocA[0], 0.62, 1e-12);
  EXPECT_NEAR(HotaResult::mean(h.HOTA), 12.0 / 19.0, 1e-12);  // 1 where matched, 0 where not
  // Combining one sequence with itself changes no rate.
  const std::vector<HotaResult> two{h, h};
  EXPECT_NEAR(HotaResult::mean(combine_hota(two).HOTA), HotaResult::mean(h.HOTA), 1e-12);
}

TEST(Hota, EveryBoxItsOwnTrack) {
  // One GT over n frames, a new tracker ID in every frame: every box is a TP (DetA 1), every TP's pair
  // has |TPA| 1, |FNA| n - 1, |FPA| 0: AssA = 1 / n. Identity pairs the GT with one of the n IDs: IDTP 1.
  constexpr int n = 4000;
  std::vector<std::pair<std::vector<int>, std::vector<int>>> f;
  for (int t = 0; t < n; ++t) f.push_back({{0}, {t}});
  const MatchedSequence s = make(f, 1, n);
  const HotaResult h = hota(s);
  EXPECT_DOUBLE_EQ(HotaResult::mean(h.DetA), 1.0);
  EXPECT_NEAR(HotaResult::mean(h.AssA), 1.0 / n, 1e-15);
  const IdentityResult id = identity(s, 0.5);
  EXPECT_EQ(id.IDTP, 1);
  EXPECT_EQ(id.IDFN, n - 1);
  EXPECT_EQ(id.IDFP, n - 1);
}

TEST(Hota, UndefinedFiguresAreNaNNotZeroOrOne) {
  // No GT and no tracker box: nothing is defined. GT but no tracker box: DetA 0 (all missed), LocA and
  // DetPr undefined (TrackEval reports LocA 1 there), IDP undefined, IDR 0.
  std::vector<std::pair<std::vector<int>, std::vector<int>>> empty(3, {{}, {}});
  const HotaResult none = hota(make(empty, 0, 0));
  EXPECT_TRUE(std::isnan(HotaResult::mean(none.HOTA)));
  EXPECT_TRUE(std::isnan(identity(make(empty, 0, 0), 0.5).IDF1));
  std::vector<std::pair<std::vector<int>, std::vector<int>>> missed(3, {{0}, {}});
  const HotaResult m = hota(make(missed, 1, 0));
  EXPECT_EQ(HotaResult::mean(m.DetA), 0.0);
  EXPECT_EQ(HotaResult::mean(m.HOTA), 0.0);
  EXPECT_TRUE(std::isnan(HotaResult::mean(m.LocA)));
  EXPECT_TRUE(std::isnan(HotaResult::mean(m.AssA))) << "no true positive: nothing associated";
  EXPECT_TRUE(std::isnan(HotaResult::mean(m.DetPr)));
  const IdentityResult id = identity(make(missed, 1, 0), 0.5);
  EXPECT_EQ(id.IDR, 0.0);
  EXPECT_TRUE(std::isnan(id.IDP));
  EXPECT_EQ(id.IDF1, 0.0);
  const ClearMotResult c = clear_mot(make(missed, 1, 0), 0.5);
  EXPECT_EQ(c.MOTA, 0.0);
  EXPECT_TRUE(std::isnan(c.MOTP));
  // Combining keeps the defined parts: a sequence without anything does not poison the others.
  const HotaResult both = combine_hota(std::vector<HotaResult>{
      none, hota(make(std::vector<std::pair<std::vector<int>, std::vector<int>>>(5, {{0}, {0}}), 1, 1))});
  EXPECT_DOUBLE_EQ(HotaResult::mean(both.HOTA), 1.0);
  EXPECT_DOUBLE_EQ(HotaResult::mean(both.LocA), 1.0);
}

}  // namespace
}  // namespace mot3d::eval
