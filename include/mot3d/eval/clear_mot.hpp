#pragma once
/// \file
/// CLEAR MOT (Bernardin and Stiefelhagen, 2008) over every tracker box, as TrackEval computes it: no
/// score thresholds, matching that keeps last frame's pairs when it can, IDSW counted against the last
/// matched tracker ID.

#include <cstdint>
#include <span>

#include "mot3d/eval/matched_sequence.hpp"

namespace mot3d::eval {

struct ClearMotResult {
  std::int64_t TP = 0, FN = 0, FP = 0, IDSW = 0, MT = 0, PT = 0, ML = 0, Frag = 0, frames = 0;
  double MOTP_sum = 0;
  double MOTA = 0, MOTP = 0, MODA = 0, sMOTA = 0, recall = 0, precision = 0, F1 = 0, MTR = 0, PTR = 0, MLR = 0,
         MOTAL = 0, FP_per_frame = 0;
};

[[nodiscard]] ClearMotResult clear_mot(const MatchedSequence& seq, double threshold);
[[nodiscard]] ClearMotResult combine_clear_mot(std::span<const ClearMotResult> parts);

}  // namespace mot3d::eval
