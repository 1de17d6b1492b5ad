#include "mot3d/geometry/box3d.hpp"

namespace mot3d {

std::array<PointBev, 4> corners_bev(const Box3D& box) noexcept {
  const double c = std::cos(box.yaw);
  const double s = std::sin(box.yaw);
  // Length axis (c, -s), width axis (s, c) in (x, z); see Box3D. The order +l+w, -l+w, -l-w, +l-w turns
  // counter-clockwise because the two axes form a right-handed pair in (x, z).
  const PointBev u_len{0.5 * box.l * c, -0.5 * box.l * s};
  const PointBev u_wid{0.5 * box.w * s, 0.5 * box.w * c};
  const PointBev centre = box.centre_bev();
  return {centre + u_len + u_wid, centre - u_len + u_wid, centre - u_len - u_wid, centre + u_len - u_wid};
}

std::array<Eigen::Vector3d, 8> corners_3d(const Box3D& box) noexcept {
  const double c = std::cos(box.yaw);
  const double s = std::sin(box.yaw);
  constexpr std::array<double, 8> kX{0.5, 0.5, -0.5, -0.5, 0.5, 0.5, -0.5, -0.5};
  constexpr std::array<double, 8> kZ{0.5, -0.5, -0.5, 0.5, 0.5, -0.5, -0.5, 0.5};
  std::array<Eigen::Vector3d, 8> out;
  for (int i = 0; i < 8; ++i) {
    const double xo = kX[i] * box.l;
    const double zo = kZ[i] * box.w;
    const double yo = i < 4 ? 0.0 : -box.h;
    // R_y(yaw) = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    out[i] = {box.x + c * xo + s * zo, box.y + yo, box.z - s * xo + c * zo};
  }
  return out;
}

}  // namespace mot3d
