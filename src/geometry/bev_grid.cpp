#include "mot3d/geometry/bev_grid.hpp"

#include <cassert>
#include <limits>

namespace mot3d {

void BevGrid::build(std::span<const double> x, std::span<const double> z, double cell) {
  assert(x.size() == z.size());
  assert(cell > 0.0);
  const std::size_t n = x.size();
  nx_ = nz_ = 0;
  if (n == 0) return;
  double xmin = x[0], xmax = x[0], zmin = z[0], zmax = z[0];
  for (std::size_t i = 1; i < n; ++i) {
    xmin = std::min(xmin, x[i]);
    xmax = std::max(xmax, x[i]);
    zmin = std::min(zmin, z[i]);
    zmax = std::max(zmax, z[i]);
  }
  // At most about 4 cells a point (and 64 at least): a sparse scene gets coarser cells, not a huge grid.
  const double max_cells = 4.0 * static_cast<double>(n) + 64.0;
  const double ex = xmax - xmin, ez = zmax - zmin;
  cell_ = std::isfinite(cell) && cell > 0.0 ? cell : 1.0;
  if ((ex / cell_ + 1.0) * (ez / cell_ + 1.0) > max_cells) {
    // Smallest cell that fits: (ex / c + 1)(ez / c + 1) <= max_cells, from the quadratic in 1 / c.
    const double a = max_cells - 1.0, b = ex + ez, c = ex * ez;
    cell_ = (b + std::sqrt(b * b + 4.0 * a * c)) / (2.0 * a);
    if (!std::isfinite(cell_) || cell_ <= 0.0) cell_ = std::numeric_limits<double>::max();
  }
  inv_cell_ = 1.0 / cell_;
  x0_ = xmin;
  z0_ = zmin;
  nx_ = std::max(1L, std::min(cell_of(xmax, x0_) + 1, static_cast<long>(max_cells)));
  nz_ = std::max(1L, std::min(cell_of(zmax, z0_) + 1, static_cast<long>(max_cells) / nx_ + 1));
  const auto cells = static_cast<std::size_t>(nx_ * nz_);
  start_.assign(cells + 1, 0);
  cell_index_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const long ix = std::clamp(cell_of(x[i], x0_), 0L, nx_ - 1);
    const long iz = std::clamp(cell_of(z[i], z0_), 0L, nz_ - 1);
    cell_index_[i] = iz * nx_ + ix;
    ++start_[static_cast<std::size_t>(cell_index_[i])];
  }
  // start_[c] becomes the end of cell c; filling from the back turns it into the beginning, with each
  // cell's points in ascending order.
  for (std::size_t c = 1; c < cells; ++c) start_[c] += start_[c - 1];
  start_[cells] = static_cast<int>(n);
  items_.resize(n);
  for (std::size_t i = n; i-- > 0;) {
    items_[static_cast<std::size_t>(--start_[static_cast<std::size_t>(cell_index_[i])])] = static_cast<int>(i);
  }
}

}  // namespace mot3d
