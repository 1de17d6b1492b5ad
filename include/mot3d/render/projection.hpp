#pragma once
/// \file
/// The geometry of the pictures: boxes projected into a camera image, and the bird's-eye-view frame.

#include <array>

#include <Eigen/Core>

#include "mot3d/geometry/box3d.hpp"

namespace mot3d::render {

/// A line segment in pixels.
struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

/// The 12 edges of a box by corner indices of corners_3d(): the bottom face, the top face, the uprights.
inline constexpr std::array<std::array<int, 2>, 12> kBoxEdges = {
    {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

/// Projects the segment p -> q (KITTI rectified camera frame, metres) with the 3 x 4 matrix P: first cut
/// where it passes closer than `near` in depth (P's last row, metres for KITTI's P2) so nothing behind the
/// camera folds back into the image, then clipped to the image [0, width] x [0, height]. False when no part
/// of it is seen.
[[nodiscard]] bool project_segment(const Eigen::Vector3d& p,
                                   const Eigen::Vector3d& q,
                                   const Eigen::Matrix<double, 3, 4>& P,
                                   double width,
                                   double height,
                                   Segment& out,
                                   double near = 0.1) noexcept;

/// The seen parts of `box`'s edges (kBoxEdges order, unseen edges left out): written to `out`, counted.
int project_box(const Box3D& box,
                const Eigen::Matrix<double, 3, 4>& P,
                double width,
                double height,
                std::array<Segment, 12>& out,
                double near = 0.1) noexcept;

/// A bird's-eye view: the ground plane (camera x to the right, z forward, up in the picture) seen from
/// above, ego at the origin. `to_pixel` maps metres to pixels with one scale on both axes (the larger
/// span fits the picture), the view centred.
struct BevView {
  double x_min = -40.0, x_max = 40.0;  ///< metres, lateral
  double z_min = -10.0, z_max = 70.0;  ///< metres, forward
  int width = 800, height = 800;       ///< pixels

  [[nodiscard]] double scale() const noexcept;  ///< pixels per metre
  [[nodiscard]] Eigen::Vector2d to_pixel(double x, double z) const noexcept;
};

}  // namespace mot3d::render
