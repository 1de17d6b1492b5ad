#pragma once
// The GT x tracker box pairs of one frame that can overlap, from a BEV grid (internal to eval).

#include <algorithm>
#include <cmath>
#include <vector>

#include "mot3d/eval/kitti_eval.hpp"
#include "mot3d/geometry/bev_grid.hpp"
#include "mot3d/io/kitti_tracking.hpp"

namespace mot3d::eval::detail {

/// Finds, for each GT box of a frame, the tracker boxes it could match.
class CandidatePairs {
 public:
  /// Calls pair(i, j) for every GT i (in order) and each tracker box j (ascending) that may match it, then
  /// row_end(i): in the 3D IoU mode the boxes whose footprints' circumscribed circles meet (any other pair
  /// has IoU 0), in the distance mode those within the threshold; in the 2D mode, and for a handful of
  /// tracker boxes, every pair.
  template <typename Pair, typename RowEnd>
  void visit(const std::vector<const io::KittiObject*>& gts,
             const std::vector<const io::KittiObject*>& trks,
             const EvalOptions& o,
             Pair&& pair,
             RowEnd&& row_end) {
    if (o.mode == MatchMode::kIou2d || trks.size() < 16) {
      for (std::size_t i = 0; i < gts.size(); ++i) {
        for (std::size_t j = 0; j < trks.size(); ++j) pair(i, j);
        row_end(i);
      }
      return;
    }
    x_.resize(trks.size());
    z_.resize(trks.size());
    double r_max = 0.0;
    for (std::size_t j = 0; j < trks.size(); ++j) {
      x_[j] = trks[j]->box.x;
      z_[j] = trks[j]->box.z;
      r_max = std::max(r_max, circumradius(trks[j]->box));
    }
    const bool distance = o.mode == MatchMode::kDistance;
    grid_.build(x_, z_, std::max(distance ? o.threshold : 2.0 * r_max, 1e-3));
    for (std::size_t i = 0; i < gts.size(); ++i) {
      const Box3D& g = gts[i]->box;
      near_.clear();
      grid_.for_each_near(g.x, g.z, distance ? o.threshold : circumradius(g) + r_max,
                          [&](int j) { near_.push_back(j); });
      std::sort(near_.begin(), near_.end());
      for (const int j : near_) pair(i, static_cast<std::size_t>(j));
      row_end(i);
    }
  }

 private:
  static double circumradius(const Box3D& b) { return 0.5 * std::hypot(b.l, b.w); }

  BevGrid grid_;
  std::vector<double> x_, z_;
  std::vector<int> near_;
};

}  // namespace mot3d::eval::detail
