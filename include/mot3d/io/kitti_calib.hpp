#pragma once
/// \file
/// KITTI calibration files (`calib/<seq>.txt`): the camera projections and the rectifying rotation.

#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace mot3d::io {

/// What mot3d reads of a KITTI calibration file. KITTI's boxes (labels, detections, tracks) are in the
/// rectified frame of camera 0, so P2 alone maps them into the left colour image: x_image ~ P2 [X; 1].
/// R0_rect rotates the unrectified reference frame into the rectified one (Velodyne points need it,
/// boxes do not); it is read and checked so that a file without it is refused as KITTI's devkit would.
struct KittiCalib {
  Eigen::Matrix<double, 3, 4> P2 = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix3d R0_rect = Eigen::Matrix3d::Identity();
  /// Velodyne to (unrectified) camera 0 and IMU to Velodyne (`Tr_velo_to_cam` / `Tr_velo_cam`,
  /// `Tr_imu_to_velo` / `Tr_imu_velo`), when the file has them: the oxts poses need both.
  std::optional<Eigen::Matrix<double, 3, 4>> Tr_velo_to_cam, Tr_imu_to_velo;
};

/// Parses `KEY: v1 v2 ...` lines (P0..P3 12 numbers, R0_rect or R_rect 9, Tr_* 12 (those two kept); other
/// keys ignored). The colon is optional: the KITTI tracking devkit's files write `R_rect`, `Tr_velo_cam`
/// and `Tr_imu_velo` without one.
/// ParseError naming file, line and column for a line that does not start with a key, a non-number, a
/// wrong count for P2, R0_rect or a Tr_*, a key given twice, a P2 whose last row is zero (no depth), an
/// R0_rect or Tr_* rotation that is not orthonormal with determinant 1 (to kRigidTolerance), or a missing
/// P2 or R0_rect.
[[nodiscard]] KittiCalib parse_kitti_calib(std::string_view text, const std::string& file_name);
[[nodiscard]] KittiCalib read_kitti_calib(const std::string& path);

}  // namespace mot3d::io
