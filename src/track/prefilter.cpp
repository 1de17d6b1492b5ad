#include "prefilter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "affinity_bounds.hpp"
#include "mot3d/geometry/overlap.hpp"

namespace mot3d::track_detail {

Prefilter::Prefilter(const TrackerConfig& config) noexcept
    : score_floor_(config.score_floor),
      nms_threshold_(config.nms_threshold),
      nms_scale_(config.nms_scale),
      two_stage_score_(config.two_stage_score) {}

Prefilter::Selection Prefilter::select(std::span<const Detection> in) {
  constexpr double kOff = -std::numeric_limits<double>::infinity();
  const bool floor = score_floor_ > kOff;
  const bool nms = nms_threshold_ < 1.0;
  const bool two_stage = two_stage_score_ > kOff;
  if (!floor && !nms && !two_stage) return {in, in.size()};
  keep_.assign(in.size(), 1);
  for (std::size_t d = 0; d < in.size(); ++d) keep_[d] = in[d].score >= score_floor_;
  if (nms) suppress(in);
  selected_.clear();
  low_.clear();
  for (std::size_t d = 0; d < in.size(); ++d) {
    if (!keep_[d]) continue;
    (in[d].score >= two_stage_score_ ? selected_ : low_).push_back(in[d]);
  }
  const std::size_t first_stage = selected_.size();
  selected_.insert(selected_.end(), low_.begin(), low_.end());
  return {selected_, first_stage};
}

/// Greedy BEV non-maximum suppression over the kept detections: best score first (ties: input order), each
/// drops the later-ranked ones overlapping it by more than nms_threshold. A detection can only suppress
/// those whose footprints may touch its own (nms_threshold > 0), which a grid over the detections finds:
/// the same outcome as testing every later-ranked one, in time linear in the detections and their near
/// pairs.
void Prefilter::suppress(std::span<const Detection> in) {
  order_.clear();
  for (std::size_t d = 0; d < in.size(); ++d) {
    if (keep_[d]) order_.push_back(static_cast<int>(d));
  }
  // Ties broken by input order explicitly: std::sort, unlike std::stable_sort, needs no buffer.
  std::sort(order_.begin(), order_.end(), [&](int a, int b) {
    const double sa = in[static_cast<std::size_t>(a)].score, sb = in[static_cast<std::size_t>(b)].score;
    return sa > sb || (sa == sb && a < b);
  });
  rank_.assign(in.size(), -1);
  xs_.resize(in.size());
  zs_.resize(in.size());
  footprints_.resize(in.size());
  double r_max = 0.0, r_sum = 0.0;
  for (std::size_t d = 0; d < in.size(); ++d) {
    xs_[d] = in[d].box.x;
    zs_[d] = in[d].box.z;
    footprints_[d] = in[d].box;
    footprints_[d].l *= nms_scale_;
    footprints_[d].w *= nms_scale_;
    const double r = circumradius(footprints_[d]);
    r_max = std::max(r_max, r);
    r_sum += r;
  }
  for (std::size_t i = 0; i < order_.size(); ++i) rank_[static_cast<std::size_t>(order_[i])] = static_cast<int>(i);
  if (order_.empty()) return;
  const double cell = 2.0 * r_sum / static_cast<double>(in.size());
  grid_.build(xs_, zs_, std::isfinite(cell) && cell > 0.0 ? cell : 1.0);
  for (std::size_t i = 0; i < order_.size(); ++i) {
    const auto a_index = static_cast<std::size_t>(order_[i]);
    if (!keep_[a_index]) continue;
    const Box3D& a = footprints_[a_index];
    grid_.for_each_near(a.x, a.z, circumradius(a) + r_max, [&](int k) {
      const auto b = static_cast<std::size_t>(k);
      if (rank_[b] > static_cast<int>(i) && keep_[b] && may_overlap_bev(a, footprints_[b]) &&
          iou_bev(a, footprints_[b]) > nms_threshold_) {
        keep_[b] = 0;
      }
    });
  }
}

}  // namespace mot3d::track_detail
