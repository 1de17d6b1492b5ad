#pragma once
// Decoupled size smoothing (TrackerConfig::size_window): what a track reports as its size (internal).

#include <algorithm>
#include <array>

#include "mot3d/geometry/box3d.hpp"
#include "mot3d/track/tracker_config.hpp"

namespace mot3d::track_detail {

/// The sizes (l, w, h) of a track's last `size_window` matched detections, birth included, in a fixed ring:
/// the track reports their median, each dimension apart (the mean of the middle two for an even count),
/// while its filter keeps estimating the box as before. Allocation-free.
class SizeWindow {
 public:
  void push(const Box3D& box, int window) noexcept {
    sizes_[static_cast<std::size_t>(next_)] = {box.l, box.w, box.h};
    next_ = (next_ + 1) % window;
    count_ = std::min(count_ + 1, window);
  }

  /// `box` with its size replaced by the window's medians (unchanged before the first push).
  void apply(Box3D& box) const noexcept {
    if (count_ == 0) return;
    box.l = median(0);
    box.w = median(1);
    box.h = median(2);
  }

 private:
  [[nodiscard]] double median(std::size_t dim) const noexcept {
    std::array<double, kMaxSizeWindow> v{};
    for (int i = 0; i < count_; ++i) v[static_cast<std::size_t>(i)] = sizes_[static_cast<std::size_t>(i)][dim];
    const auto n = static_cast<std::size_t>(count_);
    std::sort(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n));
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }

  std::array<std::array<double, 3>, kMaxSizeWindow> sizes_{};
  int count_ = 0;
  int next_ = 0;
};

}  // namespace mot3d::track_detail
