#include "mot3d/render/projection.hpp"

#include <algorithm>

namespace mot3d::render {
namespace {

/// Liang-Barsky: clips a -> b to [0, w] x [0, h] in place; false when nothing is left.
bool clip_to_rect(Eigen::Vector2d& a, Eigen::Vector2d& b, double w, double h) noexcept {
  const Eigen::Vector2d d = b - a;
  double t0 = 0.0, t1 = 1.0;
  const auto edge = [&](double p, double q) {  // the part where p * t <= q stays
    if (p == 0.0) return q >= 0.0;
    const double t = q / p;
    if (p < 0.0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
    return true;
  };
  if (!edge(-d.x(), a.x()) || !edge(d.x(), w - a.x()) || !edge(-d.y(), a.y()) || !edge(d.y(), h - a.y())) {
    return false;
  }
  const Eigen::Vector2d start = a;
  a = start + t0 * d;
  b = start + t1 * d;
  return true;
}

}  // namespace

bool project_segment(const Eigen::Vector3d& p,
                     const Eigen::Vector3d& q,
                     const Eigen::Matrix<double, 3, 4>& P,
                     double width,
                     double height,
                     Segment& out,
                     double near) noexcept {
  Eigen::Vector3d hp = P.leftCols<3>() * p + P.col(3);
  Eigen::Vector3d hq = P.leftCols<3>() * q + P.col(3);
  const bool p_in = hp.z() >= near, q_in = hq.z() >= near;
  if (!p_in && !q_in) return false;
  // Cut at depth `near`: the homogeneous image point is affine in the 3D point, so interpolate it.
  if (!p_in) hp = hp + (near - hp.z()) / (hq.z() - hp.z()) * (hq - hp);
  if (!q_in) hq = hq + (near - hq.z()) / (hp.z() - hq.z()) * (hp - hq);
  out.a = hp.head<2>() / hp.z();
  out.b = hq.head<2>() / hq.z();
  if (!out.a.allFinite() || !out.b.allFinite()) return false;
  return clip_to_rect(out.a, out.b, width, height);
}

int project_box(const Box3D& box,
                const Eigen::Matrix<double, 3, 4>& P,
                double width,
                double height,
                std::array<Segment, 12>& out,
                double near) noexcept {
  const std::array<Eigen::Vector3d, 8> c = corners_3d(box);
  int n = 0;
  for (const auto& [i, j] : kBoxEdges) {
    if (project_segment(c[static_cast<std::size_t>(i)], c[static_cast<std::size_t>(j)], P, width, height,
                        out[static_cast<std::size_t>(n)], near)) {
      ++n;
    }
  }
  return n;
}

double BevView::scale() const noexcept {
  return std::min(static_cast<double>(width) / (x_max - x_min), static_cast<double>(height) / (z_max - z_min));
}

Eigen::Vector2d BevView::to_pixel(double x, double z) const noexcept {
  const double s = scale();
  const double off_x = 0.5 * (static_cast<double>(width) - s * (x_max - x_min));
  const double off_y = 0.5 * (static_cast<double>(height) - s * (z_max - z_min));
  return {off_x + s * (x - x_min), off_y + s * (z_max - z)};
}

}  // namespace mot3d::render
