#include "mot3d/eval/hota.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mot3d/assign/linear_assignment.hpp"

namespace mot3d::eval {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

void final_fields(HotaResult& r) {
  for (int a = 0; a < kHotaAlphas; ++a) {
    r.DetRe[a] = r.TP[a] / std::max(1.0, r.TP[a] + r.FN[a]);
    r.DetPr[a] = r.TP[a] / std::max(1.0, r.TP[a] + r.FP[a]);
    r.DetA[a] = r.TP[a] / std::max(1.0, r.TP[a] + r.FN[a] + r.FP[a]);
    r.HOTA[a] = std::sqrt(r.DetA[a] * r.AssA[a]);
    r.OWTA[a] = std::sqrt(r.DetRe[a] * r.AssA[a]);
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
  // Global alignment: how often each GT / tracker ID pair is similar over the sequence.
  std::vector<double> potential(static_cast<std::size_t>(ng) * nt, 0.0), gt_count(ng, 0.0), trk_count(nt, 0.0);
  for (int t = 0; t < seq.num_timesteps; ++t) {
    const auto& gi = seq.gt_ids[t];
    const auto& ti = seq.tracker_ids[t];
    const std::size_t n = gi.size(), m = ti.size();
    const auto& s = seq.similarity[t];
    std::vector<double> row_sum(n, 0.0), col_sum(m, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < m; ++j) {
        row_sum[i] += s[i * m + j];
        col_sum[j] += s[i * m + j];
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < m; ++j) {
        const double denom = col_sum[j] + row_sum[i] - s[i * m + j];
        if (denom > 0.0 + kEps) potential[static_cast<std::size_t>(gi[i]) * nt + ti[j]] += s[i * m + j] / denom;
      }
    }
    for (int g : gi) gt_count[g] += 1.0;
    for (int k : ti) trk_count[k] += 1.0;
  }
  std::vector<double> global(potential.size());
  for (int g = 0; g < ng; ++g) {
    for (int k = 0; k < nt; ++k) {
      const std::size_t idx = static_cast<std::size_t>(g) * nt + k;
      global[idx] = potential[idx] / (gt_count[g] + trk_count[k] - potential[idx]);
    }
  }
  std::vector<std::vector<double>> matches(kHotaAlphas, std::vector<double>(potential.size(), 0.0));
  LinearAssignmentSolver solver;
  std::vector<double> score;
  std::vector<int> r2c;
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
    const auto& s = seq.similarity[t];
    score.resize(n * m);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < m; ++j)
        score[i * m + j] = global[static_cast<std::size_t>(gi[i]) * nt + ti[j]] * s[i * m + j];
    }
    r2c.assign(n, -1);
    solver.solve({score.data(), static_cast<int>(n), static_cast<int>(m)}, /*maximize=*/true, r2c);
    for (int a = 0; a < kHotaAlphas; ++a) {
      const double alpha = hota_alpha(a);
      double num = 0.0, loc = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const int j = r2c[i];
        if (j < 0) continue;
        const double sim = s[i * m + static_cast<std::size_t>(j)];
        if (!(sim >= alpha - kEps)) continue;
        num += 1.0;
        loc += sim;
        matches[a][static_cast<std::size_t>(gi[i]) * nt + ti[static_cast<std::size_t>(j)]] += 1.0;
      }
      r.TP[a] += num;
      r.FN[a] += static_cast<double>(n) - num;
      r.FP[a] += static_cast<double>(m) - num;
      r.LocA[a] += loc;
    }
  }
  for (int a = 0; a < kHotaAlphas; ++a) {
    double ass_a = 0.0, ass_re = 0.0, ass_pr = 0.0;
    for (int g = 0; g < ng; ++g) {
      for (int k = 0; k < nt; ++k) {
        const double c = matches[a][static_cast<std::size_t>(g) * nt + k];
        if (c == 0.0) continue;
        ass_a += c * (c / std::max(1.0, gt_count[g] + trk_count[k] - c));
        ass_re += c * (c / std::max(1.0, gt_count[g]));
        ass_pr += c * (c / std::max(1.0, trk_count[k]));
      }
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
