#include "mot3d/eval/hota.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

#include "mot3d/assign/sparse_assignment.hpp"

namespace mot3d::eval {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// TrackEval's formulas, then NaN where a figure is undefined (TrackEval's max(1, .) gives 0 or, for
/// LocA, 1 there): every figure without GT and tracker boxes, DetRe (and OWTA) without GT, DetPr without
/// tracker boxes, LocA, AssA, AssRe and AssPr without a single true positive (HOTA is then 0).
void final_fields(HotaResult& r) {
  for (int a = 0; a < kHotaAlphas; ++a) {
    r.DetRe[a] = r.TP[a] / std::max(1.0, r.TP[a] + r.FN[a]);
    r.DetPr[a] = r.TP[a] / std::max(1.0, r.TP[a] + r.FP[a]);
    r.DetA[a] = r.TP[a] / std::max(1.0, r.TP[a] + r.FN[a] + r.FP[a]);
    r.HOTA[a] = std::sqrt(r.DetA[a] * r.AssA[a]);
    r.OWTA[a] = std::sqrt(r.DetRe[a] * r.AssA[a]);
    if (r.TP[a] + r.FN[a] == 0.0) r.DetRe[a] = r.OWTA[a] = kNaN;
    if (r.TP[a] + r.FP[a] == 0.0) r.DetPr[a] = kNaN;
    if (r.TP[a] + r.FN[a] + r.FP[a] == 0.0) {
      for (auto* f : {&r.HOTA, &r.DetA, &r.AssA, &r.AssRe, &r.AssPr}) (*f)[a] = kNaN;
    }
  }
  if (r.TP[0] == 0.0) {  // TP falls with alpha: none at the first means none at all
    // Nothing is localised or associated: LocA and the association scores are undefined. HOTA and OWTA,
    // computed above, stay 0 (DetA or DetRe is 0).
    for (auto* f : {&r.LocA, &r.AssA, &r.AssRe, &r.AssPr}) f->fill(kNaN);
  }
  r.HOTA0 = r.HOTA[0];
  r.LocA0 = r.LocA[0];
  r.HOTALocA0 = r.HOTA0 * r.LocA0;
}

}  // namespace

double hota_alpha(int a) noexcept {
  // np.arange(0.05, 0.99, 0.05): start + a * step, as numpy computes it.
  return 0.05 + a * 0.05;
}

double HotaResult::mean(const std::array<double, kHotaAlphas>& v) noexcept {
  double s = 0.0;
  for (double x : v) s += x;
  return s / kHotaAlphas;
}

