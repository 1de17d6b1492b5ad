#include "far_affinities.hpp"

#include <algorithm>
#include <cmath>

namespace mot3d::track_detail {
namespace {
constexpr double kSlack = 1e-9;
}  // namespace

FarAffinities::FarAffinities(const Affinities& affinities, std::size_t rows) : a_(affinities), rows_(rows) {
  stats_[0] = side_stats(0, rows);
  stats_[1] = side_stats(1, a_.track_count());
  if (a_.metric() == AffinityMetric::kMahalanobis) {
    for (const double s : a_.sigmas()) stats_[1].sigma_max = std::max(stats_[1].sigma_max, s);
  }
}

FarAffinities::Stats FarAffinities::side_stats(int side, std::size_t n) const {
  Stats s;
  if (n == 0) return s;
  s.x_min = s.x_max = a_.box(side, 0).x;
  s.z_min = s.z_max = a_.box(side, 0).z;
  for (std::size_t i = 0; i < n; ++i) {
    const Box3D& b = a_.box(side, i);
    s.volume_max = std::max(s.volume_max, b.l * b.w * b.h);
    s.area_max = std::max(s.area_max, b.l * b.w);
    s.area_min = std::min(s.area_min, b.l * b.w);
    s.short_min = std::min(s.short_min, std::min(b.l, b.w));
    s.radius_max = std::max(s.radius_max, circumradius(b));
    s.x_min = std::min(s.x_min, b.x);
    s.x_max = std::max(s.x_max, b.x);
    s.z_min = std::min(s.z_min, b.z);
    s.z_max = std::max(s.z_max, b.z);
  }
  return s;
}

double FarAffinities::cost(int row, int col) const {
  return -a_.entry(static_cast<std::size_t>(row), static_cast<std::size_t>(col));
}

double FarAffinities::pair_bound(int row, int col) const {
  if (a_.is_giou()) return a_.giou_floor(static_cast<std::size_t>(row), static_cast<std::size_t>(col));
  const Box3D& p = box(0, row);
  const Box3D& q = box(1, col);
  const double dx = p.x - q.x, dz = p.z - q.z;
  const double d = std::sqrt(dx * dx + dz * dz);
  if (a_.metric() == AffinityMetric::kMahalanobis) {
    return d / a_.sigma(static_cast<std::size_t>(col)) * (1.0 - kSlack);
  }
  return d * (1.0 - kSlack);
}

double FarAffinities::off_entry_bound() const {
  const double tau = a_.threshold();
  return is_distance(a_.metric()) ? tau * (1.0 - kSlack) - kSlack : -tau - kSlack;
}

double FarAffinities::bound_beyond(int side, int index, double radius) const {
  const Box3D& q = box(side, index);
  const Stats& other = stats_[static_cast<std::size_t>(1 - side)];
  if (a_.is_giou()) {
    if (radius <= circumradius(q) + other.radius_max) return -1.0 - kSlack;
    return giou_cost_floor(side_terms(q, other), radius);
  }
  if (a_.metric() == AffinityMetric::kMahalanobis) return radius / sigma(side, index) * (1.0 - kSlack);
  return radius * (1.0 - kSlack);
}

double FarAffinities::radius_for(int side, int index, double c) const {
  const Box3D& q = box(side, index);
  const Stats& other = stats_[static_cast<std::size_t>(1 - side)];
  if (a_.is_giou()) {
    const double disjoint = (circumradius(q) + other.radius_max) * (1.0 + 1e-9);
    if (c <= -kSlack) return disjoint;
    // 1 - U / ((D s + a) h / 2) >= c + slack  <=>  D >= (2 U / ((1 - c - slack) h) - a) / s
    const double room = 1.0 - c - 2.0 * kSlack;
    if (!(room > 0.0)) return std::numeric_limits<double>::infinity();
    const GiouTerms g = side_terms(q, other);
    return std::max(disjoint, (2.0 * g.u / (room * g.h) - g.a) / g.s * (1.0 + 1e-9));
  }
  if (a_.metric() == AffinityMetric::kMahalanobis) return std::max(0.0, c) * sigma(side, index) * (1.0 + 1e-8);
  return std::max(0.0, c) * (1.0 + 1e-8);
}

bool FarAffinities::within(int side, int index, double radius, std::vector<int>& out) const {
  const Box3D& q = box(side, index);
  const Stats& other = stats_[static_cast<std::size_t>(1 - side)];
  const double fx = std::max(std::abs(q.x - other.x_min), std::abs(q.x - other.x_max));
  const double fz = std::max(std::abs(q.z - other.z_min), std::abs(q.z - other.z_max));
  if (!(radius < std::sqrt(fx * fx + fz * fz))) {  // every point of the other side
    const std::size_t n = side_size(1 - side);
    for (std::size_t k = 0; k < n; ++k) out.push_back(static_cast<int>(k));
    return true;
  }
  if (side == 1 && det_grid_ == nullptr) det_grid_ = &a_.detection_grid(rows_);
  const BevGrid& grid = side == 0 ? a_.track_grid() : *det_grid_;
  grid.for_each_near(q.x, q.z, radius, [&](int k) { out.push_back(k); });
  return false;
}

/// The GiouTerms of box q against any box of the other side (the weakest bound any pair can have).
GiouTerms FarAffinities::side_terms(const Box3D& q, const Stats& other) const noexcept {
  const bool bev = a_.metric() == AffinityMetric::kGiouBev;
  return {bev ? q.l * q.w + other.area_max : q.l * q.w * q.h + other.volume_max, std::min(q.l, q.w) + other.short_min,
          q.l * q.w + other.area_min, bev ? 1.0 : q.h};
}

}  // namespace mot3d::track_detail
