#pragma once
/// \file
/// Box3D: an oriented 3D box in the KITTI rectified camera frame.

#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Core>

namespace mot3d {

/// A point in the bird's-eye-view (BEV) plane: the camera frame's x-z plane, x right, z forward (metres).
using PointBev = Eigen::Vector2d;

/// An oriented box in the KITTI rectified camera frame (x right, y down, z forward; metres, radians).
///
/// (x, y, z) is the centre of the box's *bottom* face; the box spans y - h .. y vertically (y points down).
/// `yaw` is KITTI's rot_y, a rotation about the camera y axis: the box's length axis points along
/// (cos yaw, -sin yaw) in the BEV (x, z) plane and its width axis along (sin yaw, cos yaw).
/// Invariant expected by the geometry functions: all fields finite, l, w, h >= 0 (checked at the io boundary).
struct Box3D {
  double x = 0.0;    ///< bottom-centre x, metres
  double y = 0.0;    ///< bottom-centre y (down), metres
  double z = 0.0;    ///< bottom-centre z (forward), metres
  double yaw = 0.0;  ///< rotation about +y, radians
  double l = 0.0;    ///< length, along the heading, metres
  double w = 0.0;    ///< width, metres
  double h = 0.0;    ///< height, metres

  /// Geometric centre of the box (camera frame).
  [[nodiscard]] Eigen::Vector3d centre() const { return {x, y - 0.5 * h, z}; }
  /// Centre of the box in the BEV plane.
  [[nodiscard]] PointBev centre_bev() const { return {x, z}; }
  [[nodiscard]] double volume() const { return l * w * h; }
  [[nodiscard]] double area_bev() const { return l * w; }
  /// Top (smallest y) and bottom (largest y) of the box.
  [[nodiscard]] double y_top() const { return y - h; }
  [[nodiscard]] double y_bottom() const { return y; }

  friend bool operator==(const Box3D&, const Box3D&) = default;
};

/// The four BEV corners of `box`, counter-clockwise in the (x, z) plane seen with x to the right and z up,
/// i.e. positive signed area, starting at the front-left corner.
[[nodiscard]] std::array<PointBev, 4> corners_bev(const Box3D& box) noexcept;

/// The eight corners of `box` in the camera frame: 0-3 the bottom face (y = box.y), 4-7 the top face
/// (y = box.y - h), corner i + 4 above corner i. The order is the one of KITTI's devkit and AB3DMOT
/// (x: +l/2, +l/2, -l/2, -l/2; z: +w/2, -w/2, -w/2, +w/2 in the box frame).
[[nodiscard]] std::array<Eigen::Vector3d, 8> corners_3d(const Box3D& box) noexcept;

/// Wraps an angle into [-pi, pi). An angle less than one turn out of range is moved by exactly one 2*pi
/// step (as AB3DMOT does, so results agree to the bit); others are reduced with std::remainder.
/// Non-finite input is returned unchanged.
[[nodiscard]] inline double wrap_angle(double a) noexcept {
  constexpr double kPi = std::numbers::pi;
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  if (a >= kPi) {
    a -= kTwoPi;
  } else if (a < -kPi) {
    a += kTwoPi;
  }
  if ((a >= -kPi && a < kPi) || !std::isfinite(a)) return a;
  a = std::remainder(a, kTwoPi);
  return a >= kPi ? a - kTwoPi : a;
}

/// True when every field is finite and the sizes are non-negative.
[[nodiscard]] inline bool is_valid(const Box3D& b) noexcept {
  return std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.z) && std::isfinite(b.yaw) && std::isfinite(b.l) &&
         std::isfinite(b.w) && std::isfinite(b.h) && b.l >= 0.0 && b.w >= 0.0 && b.h >= 0.0;
}

}  // namespace mot3d
