#include "mot3d/eval/identity.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <unordered_map>
#include <vector>

#include "mot3d/assign/sparse_matching.hpp"

namespace mot3d::eval {
namespace {

void final_fields(IdentityResult& r) {
  const double tp = static_cast<double>(r.IDTP), fn = static_cast<double>(r.IDFN), fp = static_cast<double>(r.IDFP);
  // TrackEval divides by max(1, .), which gives 0 where a figure is undefined; mot3d gives NaN there
  // (IDR without GT, IDP without tracker boxes, IDF1 without either) and TrackEval's value elsewhere.
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  r.IDR = tp + fn == 0.0 ? kNaN : tp / std::max(1.0, tp + fn);
  r.IDP = tp + fp == 0.0 ? kNaN : tp / std::max(1.0, tp + fp);
  r.IDF1 = tp + fp + fn == 0.0 ? kNaN : tp / std::max(1.0, tp + 0.5 * fp + 0.5 * fn);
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
  // TrackEval solves a dense (GT + tracker IDs)^2 problem whose cost is IDFN + IDFP. Matching GT g to
  // tracker k costs their frame counts less twice the frames they share; leaving either unmatched costs its
  // own frames. The total is (GT frames + tracker frames - 2 * shared frames of the matched pairs), so the
  // optimum is the matching of maximum shared frames, over the ID pairs that ever share a frame: a sparse
  // problem, solved per connected component, with the same optimum and memory linear in the pairs.
  const int nt = seq.num_tracker_ids;
  std::unordered_map<std::int64_t, int> pair_index;
  std::vector<WeightedEdge> shared;
  for (int t = 0; t < seq.num_timesteps; ++t) {
    const auto& gi = seq.gt_ids[t];
    const auto& ti = seq.tracker_ids[t];
    const SparseSimilarity& s = seq.similarity[t];
    for (std::size_t i = 0; i < gi.size(); ++i) {
      for (int e = s.row_begin[i]; e < s.row_begin[i + 1]; ++e) {
        const auto j = static_cast<std::size_t>(s.col[e]);
        if (!(s.value[e] >= threshold)) continue;
        const std::int64_t key = static_cast<std::int64_t>(gi[i]) * nt + ti[j];
        const auto [it, inserted] = pair_index.emplace(key, static_cast<int>(shared.size()));
        if (inserted) shared.push_back({gi[i], ti[j], 0.0});
        shared[static_cast<std::size_t>(it->second)].weight += 1.0;
      }
    }
  }
  const SparseMatching best = max_weight_matching(seq.num_gt_ids, nt, shared);
  r.IDTP = static_cast<std::int64_t>(best.total_weight);
  r.IDFN = seq.num_gt_dets - r.IDTP;
  r.IDFP = seq.num_tracker_dets - r.IDTP;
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
