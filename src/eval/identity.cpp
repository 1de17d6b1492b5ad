#include "mot3d/eval/identity.hpp"

#include <algorithm>

#include "mot3d/assign/linear_assignment.hpp"

namespace mot3d::eval {
namespace {

void final_fields(IdentityResult& r) {
  const double tp = static_cast<double>(r.IDTP), fn = static_cast<double>(r.IDFN), fp = static_cast<double>(r.IDFP);
  r.IDR = tp / std::max(1.0, tp + fn);
  r.IDP = tp / std::max(1.0, tp + fp);
  r.IDF1 = tp / std::max(1.0, tp + 0.5 * fp + 0.5 * fn);
}

}  // namespace

IdentityResult identity(const MatchedSequence& seq, double threshold) {
  IdentityResult r;
  if (seq.num_tracker_dets == 0 || seq.num_gt_dets == 0) {
    r.IDFN = seq.num_gt_dets;
    r.IDFP = seq.num_tracker_dets;
    final_fields(r);
    return r;
  }
  const int ng = seq.num_gt_ids, nt = seq.num_tracker_ids;
  std::vector<double> potential(static_cast<std::size_t>(ng) * nt, 0.0), gt_count(ng, 0.0), trk_count(nt, 0.0);
  for (int t = 0; t < seq.num_timesteps; ++t) {
    const auto& gi = seq.gt_ids[t];
    const auto& ti = seq.tracker_ids[t];
    const std::size_t m = ti.size();
    for (std::size_t i = 0; i < gi.size(); ++i) {
      for (std::size_t j = 0; j < m; ++j) {
        if (seq.similarity[t][i * m + j] >= threshold) potential[static_cast<std::size_t>(gi[i]) * nt + ti[j]] += 1.0;
      }
    }
    for (int g : gi) gt_count[g] += 1.0;
    for (int k : ti) trk_count[k] += 1.0;
  }
  // Square problem over GT + tracker IDs: a GT may stay unmatched (cost: its frames are FNs), a tracker ID
  // too (its frames are FPs); matching GT g to tracker k costs the frames they do not share.
  const int n = ng + nt;
  std::vector<double> fn(static_cast<std::size_t>(n) * n, 0.0), fp(static_cast<std::size_t>(n) * n, 0.0);
  const auto at = [n](int r_, int c_) { return static_cast<std::size_t>(r_) * n + c_; };
  for (int r_ = ng; r_ < n; ++r_) {
    for (int c_ = 0; c_ < nt; ++c_) fp[at(r_, c_)] = 1e10;
  }
  for (int r_ = 0; r_ < ng; ++r_) {
    for (int c_ = nt; c_ < n; ++c_) fn[at(r_, c_)] = 1e10;
  }
  for (int g = 0; g < ng; ++g) {
    for (int k = 0; k < nt; ++k) fn[at(g, k)] = gt_count[g];
    fn[at(g, nt + g)] = gt_count[g];
  }
  for (int k = 0; k < nt; ++k) {
    for (int g = 0; g < ng; ++g) fp[at(g, k)] = trk_count[k];
    fp[at(k + ng, k)] = trk_count[k];
  }
  for (int g = 0; g < ng; ++g) {
    for (int k = 0; k < nt; ++k) {
      fn[at(g, k)] -= potential[static_cast<std::size_t>(g) * nt + k];
      fp[at(g, k)] -= potential[static_cast<std::size_t>(g) * nt + k];
    }
  }
  std::vector<double> cost(fn.size());
  for (std::size_t i = 0; i < cost.size(); ++i) cost[i] = fn[i] + fp[i];
  std::vector<int> r2c(static_cast<std::size_t>(n), -1);
  LinearAssignmentSolver solver;
  solver.solve({cost.data(), n, n}, /*maximize=*/false, r2c);
  double sum_fn = 0.0, sum_fp = 0.0, total_gt = 0.0;
  for (int r_ = 0; r_ < n; ++r_) {
    sum_fn += fn[at(r_, r2c[static_cast<std::size_t>(r_)])];
    sum_fp += fp[at(r_, r2c[static_cast<std::size_t>(r_)])];
  }
  for (double c : gt_count) total_gt += c;
  r.IDFN = static_cast<std::int64_t>(sum_fn);
  r.IDFP = static_cast<std::int64_t>(sum_fp);
  r.IDTP = static_cast<std::int64_t>(total_gt - static_cast<double>(r.IDFN));
  final_fields(r);
  return r;
}

IdentityResult combine_identity(std::span<const IdentityResult> parts) {
  IdentityResult r;
  for (const IdentityResult& p : parts) {
    r.IDTP += p.IDTP;
    r.IDFN += p.IDFN;
    r.IDFP += p.IDFP;
  }
  final_fields(r);
  return r;
}

}  // namespace mot3d::eval
