#pragma once
/// \file
/// HOTA: Higher Order Tracking Accuracy (Luiten et al., IJCV 2020), as TrackEval computes it.

#include <array>
#include <span>

#include "mot3d/eval/matched_sequence.hpp"

namespace mot3d::eval {

/// The localisation thresholds alpha = 0.05, 0.10, .., 0.95.
inline constexpr int kHotaAlphas = 19;
[[nodiscard]] double hota_alpha(int a) noexcept;

/// HOTA figures at every alpha. Per alpha: DetA = TP / (TP + FN + FP), AssA = mean over TPs of
/// |TPA| / (|TPA| + |FNA| + |FPA|), HOTA = sqrt(DetA * AssA), LocA = mean similarity of the TPs.
/// Per-frame matching maximises similarity weighted by the global alignment score of each ID pair.
/// Undefined figures are NaN where TrackEval's max(1, .) gives 0 (LocA: 1): every figure without GT and
/// tracker boxes, DetRe without GT, DetPr without tracker boxes, LocA and AssA (AssRe, AssPr) without any
/// true positive; the figures TrackEval reports are otherwise TrackEval's, per alpha.
struct HotaResult {
  std::array<double, kHotaAlphas> TP{}, FN{}, FP{};
  std::array<double, kHotaAlphas> HOTA{}, DetA{}, AssA{}, DetRe{}, DetPr{}, AssRe{}, AssPr{}, LocA{}, OWTA{};
  double HOTA0 = 0, LocA0 = 0, HOTALocA0 = 0;  ///< at alpha -> 0 (the first alpha) and their product

  /// The mean over alphas, the figure TrackEval reports (HOTA, DetA, ...).
  [[nodiscard]] static double mean(const std::array<double, kHotaAlphas>& v) noexcept;
};

[[nodiscard]] HotaResult hota(const MatchedSequence& seq);

/// Combines sequences as TrackEval does: counts summed, AssA/AssRe/AssPr weighted by TP, LocA by TP.
[[nodiscard]] HotaResult combine_hota(std::span<const HotaResult> parts);

}  // namespace mot3d::eval
