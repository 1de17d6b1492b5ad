#include "association.hpp"

#include <algorithm>
#include <numeric>

#include "far_affinities.hpp"

namespace mot3d::track_detail {

Associator::Associator(const TrackerConfig& config)
    : hungarian_(config.algorithm == MatchAlgorithm::kHungarian),
      // ro_gdiou_bev and the BackPredict mix have no bound for the candidate pairs: they score the full matrix.
      sparse_(config.association == mot3d::Association::kSparse && config.metric != AffinityMetric::kRoGdiouBev &&
              config.back_predict == 0.0),
      second_affinities_(config) {}

void Associator::match(Affinities& a, std::size_t first_stage) {
  const std::size_t nt = a.track_count();
  first_.reset(first_stage, nt);
  if (first_stage > 0 && nt > 0) {
    if (sparse_) {
      match_sparse(a, first_stage, first_);
    } else {
      match_dense(a, first_stage);
    }
  }
  if (first_stage < a.detection_count()) {
    first_.det_to_trk.resize(a.detection_count(), kUnassigned);
    second_cols_.clear();
    for (std::size_t t = 0; t < nt; ++t) {
      if (!first_.trk_matched[t]) second_cols_.push_back(static_cast<int>(t));
    }
    if (!second_cols_.empty() && sparse_) {
      match_second_stage_sparse(a, first_stage);
    } else if (!second_cols_.empty()) {
      match_second_stage(a, first_stage);
    }
  }
  list_births(first_stage);
}

/// The matching over the view by the configured algorithm, maximising.
void Associator::assign(const MatrixView& view, std::span<int> picks) {
  if (hungarian_) {
    solver_.solve(view, /*maximize=*/true, picks);
  } else {
    greedy_assignment(view, /*maximize=*/true, picks, greedy_scratch_);
  }
}

void Associator::match_dense(const Affinities& a, std::size_t nd) {
  a.fill_rows(nd, matrix_);
  const MatrixView view{matrix_.data(), static_cast<int>(nd), static_cast<int>(a.track_count())};
  assign(view, first_.det_to_trk);
  for (std::size_t d = 0; d < nd; ++d) {
    const int t = first_.det_to_trk[d];
    if (t >= 0) first_.settle(d, t, view(static_cast<int>(d), t), a.min_affinity());
  }
}

void Associator::Matching::settle(std::size_t d, int t, double value, double min_affinity) {
  if (value < min_affinity) {
    det_to_trk[d] = kRejected;
  } else {
    det_to_trk[d] = t;
    trk_matched[static_cast<std::size_t>(t)] = 1;
  }
}

/// The sparse path gives match_dense()'s result exactly for every metric and algorithm: greedy on the
/// candidates (greedy_sparse), Hungarian on IoU on the candidates (every other entry is 0), and Hungarian
/// on a signed metric on the candidates plus the far pairs its search cannot rule out by distance
/// (FarAffinities): every track of the smaller side is paired, through pairs far below the threshold
/// whose values decide the outcome.
void Associator::match_sparse(Affinities& a, std::size_t nd, Matching& out) {
  a.candidates(nd, candidates_);
  if (!hungarian_) {
    greedy_sparse(a, nd, out);
    return;
  }
  const int rows = static_cast<int>(nd), cols = static_cast<int>(a.track_count());
  const CandidateRows& c = candidates_;
  if (!a.is_iou()) {
    // The dense solver minimises -1 * affinity: the same values, negated exactly.
    costs_.resize(c.values.size());
    for (std::size_t k = 0; k < c.values.size(); ++k) costs_[k] = -c.values[k];
    const FarAffinities far(a, nd);
    gated_solver_.solve({rows, cols, c.begin, c.cols, costs_}, far, out.det_to_trk);
  } else {
    sparse_solver_.solve({rows, cols, c.begin, c.cols, c.values}, /*maximize=*/true, out.det_to_trk);
  }
  const double min_affinity = a.min_affinity();
  for (std::size_t d = 0; d < nd; ++d) {
    const int t = out.det_to_trk[d];
    if (t < 0) continue;
    // Off the candidates the entry is 0 for IoU; a pair outside a signed metric's gate is scored.
    bool found = false;
    double value = 0.0;
    for (int k = c.begin[d]; k < c.begin[d + 1]; ++k) {
      if (c.cols[static_cast<std::size_t>(k)] == t) {
        value = c.values[static_cast<std::size_t>(k)];
        found = true;
      }
    }
    if (!found && !a.is_iou()) value = a.entry(d, static_cast<std::size_t>(t));
    out.settle(d, t, value, min_affinity);
  }
}

/// greedy_assignment over the full matrix takes pairs best first (ties in row-major order) until the
/// smaller side is used up. Every pair at or above the threshold comes before every pair below it, so the
/// matches are the greedy matching of the candidates alone; what follows pairs the left-over detections
/// with left-over tracks below the threshold (rejected), which only decides which detections are left
/// out when they outnumber the tracks: then the left-over block is scored and run greedily as well.
void Associator::greedy_sparse(const Affinities& a, std::size_t nd, Matching& out) {
  const std::size_t nt = a.track_count();
  const CandidateRows& c = candidates_;
  const std::size_t n = c.cols.size();
  order_.resize(n);
  cand_row_.resize(n);
  for (std::size_t d = 0; d < nd; ++d) {
    for (int k = c.begin[d]; k < c.begin[d + 1]; ++k) cand_row_[static_cast<std::size_t>(k)] = static_cast<int>(d);
  }
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(), [&](int p, int q) {
    const auto i = static_cast<std::size_t>(p), j = static_cast<std::size_t>(q);
    const double vi = c.values[i], vj = c.values[j];
    if (vi != vj) return vi > vj;
    return cand_row_[i] != cand_row_[j] ? cand_row_[i] < cand_row_[j] : c.cols[i] < c.cols[j];
  });
  for (const int k : order_) {
    const auto d = static_cast<std::size_t>(cand_row_[static_cast<std::size_t>(k)]);
    const int t = c.cols[static_cast<std::size_t>(k)];
    if (out.det_to_trk[d] != kUnassigned || out.trk_matched[static_cast<std::size_t>(t)]) continue;
    out.det_to_trk[d] = t;
    out.trk_matched[static_cast<std::size_t>(t)] = 1;
  }
  free_dets_.clear();
  free_trks_.clear();
  for (std::size_t d = 0; d < nd; ++d) {
    if (out.det_to_trk[d] == kUnassigned) free_dets_.push_back(static_cast<int>(d));
  }
  for (std::size_t t = 0; t < nt; ++t) {
    if (!out.trk_matched[t]) free_trks_.push_back(static_cast<int>(t));
  }
  if (free_trks_.empty()) return;
  if (free_dets_.size() <= free_trks_.size()) {
    for (const int d : free_dets_) out.det_to_trk[static_cast<std::size_t>(d)] = kRejected;
    return;
  }
  // More left-over detections than tracks: greedy on the left-over block decides which are paired.
  a.fill_block(free_dets_, free_trks_, block_);
  const std::size_t fd = free_dets_.size();
  block_pick_.resize(fd);
  greedy_assignment({block_.data(), static_cast<int>(fd), static_cast<int>(free_trks_.size())}, /*maximize=*/true,
                    block_pick_, greedy_scratch_);
  for (std::size_t i = 0; i < fd; ++i) {
    if (block_pick_[i] >= 0) out.det_to_trk[static_cast<std::size_t>(free_dets_[i])] = kRejected;
  }
}

