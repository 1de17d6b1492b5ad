#include "mot3d/io/poses.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <Eigen/Geometry>

#include "mot3d/io/atomic_file.hpp"
#include "text_reader.hpp"

namespace mot3d::io {
namespace {

static_assert(kRigidTolerance == 1e-3, "the messages below say 1e-3");

using Matrix34 = Eigen::Matrix<double, 3, 4>;

RigidTransform from_matrix(const Matrix34& m) {
  RigidTransform t;
  t.rotation = m.leftCols<3>();
  t.translation = m.col(3);
  return t;
}

}  // namespace

std::vector<RigidTransform> parse_poses(std::string_view text, const std::string& file_name) {
  std::vector<RigidTransform> out;
  detail::LineScanner scan(file_name, text, ' ');
  while (scan.next()) {
    scan.expect_fields(13);
    const long long frame = scan.integer(0, "frame");
    if (frame != static_cast<long long>(out.size())) {
      scan.fail(
          fmt::format("frame {} where frame {} was expected (one line a frame, from 0, in order)", frame, out.size()),
          0);
    }
    Matrix34 m;
    for (int k = 0; k < 12; ++k) m(k / 4, k % 4) = scan.number(static_cast<std::size_t>(k) + 1, "pose entry");
    const RigidTransform t = from_matrix(m);
    if (!is_rigid(t, kRigidTolerance)) {
      scan.fail("the rotation is not orthonormal with determinant 1 (to 1e-3)", 1);
    }
    out.push_back(orthonormalized(t));
  }
  if (out.empty()) throw ParseError(file_name, 0, 0, "no poses (the file is empty)");
  return out;
}

std::vector<RigidTransform> read_poses(const std::string& path) { return parse_poses(detail::read_file(path), path); }

void write_poses(const std::filesystem::path& path, const std::vector<RigidTransform>& world_from_camera) {
  fmt::memory_buffer out;
  for (std::size_t f = 0; f < world_from_camera.size(); ++f) {
    const RigidTransform& t = world_from_camera[f];
    fmt::format_to(std::back_inserter(out), "{}", f);
    for (int r = 0; r < 3; ++r) {
      fmt::format_to(std::back_inserter(out), " {} {} {} {}", t.rotation(r, 0) + 0.0, t.rotation(r, 1) + 0.0,
                     t.rotation(r, 2) + 0.0, t.translation(r) + 0.0);
    }
    out.push_back('\n');
  }
  write_file_atomic(path, fmt::to_string(out));
}

std::vector<RigidTransform> parse_oxts_poses(std::string_view text,
                                             const std::string& file_name,
                                             const KittiCalib& calib,
                                             const std::string& calib_file) {
  if (!calib.Tr_velo_to_cam || !calib.Tr_imu_to_velo) {
    throw ParseError(calib_file, 0, 0, "needs Tr_velo_to_cam and Tr_imu_to_velo to place the oxts poses");
  }
  constexpr double kEarthRadius = 6378137.0;  // metres, as KITTI's devkit
  constexpr double kDeg = std::numbers::pi / 180.0;
  // cam_from_imu = R0_rect * Tr_velo_to_cam * Tr_imu_to_velo (homogeneous).
  const auto homogeneous = [](const Matrix34& m) {
    Eigen::Matrix4d h = Eigen::Matrix4d::Identity();
    h.topRows<3>() = m;
    return h;
  };
  Eigen::Matrix4d r0 = Eigen::Matrix4d::Identity();
  r0.topLeftCorner<3, 3>() = calib.R0_rect;
  const Eigen::Matrix4d cam_from_imu = r0 * homogeneous(*calib.Tr_velo_to_cam) * homogeneous(*calib.Tr_imu_to_velo);
  const Eigen::Matrix4d imu_from_cam = cam_from_imu.inverse();
  std::vector<RigidTransform> out;
  detail::LineScanner scan(file_name, text, ' ');
  double scale = 0.0;
  Eigen::Matrix4d first_inverse = Eigen::Matrix4d::Identity();
  while (scan.next()) {
    scan.expect_fields(30);
    const double lat = scan.number(0, "latitude");
    const double lon = scan.number(1, "longitude");
    const double alt = scan.number(2, "altitude");
    const double roll = scan.number(3, "roll");
    const double pitch = scan.number(4, "pitch");
    const double yaw = scan.number(5, "yaw");
    for (std::size_t i = 6; i < 30; ++i) (void)scan.number(i, "oxts value");
    if (!(std::abs(lat) < 90.0)) scan.fail(fmt::format("latitude {} is outside (-90, 90)", lat), 0);
    if (out.empty()) scale = std::cos(lat * kDeg);
    Eigen::Matrix4d world_from_imu = Eigen::Matrix4d::Identity();
    world_from_imu(0, 3) = scale * lon * kDeg * kEarthRadius;
    world_from_imu(1, 3) = scale * kEarthRadius * std::log(std::tan((90.0 + lat) * kDeg / 2.0));
    world_from_imu(2, 3) = alt;
    world_from_imu.topLeftCorner<3, 3>() =
        (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    if (out.empty()) first_inverse = world_from_imu.inverse();
    // The world is the first frame's camera: cam0_from_imu0 * imu0_from_imu * imu_from_cam.
    const Eigen::Matrix4d world_from_cam = cam_from_imu * first_inverse * world_from_imu * imu_from_cam;
    const RigidTransform pose = from_matrix(world_from_cam.topRows<3>());
    if (!is_rigid(pose, kRigidTolerance)) {
      scan.fail(fmt::format("the pose from this packet and {} is not rigid (to 1e-3)", calib_file), 0);
    }
    out.push_back(orthonormalized(pose));
  }
  if (out.empty()) throw ParseError(file_name, 0, 0, "no oxts packets (the file is empty)");
  return out;
}

std::vector<RigidTransform> read_oxts_poses(const std::string& oxts_path, const std::string& calib_path) {
  return parse_oxts_poses(detail::read_file(oxts_path), oxts_path, read_kitti_calib(calib_path), calib_path);
}

}  // namespace mot3d::io
