#include "mot3d/eval/clear_mot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mot3d/assign/sparse_assignment.hpp"

namespace mot3d::eval {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

void final_fields(ClearMotResult& r) {
  const double tp = static_cast<double>(r.TP), fn = static_cast<double>(r.FN), fp = static_cast<double>(r.FP);
  const double idsw = static_cast<double>(r.IDSW);
  const double n_ids = static_cast<double>(r.MT + r.ML + r.PT);
  r.MTR = static_cast<double>(r.MT) / std::max(1.0, n_ids);
  r.MLR = static_cast<double>(r.ML) / std::max(1.0, n_ids);
  r.PTR = static_cast<double>(r.PT) / std::max(1.0, n_ids);
  r.recall = tp / std::max(1.0, tp + fn);
  r.precision = tp / std::max(1.0, tp + fp);
  r.MODA = (tp - fp) / std::max(1.0, tp + fn);
  r.MOTA = (tp - fp - idsw) / std::max(1.0, tp + fn);
  r.MOTP = r.MOTP_sum / std::max(1.0, tp);
  r.sMOTA = (r.MOTP_sum - fp - idsw) / std::max(1.0, tp + fn);
  r.F1 = tp / std::max(1.0, tp + 0.5 * fn + 0.5 * fp);
  r.FP_per_frame = fp / std::max(1.0, static_cast<double>(r.frames));
  r.MOTAL = idsw > 0 ? (tp - fp - std::log10(idsw)) / std::max(1.0, tp + fn) : r.MOTA;
  // Undefined figures are NaN where TrackEval's max(1, .) gives 0.
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (tp + fn == 0.0) r.recall = r.MODA = r.MOTA = r.sMOTA = r.MOTAL = kNaN;
  if (tp + fp == 0.0) r.precision = kNaN;
  if (tp + fn + fp == 0.0) r.F1 = kNaN;
  if (tp == 0.0) r.MOTP = kNaN;
  if (n_ids == 0.0) r.MTR = r.MLR = r.PTR = kNaN;
  if (r.frames == 0) r.FP_per_frame = kNaN;
}

}  // namespace

ClearMotResult clear_mot(const MatchedSequence& seq, double threshold) {
  ClearMotResult r;
  r.frames = seq.num_timesteps;
  if (seq.num_tracker_dets == 0) {
    r.FN = seq.num_gt_dets;
    r.ML = seq.num_gt_ids;
    final_fields(r);
    return r;
  }
  if (seq.num_gt_dets == 0) {
    r.FP = seq.num_tracker_dets;
    final_fields(r);
    return r;
  }
  const int ng = seq.num_gt_ids;
  std::vector<double> gt_count(ng, 0.0), gt_matched(ng, 0.0), gt_frag(ng, 0.0);
  std::vector<int> prev_tracker(ng, -1), prev_step(ng, -1);  // -1 plays numpy's NaN
  SparseAssignmentSolver solver;
  std::vector<double> score;
  std::vector<int> r2c, begin, cols;
  for (int t = 0; t < seq.num_timesteps; ++t) {
    const auto& gi = seq.gt_ids[t];
    const auto& ti = seq.tracker_ids[t];
    const std::size_t n = gi.size(), m = ti.size();
    if (n == 0) {
      r.FP += static_cast<std::int64_t>(m);
      continue;
    }
    if (m == 0) {
      r.FN += static_cast<std::int64_t>(n);
      for (int g : gi) gt_count[g] += 1.0;
      continue;
    }
    // TrackEval's score matrix (0 below the threshold) on its non-zero entries, solved exactly as the
    // dense solver would.
    const SparseSimilarity& s = seq.similarity[t];
    begin.assign(1, 0);
    cols.clear();
    score.clear();
    for (std::size_t i = 0; i < n; ++i) {
      for (int e = s.row_begin[i]; e < s.row_begin[i + 1]; ++e) {
        const double sim = s.value[e];
        if (sim < threshold - kEps) continue;
        const auto j = static_cast<std::size_t>(s.col[e]);
        cols.push_back(s.col[e]);
        score.push_back(1000.0 * (ti[j] == prev_step[gi[i]] ? 1.0 : 0.0) + sim);
      }
      begin.push_back(static_cast<int>(cols.size()));
    }
    r2c.assign(n, -1);
    solver.solve({static_cast<int>(n), static_cast<int>(m), begin, cols, score}, /*maximize=*/true, r2c);
    std::vector<std::pair<int, int>> matched;  // (gt id, tracker id)
    double motp = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const int j = r2c[i];
      if (j < 0) continue;
      const auto first = cols.begin() + begin[i], last = cols.begin() + begin[i + 1];
      const auto it = std::lower_bound(first, last, j);
      const double sc = it != last && *it == j ? score[static_cast<std::size_t>(it - cols.begin())] : 0.0;
      if (!(sc > 0.0 + kEps)) continue;
      matched.emplace_back(gi[i], ti[static_cast<std::size_t>(j)]);
      motp += s(static_cast<int>(i), j);
    }
    for (const auto& [g, k] : matched) {
      if (prev_tracker[g] != -1 && prev_tracker[g] != k) ++r.IDSW;
    }
    for (int g : gi) gt_count[g] += 1.0;
    for (const auto& [g, k] : matched) gt_matched[g] += 1.0;
    std::vector<char> not_previously(ng);
    for (int g = 0; g < ng; ++g) not_previously[g] = prev_step[g] == -1;
    for (const auto& [g, k] : matched) prev_tracker[g] = k;
    std::fill(prev_step.begin(), prev_step.end(), -1);
    for (const auto& [g, k] : matched) prev_step[g] = k;
    for (int g = 0; g < ng; ++g) {
      if (not_previously[g] && prev_step[g] != -1) gt_frag[g] += 1.0;
    }
    r.TP += static_cast<std::int64_t>(matched.size());
    r.FN += static_cast<std::int64_t>(n - matched.size());
    r.FP += static_cast<std::int64_t>(m - matched.size());
    r.MOTP_sum += motp;
  }
  for (int g = 0; g < ng; ++g) {
    if (gt_count[g] > 0) {
      const double ratio = gt_matched[g] / gt_count[g];
      if (ratio > 0.8) {
        ++r.MT;
      } else if (ratio >= 0.2) {
        ++r.PT;
      }
    }
    if (gt_frag[g] > 0) r.Frag += static_cast<std::int64_t>(gt_frag[g] - 1.0);
  }
  r.ML = ng - r.MT - r.PT;
  final_fields(r);
  return r;
}

ClearMotResult combine_clear_mot(std::span<const ClearMotResult> parts) {
  ClearMotResult r;
  for (const ClearMotResult& p : parts) {
    r.TP += p.TP;
    r.FN += p.FN;
    r.FP += p.FP;
    r.IDSW += p.IDSW;
    r.MT += p.MT;
    r.PT += p.PT;
    r.ML += p.ML;
    r.Frag += p.Frag;
    r.frames += p.frames;
    r.MOTP_sum += p.MOTP_sum;
  }
  final_fields(r);
  return r;
}

}  // namespace mot3d::eval
