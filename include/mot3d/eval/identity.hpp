#pragma once
/// \file
/// Identity metrics (Ristani et al., ECCV-W 2016): IDF1, IDR, IDP from a global min-cost matching of
/// GT and tracker trajectories, as TrackEval computes them.

#include <cstdint>
#include <span>

#include "mot3d/eval/matched_sequence.hpp"

namespace mot3d::eval {

struct IdentityResult {
  std::int64_t IDTP = 0, IDFN = 0, IDFP = 0;
  double IDF1 = 0, IDR = 0, IDP = 0;
};

/// `threshold`: a GT and a tracker box count as the same object when their similarity is >= it.
[[nodiscard]] IdentityResult identity(const MatchedSequence& seq, double threshold);
[[nodiscard]] IdentityResult combine_identity(std::span<const IdentityResult> parts);

}  // namespace mot3d::eval
