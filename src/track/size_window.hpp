#pragma once
// Decoupled size and heading smoothing (TrackerConfig::size_window, heading_window): what a track reports
// as its size and heading (internal).

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "mot3d/geometry/box3d.hpp"
#include "mot3d/track/tracker_config.hpp"

namespace mot3d::track_detail {

/// The boxes of a track's last matched detections, birth included, in a fixed ring of kMaxSizeWindow:
/// the track reports the median of the last size_window sizes (each of l, w, h apart; the mean of the
/// middle two for an even count) and, with heading_window, its heading moved by the mean offset of the
/// last heading_window detections' headings from it (each taken modulo pi to within a quarter turn of it,
/// so a detection seen back to front counts as the same heading), while its filter estimates the box as
/// before. Allocation-free.
class SizeWindow {
 public:
  void push(const Box3D& box) noexcept {
    boxes_[static_cast<std::size_t>(next_)] = box;
    next_ = (next_ + 1) % kMaxSizeWindow;
    count_ = std::min(count_ + 1, kMaxSizeWindow);
  }

  /// `box` with its size and heading from the windows (a window of 1 leaves the filter's).
  void apply(Box3D& box, int size_window, int heading_window) const noexcept {
    if (count_ == 0) return;
    if (size_window > 1) {
      box.l = median(size_window, &Box3D::l);
      box.w = median(size_window, &Box3D::w);
      box.h = median(size_window, &Box3D::h);
    }
    if (heading_window > 1) {
      constexpr double kPi = std::numbers::pi;
      const int n = std::min(heading_window, count_);
      double sum = 0.0;
      for (int i = 0; i < n; ++i) {
        double d = wrap_angle(at(i).yaw - box.yaw);
        if (d > kPi / 2) d -= kPi;
        if (d < -kPi / 2) d += kPi;
        sum += d;
      }
      box.yaw = wrap_angle(box.yaw + sum / n);
    }
  }

 private:
  /// The i-th most recent box.
  [[nodiscard]] const Box3D& at(int i) const noexcept {
    return boxes_[static_cast<std::size_t>((next_ - 1 - i + 2 * kMaxSizeWindow) % kMaxSizeWindow)];
  }

  [[nodiscard]] double median(int window, double Box3D::*dim) const noexcept {
    std::array<double, kMaxSizeWindow> v{};
    const int n = std::min(window, count_);
    for (int i = 0; i < n; ++i) v[static_cast<std::size_t>(i)] = at(i).*dim;
    const auto m = static_cast<std::size_t>(n);
    std::sort(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m));
    return m % 2 == 1 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]);
  }

  std::array<Box3D, kMaxSizeWindow> boxes_{};
  int count_ = 0;
  int next_ = 0;
};

}  // namespace mot3d::track_detail
