#pragma once
/// \file
/// BevGrid: a uniform grid over the bird's-eye-view (x, z) plane for finding the points near a query, the
/// spatial index behind sparse association (tracker) and sparse matching (evaluation).

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace mot3d {

/// Points in the BEV plane bucketed into square cells. for_each_near() visits every point that may lie
/// within a radius of a query: a superset of those within it (each once), never one missed, so a caller
/// that applies its own exact test afterwards gets exactly the pairs that pass it. Reused across frames it
/// allocates nothing once its buffers fit the largest frame.
class BevGrid {
 public:
  /// Rebuilds the grid over points (x[i], z[i]) (finite; x and z of equal length) with cells of about
  /// `cell` metres (> 0). The cell grows when the points are spread so thinly that the grid would have
  /// many more cells than points.
  void build(std::span<const double> x, std::span<const double> z, double cell);

  /// Calls f(i) for each point i of the last build() that may lie within `radius` (>= 0) of (x, z).
  template <typename F>
  void for_each_near(double x, double z, double radius, F&& f) const {
    if (nx_ == 0) return;
    // A margin far above rounding, so a point on the circle's edge is never lost to floor().
    const double r = radius + 1e-9 * (1.0 + radius + std::abs(x) + std::abs(z));
    // Clamped like the points were in build(), so a point clamped into an edge cell is still found.
    const long ix0 = std::clamp(cell_of(x - r, x0_), 0L, nx_ - 1), ix1 = std::clamp(cell_of(x + r, x0_), 0L, nx_ - 1);
    const long iz0 = std::clamp(cell_of(z - r, z0_), 0L, nz_ - 1), iz1 = std::clamp(cell_of(z + r, z0_), 0L, nz_ - 1);
    for (long iz = iz0; iz <= iz1; ++iz) {
      const long row = iz * nx_;
      const int* first = items_.data() + start_[static_cast<std::size_t>(row + ix0)];
      const int* last = items_.data() + start_[static_cast<std::size_t>(row + ix1 + 1)];
      for (const int* it = first; it != last; ++it) f(*it);
    }
  }

  [[nodiscard]] double cell_size() const noexcept { return cell_; }

 private:
  [[nodiscard]] long cell_of(double v, double origin) const noexcept {
    const double c = std::floor((v - origin) * inv_cell_);
    if (!(c > -1e15)) return -1;  // far below (or NaN): before the first cell
    if (c > 1e15) return 1L << 50;
    return static_cast<long>(c);
  }

  double x0_ = 0.0, z0_ = 0.0, cell_ = 1.0, inv_cell_ = 1.0;
  long nx_ = 0, nz_ = 0;
  std::vector<int> start_;  // (nx * nz + 1) offsets into items_, cells row by row (z major)
  std::vector<int> items_;  // point indices bucketed by cell
  std::vector<long> cell_index_;
};

}  // namespace mot3d