HotaResult hota(const MatchedSequence& seq) {
  HotaResult r;
  const int ng = seq.num_gt_ids, nt = seq.num_tracker_ids;
  if (seq.num_tracker_dets == 0 || seq.num_gt_dets == 0) {
    for (int a = 0; a < kHotaAlphas; ++a) {
      r.FN[a] = static_cast<double>(seq.num_gt_dets);
      r.FP[a] = static_cast<double>(seq.num_tracker_dets);
      r.LocA[a] = 1.0;
    }
    final_fields(r);
    return r;
  }
  // Global alignment: how often each GT / tracker ID pair is similar over the sequence. Only pairs with a
  // positive similarity in some frame contribute, so the tables are sparse over those pairs (TrackEval's are
  // dense GT x tracker matrices; the skipped entries are exact zeros, so the figures are the same).
  std::unordered_map<std::int64_t, int> pair_index;
  std::vector<std::int64_t> pair_key;  // g * nt + k of each pair
  std::vector<double> potential, gt_count(ng, 0.0), trk_count(nt, 0.0);
  std::vector<int> cell_pair;  // per timestep, per cell with s > 0 in row-major order: its pair
  for (int t = 0; t < seq.num_timesteps; ++t) {
    const auto& gi = seq.gt_ids[t];
    const auto& ti = seq.tracker_ids[t];
    const std::size_t n = gi.size(), m = ti.size();
    const SparseSimilarity& s = seq.similarity[t];
    // Sums over the positive entries in TrackEval's order (the zeros it adds change nothing).
    std::vector<double> row_sum(n, 0.0), col_sum(m, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      for (int e = s.row_begin[i]; e < s.row_begin[i + 1]; ++e) {
        row_sum[i] += s.value[e];
        col_sum[static_cast<std::size_t>(s.col[e])] += s.value[e];
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (int e = s.row_begin[i]; e < s.row_begin[i + 1]; ++e) {
        const auto j = static_cast<std::size_t>(s.col[e]);
        const double v = s.value[e];
        const std::int64_t key = static_cast<std::int64_t>(gi[i]) * nt + ti[j];
        const auto [it, inserted] = pair_index.emplace(key, static_cast<int>(pair_key.size()));
        if (inserted) {
          pair_key.push_back(key);
          potential.push_back(0.0);
        }
        cell_pair.push_back(it->second);
        const double denom = col_sum[j] + row_sum[i] - v;
        if (denom > 0.0 + kEps) potential[static_cast<std::size_t>(it->second)] += v / denom;
      }
    }
    for (int g : gi) gt_count[g] += 1.0;
    for (int k : ti) trk_count[k] += 1.0;
  }
  const std::size_t n_pairs = pair_key.size();
  const auto gt_of = [nt](std::int64_t key) { return static_cast<int>(key / nt); };
  const auto trk_of = [nt](std::int64_t key) { return static_cast<int>(key % nt); };
  std::vector<double> global(n_pairs);
  for (std::size_t p = 0; p < n_pairs; ++p) {
    global[p] = potential[p] / (gt_count[gt_of(pair_key[p])] + trk_count[trk_of(pair_key[p])] - potential[p]);
  }
  std::vector<std::array<double, kHotaAlphas>> matches(n_pairs, std::array<double, kHotaAlphas>{});
  SparseAssignmentSolver solver;
  std::vector<double> score;
  std::vector<int> r2c, score_pair;
  std::size_t cell = 0;  // position in cell_pair
  for (int t = 0; t < seq.num_timesteps; ++t) {
    const auto& gi = seq.gt_ids[t];
    const auto& ti = seq.tracker_ids[t];
    const std::size_t n = gi.size(), m = ti.size();
    if (n == 0 || m == 0) {
      for (int a = 0; a < kHotaAlphas; ++a) {
        r.FP[a] += static_cast<double>(m);
        r.FN[a] += static_cast<double>(n);
      }
      continue;
    }
    // The per-frame problem of TrackEval's dense score matrix, on its non-zero entries, solved exactly as
    // the dense solver would (ties included).
    const SparseSimilarity& s = seq.similarity[t];
    score.resize(s.value.size());
    score_pair.resize(s.value.size());
    for (std::size_t e = 0; e < s.value.size(); ++e) {
      score_pair[e] = cell_pair[cell++];
      score[e] = global[static_cast<std::size_t>(score_pair[e])] * s.value[e];
    }
    r2c.assign(n, -1);
    solver.solve({static_cast<int>(n), static_cast<int>(m), s.row_begin, s.col, score}, /*maximize=*/true, r2c);
    for (int a = 0; a < kHotaAlphas; ++a) {
      const double alpha = hota_alpha(a);
      double num = 0.0, loc = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const int j = r2c[i];
        if (j < 0) continue;
        const int e = s.find(static_cast<int>(i), j);
        if (e < 0) continue;  // similarity 0: below every alpha
        const double sim = s.value[static_cast<std::size_t>(e)];
        if (!(sim >= alpha - kEps)) continue;
        num += 1.0;
        loc += sim;
        matches[static_cast<std::size_t>(score_pair[static_cast<std::size_t>(e)])][static_cast<std::size_t>(a)] += 1.0;
      }
      r.TP[a] += num;
      r.FN[a] += static_cast<double>(n) - num;
      r.FP[a] += static_cast<double>(m) - num;
      r.LocA[a] += loc;
    }
  }
  // Sums in TrackEval's order (GT-major, then tracker ID), so the figures agree to the last bit.
  std::vector<int> by_key(n_pairs);
  for (std::size_t p = 0; p < n_pairs; ++p) by_key[p] = static_cast<int>(p);
  std::sort(by_key.begin(), by_key.end(), [&](int x, int y) { return pair_key[x] < pair_key[y]; });
  for (int a = 0; a < kHotaAlphas; ++a) {
    double ass_a = 0.0, ass_re = 0.0, ass_pr = 0.0;
    for (const int p : by_key) {
      const double c = matches[static_cast<std::size_t>(p)][static_cast<std::size_t>(a)];
      if (c == 0.0) continue;
      const double gc = gt_count[gt_of(pair_key[p])], tc = trk_count[trk_of(pair_key[p])];
      ass_a += c * (c / std::max(1.0, gc + tc - c));
      ass_re += c * (c / std::max(1.0, gc));
      ass_pr += c * (c / std::max(1.0, tc));
    }
    r.AssA[a] = ass_a / std::max(1.0, r.TP[a]);
    r.AssRe[a] = ass_re / std::max(1.0, r.TP[a]);
    r.AssPr[a] = ass_pr / std::max(1.0, r.TP[a]);
    r.LocA[a] = std::max(1e-10, r.LocA[a]) / std::max(1e-10, r.TP[a]);
  }
  final_fields(r);
  return r;
}

HotaResult combine_hota(std::span<const HotaResult> parts) {
  HotaResult r;
  for (int a = 0; a < kHotaAlphas; ++a) {
    double ass_a = 0, ass_re = 0, ass_pr = 0, loc = 0;
    for (const HotaResult& p : parts) {
      r.TP[a] += p.TP[a];
      r.FN[a] += p.FN[a];
      r.FP[a] += p.FP[a];
      if (p.TP[a] == 0.0) continue;  // adds nothing (and its undefined figures must not)
      ass_a += p.AssA[a] * p.TP[a];
      ass_re += p.AssRe[a] * p.TP[a];
      ass_pr += p.AssPr[a] * p.TP[a];
      loc += p.LocA[a] * p.TP[a];
    }
    r.AssA[a] = ass_a / std::max(1.0, r.TP[a]);
    r.AssRe[a] = ass_re / std::max(1.0, r.TP[a]);
    r.AssPr[a] = ass_pr / std::max(1.0, r.TP[a]);
    r.LocA[a] = std::max(1e-10, loc) / std::max(1e-10, r.TP[a]);
  }
  final_fields(r);
  return r;
}

}  // namespace mot3d::eval
