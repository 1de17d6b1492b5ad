#pragma once
// The tracker's first stage: which of a frame's detections it works on, and in which order (internal).

#include <cstddef>
#include <span>
#include <vector>

#include "mot3d/geometry/bev_grid.hpp"
#include "mot3d/track/tracker.hpp"

namespace mot3d::track_detail {

/// The detections a frame is matched with, from TrackerConfig's score_floor, nms_threshold and
/// two_stage_score: those below the floor and those suppressed by a stronger overlapping one dropped, the
/// confident ones (at or above two_stage_score) first and the rest after, each group in input order.
class Prefilter {
 public:
  struct Selection {
    std::span<const Detection> detections;  ///< the kept ones, first stage first
    std::size_t first_stage = 0;            ///< how many of them are matched first and may start tracks

    [[nodiscard]] std::span<const Detection> first() const noexcept { return detections.first(first_stage); }
  };

  explicit Prefilter(const TrackerConfig& config) noexcept;

  /// The selection from `in`: `in` itself when no rule is set, else a view of this object's storage,
  /// valid until the next call.
  Selection select(std::span<const Detection> in);

 private:
  void suppress(std::span<const Detection> in);

  double score_floor_;
  double nms_threshold_;
  double nms_scale_;
  double two_stage_score_;
  // Scratch, reused from frame to frame.
  std::vector<Detection> selected_, low_;
  std::vector<char> keep_;
  std::vector<int> order_, rank_;
  std::vector<double> xs_, zs_;
  std::vector<Box3D> footprints_;  // the boxes as the suppression compares them (nms_scale)
  BevGrid grid_;
};

}  // namespace mot3d::track_detail
