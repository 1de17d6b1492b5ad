// Fuzz target: the pose-file readers (KITTI's frame-numbered and Waymo's timestamped), and the same bytes
// as oxts packets with a fixed KITTI calibration.

#include <cstdint>
#include <string_view>

#include "mot3d/io/parse_error.hpp"
#include "mot3d/io/poses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)mot3d::io::parse_poses(text, "fuzz");
  } catch (const mot3d::io::ParseError&) {
  }
  try {
    (void)mot3d::io::parse_waymo_poses(text, "fuzz");
  } catch (const mot3d::io::ParseError&) {
  }
  static const mot3d::io::KittiCalib calib = [] {
    mot3d::io::KittiCalib c;
    Eigen::Matrix<double, 3, 4> velo_to_cam = Eigen::Matrix<double, 3, 4>::Zero();
    velo_to_cam(0, 1) = -1;
    velo_to_cam(1, 2) = -1;
    velo_to_cam(2, 0) = 1;
    c.Tr_velo_to_cam = velo_to_cam;
    Eigen::Matrix<double, 3, 4> imu_to_velo = Eigen::Matrix<double, 3, 4>::Zero();
    imu_to_velo.leftCols<3>().setIdentity();
    c.Tr_imu_to_velo = imu_to_velo;
    return c;
  }();
  try {
    (void)mot3d::io::parse_oxts_poses(text, "fuzz", calib, "calib");
  } catch (const mot3d::io::ParseError&) {
  }
  return 0;
}
