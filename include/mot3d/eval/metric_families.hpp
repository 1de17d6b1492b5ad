#pragma once
/// \file
/// HOTA, CLEAR MOT (over every box, TrackEval's way) and Identity metrics of a class, per sequence and
/// combined, on the same preprocessed data.

#include <string>
#include <vector>

#include "mot3d/eval/clear_mot.hpp"
#include "mot3d/eval/hota.hpp"
#include "mot3d/eval/identity.hpp"
#include "mot3d/eval/kitti_eval.hpp"

namespace mot3d::eval {

struct FamilyScores {
  std::string sequence;  ///< the sequence name, or "COMBINED"
  HotaResult hota;
  ClearMotResult clear;
  IdentityResult identity;
  std::int64_t dets = 0, gt_dets = 0, ids = 0, gt_ids = 0;
};

struct FamilyResult {
  EvalClass cls;
  std::vector<FamilyScores> per_sequence;
  FamilyScores combined;
};

/// Runs preprocess_kitti then HOTA, CLEAR MOT and Identity on every sequence and combines them.
/// With the 2D mode and threshold 0.5 these are TrackEval's KITTI 2D box figures.
[[nodiscard]] FamilyResult evaluate_families(const std::vector<EvalSequence>& sequences,
                                             const EvalClass& cls,
                                             const EvalOptions& options);

}  // namespace mot3d::eval