/// The second stage: the low-score detections (those after first_stage) against the tracks the first
/// stage left unmatched (second_cols_, not empty), on the full block between them, with the same metric,
/// algorithm and threshold.
void Associator::match_second_stage(const Affinities& a, std::size_t n1) {
  const std::size_t n2 = a.detection_count() - n1;
  const std::size_t ft = second_cols_.size();
  rows_.resize(n2);
  std::iota(rows_.begin(), rows_.end(), static_cast<int>(n1));
  a.fill_block(rows_, second_cols_, block_);
  const MatrixView view{block_.data(), static_cast<int>(n2), static_cast<int>(ft)};
  block_pick_.assign(n2, kUnassigned);
  assign(view, block_pick_);
  for (std::size_t i = 0; i < n2; ++i) {
    const int j = block_pick_[i];
    if (j >= 0) {
      first_.settle(n1 + i, second_cols_[static_cast<std::size_t>(j)], view(static_cast<int>(i), j), a.min_affinity());
    }
  }
}

/// match_second_stage()'s result from the candidate pairs: the block between the second stage's detections
/// and the unmatched tracks is a frame of its own, whose sparse matching equals the dense one on it (see
/// match_sparse). Its boxes are copied in order (rows and columns keep the block's order, and so its ties).
void Associator::match_second_stage_sparse(const Affinities& a, std::size_t n1) {
  const std::size_t n2 = a.detection_count() - n1;
  const std::span<const Detection> dets = a.detections();
  second_dets_.assign(dets.begin() + static_cast<std::ptrdiff_t>(n1), dets.end());
  second_trks_.clear();
  second_predictions_.clear();
  for (const int t : second_cols_) {
    second_trks_.push_back(a.tracks()[static_cast<std::size_t>(t)]);
    if (a.needs_predictions()) second_predictions_.push_back(a.predictions()[static_cast<std::size_t>(t)]);
  }
  second_affinities_.prepare(second_dets_, second_trks_, second_predictions_);
  second_.reset(n2, second_cols_.size());
  match_sparse(second_affinities_, n2, second_);
  for (std::size_t i = 0; i < n2; ++i) {
    const int j = second_.det_to_trk[i];
    if (j >= 0) {
      const int t = second_cols_[static_cast<std::size_t>(j)];
      first_.det_to_trk[n1 + i] = t;
      first_.trk_matched[static_cast<std::size_t>(t)] = 1;
    } else if (j == kRejected) {
      first_.det_to_trk[n1 + i] = kRejected;
    }
  }
}

void Associator::list_births(std::size_t first_stage) {
  births_.clear();
  for (const int group : {kUnassigned, kRejected}) {
    for (std::size_t d = 0; d < first_stage; ++d) {
      if (first_.det_to_trk[d] == group) births_.push_back(static_cast<int>(d));
    }
  }
}

}  // namespace mot3d::track_detail
