#pragma once
/// \file
/// Every metric family of one class in one call: the KITTI / AB3DMOT CLEAR and integral metrics, HOTA,
/// CLEAR over every box and Identity, optionally per sequence.

#include <vector>

#include "mot3d/eval/kitti_eval.hpp"
#include "mot3d/eval/metric_families.hpp"

namespace mot3d::eval {

struct ClassEvaluation {
  ClassResult kitti;                            ///< CLEAR at the recall points, sAMOTA / AMOTA / AMOTP
  FamilyResult families;                        ///< HOTA, CLEAR MOT (all boxes), Identity
  std::vector<ClassResult> kitti_per_sequence;  ///< with per_sequence: the KITTI figures of each sequence alone
};

/// Evaluates `cls` with every family. With `per_sequence`, the KITTI figures are also computed for each
/// sequence on its own (HOTA / CLEAR MOT / Identity always come per sequence).
[[nodiscard]] ClassEvaluation evaluate_all(const std::vector<EvalSequence>& sequences,
                                           const EvalClass& cls,
                                           const EvalOptions& options,
                                           bool per_sequence);

}  // namespace mot3d::eval
