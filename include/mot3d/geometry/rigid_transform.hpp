#pragma once
/// \file
/// RigidTransform: a rotation and a translation between two sensor frames (the ego's motion between frames).

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "mot3d/geometry/box3d.hpp"

namespace mot3d {

/// p_to = rotation * p_from + translation. Poses are written `a_from_b`: the transform taking points in
/// frame b's coordinates to frame a's, so `a_from_b * b_from_c` is `a_from_c`.
struct RigidTransform {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  [[nodiscard]] Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return rotation * p + translation; }
  /// The inverse transform (rotation assumed orthonormal).
  [[nodiscard]] RigidTransform inverse() const {
    RigidTransform t;
    t.rotation = rotation.transpose();
    t.translation = -(t.rotation * translation);
    return t;
  }
  friend RigidTransform operator*(const RigidTransform& a, const RigidTransform& b) {
    RigidTransform t;
    t.rotation = a.rotation * b.rotation;
    t.translation = a.rotation * b.translation + a.translation;
    return t;
  }
};

/// p_to = linear * p_from + translation, with any linear part: a map of points that need not be rigid.
/// Only AB3DMOT 2022's ego compensation uses one (FrameContext::centre_motion), whose map is not a rigid
/// change of frame.
struct AffineTransform {
  Eigen::Matrix3d linear = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  [[nodiscard]] Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return linear * p + translation; }
};

/// The yaw (KITTI rot_y, about the camera y axis) of a heading after `rotation`: the box's length axis,
/// (cos yaw, 0, -sin yaw), is rotated and its direction in the x-z plane taken. Exact for rotations about
/// y; for a small pitch or roll, the heading of the rotated axis's ground projection. In [-pi, pi].
[[nodiscard]] inline double rotate_yaw(const Eigen::Matrix3d& rotation, double yaw) {
  const Eigen::Vector3d d = rotation * Eigen::Vector3d(std::cos(yaw), 0.0, -std::sin(yaw));
  return std::atan2(-d.z(), d.x());
}

/// `box` moved by `t`: its bottom centre transformed, its heading rotated (rotate_yaw), its size kept.
[[nodiscard]] inline Box3D transform_box(const RigidTransform& t, const Box3D& box) {
  const Eigen::Vector3d p = t.apply(Eigen::Vector3d(box.x, box.y, box.z));
  return Box3D{p.x(), p.y(), p.z(), rotate_yaw(t.rotation, box.yaw), box.l, box.w, box.h};
}

/// How far `t` is from rigid: the largest of |R^T R - I| (entrywise) and |det R - 1|; +inf when an entry
/// is not finite.
[[nodiscard]] inline double rigidity_error(const RigidTransform& t) {
  if (!t.rotation.allFinite() || !t.translation.allFinite()) return std::numeric_limits<double>::infinity();
  const double orth = (t.rotation.transpose() * t.rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return std::max(orth, std::abs(t.rotation.determinant() - 1.0));
}

/// False when `t` has a non-finite entry or a rotation that is not orthonormal with determinant 1 (to
/// `tolerance` on R^T R - I and on det R - 1).
[[nodiscard]] inline bool is_rigid(const RigidTransform& t, double tolerance = 1e-6) {
  return rigidity_error(t) <= tolerance;
}

/// How far from a rotation a pose's 3x3 block may be (on R^T R - I and det R - 1) where poses are read
/// (pose files, oxts, calibration) and where Tracker::update takes an ego motion: a pose written with 5 or
/// 6 decimals is off by about 1e-5. What passes is made exactly rigid (orthonormalized) before use.
inline constexpr double kRigidTolerance = 1e-3;
/// A rotation this close to orthonormal is kept as it is: rounding, not an error in the data.
inline constexpr double kExactRigidity = 1e-12;

/// `t` with its rotation replaced by the nearest rotation (the orthogonal polar factor, U V^T of its SVD),
/// so that inverse() is exact; unchanged when it is orthonormal to kExactRigidity already. For a `t` that passes
/// is_rigid(t, kRigidTolerance).
[[nodiscard]] inline RigidTransform orthonormalized(const RigidTransform& t) {
  if (rigidity_error(t) <= kExactRigidity) return t;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(t.rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  RigidTransform out = t;
  out.rotation = svd.matrixU() * svd.matrixV().transpose();
  return out;
}

}  // namespace mot3d
