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

constexpr double kEarthRadius = 6378137.0;  // metres, as KITTI's devkit

/// What the poses use of an oxts packet, and its line for errors.
struct OxtsPacket {
  double lat, lon, alt, roll, pitch, yaw;
  int line;
};

/// Every packet of an oxts file: 30 numbers a line, the latitude in (-90, 90); ParseError otherwise, or
/// for an empty file.
std::vector<OxtsPacket> parse_oxts_packets(std::string_view text, const std::string& file_name) {
  std::vector<OxtsPacket> out;
  detail::LineScanner scan(file_name, text, ' ');
  while (scan.next()) {
    scan.expect_fields(30);
    OxtsPacket p{scan.number(0, "latitude"),
                 scan.number(1, "longitude"),
                 scan.number(2, "altitude"),
                 scan.number(3, "roll"),
                 scan.number(4, "pitch"),
                 scan.number(5, "yaw"),
                 scan.line()};
    for (std::size_t i = 6; i < 30; ++i) (void)scan.number(i, "oxts value");
    if (!(std::abs(p.lat) < 90.0)) scan.fail(fmt::format("latitude {} is outside (-90, 90)", p.lat), 0);
    out.push_back(p);
  }
  if (out.empty()) throw ParseError(file_name, 0, 0, "no oxts packets (the file is empty)");
  return out;
}

void require_imu_calib(const KittiCalib& calib, const std::string& calib_file) {
  if (!calib.Tr_velo_to_cam || !calib.Tr_imu_to_velo) {
    throw ParseError(calib_file, 0, 0, "needs Tr_velo_to_cam and Tr_imu_to_velo to place the oxts poses");
  }
}

}  // namespace

namespace {

/// Fields 1..12 of a pose line: the 3x4 matrix row by row, which must be rigid (to 1e-3), made exactly so.
RigidTransform pose_of_line(const detail::LineScanner& scan) {
  Matrix34 m;
  for (int k = 0; k < 12; ++k) m(k / 4, k % 4) = scan.number(static_cast<std::size_t>(k) + 1, "pose entry");
  const RigidTransform t = from_matrix(m);
  if (!is_rigid(t, kRigidTolerance)) scan.fail("the rotation is not orthonormal with determinant 1 (to 1e-3)", 1);
  return orthonormalized(t);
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
    out.push_back(pose_of_line(scan));
  }
  if (out.empty()) throw ParseError(file_name, 0, 0, "no poses (the file is empty)");
  return out;
}

std::vector<RigidTransform> read_poses(const std::string& path) { return parse_poses(detail::read_file(path), path); }

std::vector<TimedPose> parse_waymo_poses(std::string_view text, const std::string& file_name) {
  std::vector<TimedPose> out;
  detail::LineScanner scan(file_name, text, ' ');
  while (scan.next()) {
    scan.expect_fields(13);
    const long long t = scan.integer(0, "timestamp");
    if (!out.empty() && t <= out.back().timestamp_micros) {
      scan.fail(fmt::format("timestamp {} is not after the line before's, {} (one line a frame, in time order)", t,
                            out.back().timestamp_micros),
                0);
    }
    out.push_back({static_cast<std::int64_t>(t), pose_of_line(scan)});
  }
  if (out.empty()) throw ParseError(file_name, 0, 0, "no poses (the file is empty)");
  return out;
}

std::vector<TimedPose> read_waymo_poses(const std::string& path) {
  return parse_waymo_poses(detail::read_file(path), path);
}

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
  require_imu_calib(calib, calib_file);
  const std::vector<OxtsPacket> packets = parse_oxts_packets(text, file_name);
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
  const double scale = std::cos(packets.front().lat * kDeg);
  std::vector<RigidTransform> out;
  out.reserve(packets.size());
  Eigen::Matrix4d first_inverse = Eigen::Matrix4d::Identity();
  for (const OxtsPacket& p : packets) {
    Eigen::Matrix4d world_from_imu = Eigen::Matrix4d::Identity();
    world_from_imu(0, 3) = scale * p.lon * kDeg * kEarthRadius;
    world_from_imu(1, 3) = scale * kEarthRadius * std::log(std::tan((90.0 + p.lat) * kDeg / 2.0));
    world_from_imu(2, 3) = p.alt;
    world_from_imu.topLeftCorner<3, 3>() =
        (Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(p.roll, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    if (out.empty()) first_inverse = world_from_imu.inverse();
    // The world is the first frame's camera: cam0_from_imu0 * imu0_from_imu * imu_from_cam.
    const Eigen::Matrix4d world_from_cam = cam_from_imu * first_inverse * world_from_imu * imu_from_cam;
    const RigidTransform pose = from_matrix(world_from_cam.topRows<3>());
    if (!is_rigid(pose, kRigidTolerance)) {
      throw ParseError(file_name, p.line, 1,
                       fmt::format("the pose from this packet and {} is not rigid (to 1e-3)", calib_file));
    }
    out.push_back(orthonormalized(pose));
  }
  return out;
}

std::vector<RigidTransform> read_oxts_poses(const std::string& oxts_path, const std::string& calib_path) {
  return parse_oxts_poses(detail::read_file(oxts_path), oxts_path, read_kitti_calib(calib_path), calib_path);
}

}  // namespace mot3d::io

namespace mot3d::io {
namespace {

// The rotations of AB3DMOT's kitti_oxts.py (rotx, roty, rotz), entry by entry.
Eigen::Matrix3d rot_x(double t) {
  const double c = std::cos(t), s = std::sin(t);
  return (Eigen::Matrix3d() << 1, 0, 0, 0, c, -s, 0, s, c).finished();
}
Eigen::Matrix3d rot_y(double t) {
  const double c = std::cos(t), s = std::sin(t);
  return (Eigen::Matrix3d() << c, 0, s, 0, 1, 0, -s, 0, c).finished();
}
Eigen::Matrix3d rot_z(double t) {
  const double c = std::cos(t), s = std::sin(t);
  return (Eigen::Matrix3d() << c, -s, 0, s, c, 0, 0, 0, 1).finished();
}

/// The inverse of a 3x4 [R|t] as kitti_calib.py's inverse_rigid_trans takes it: [R^T | -R^T t], exact
/// only for an orthonormal R (KITTI's are so to 1e-7, which shows in the sixth decimal of a far box).
Matrix34 transpose_inverse(const Matrix34& m) {
  Matrix34 out;
  out.leftCols<3>() = m.leftCols<3>().transpose();
  out.col(3) = -(m.leftCols<3>().transpose() * m.col(3));
  return out;
}

}  // namespace

std::vector<AffineTransform> parse_ab3dmot_2022_centre_motion(std::string_view text,
                                                              const std::string& file_name,
                                                              const KittiCalib& calib,
                                                              const std::string& calib_file) {
  require_imu_calib(calib, calib_file);
  const std::vector<OxtsPacket> packets = parse_oxts_packets(text, file_name);
  // kitti_oxts.py _poses_from_oxts: world_from_imu with the position relative to the first packet's and
  // the rotation absolute (east-north-up), in its order of operations.
  const double scale = std::cos(packets.front().lat * std::numbers::pi / 180.0);
  std::vector<Eigen::Matrix4d> world_from_imu;
  world_from_imu.reserve(packets.size());
  Eigen::Vector3d t0 = Eigen::Vector3d::Zero();
  for (const OxtsPacket& p : packets) {
    const Eigen::Vector3d t(scale * p.lon * std::numbers::pi * kEarthRadius / 180.0,
                            scale * kEarthRadius * std::log(std::tan((90.0 + p.lat) * std::numbers::pi / 360.0)),
                            p.alt);
    if (world_from_imu.empty()) t0 = t;
    Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
    pose.topLeftCorner<3, 3>() = rot_z(p.yaw) * (rot_y(p.pitch) * rot_x(p.roll));
    pose.topRightCorner<3, 1>() = t - t0;
    world_from_imu.push_back(pose);
  }
  // kitti_calib.py: rect -> ref (R0_rect inverted) -> velo (C2V) -> imu (V2I), and back with the
  // matrices as given (I2V, V2C, R0_rect).
  const Eigen::Matrix3d& r0 = calib.R0_rect;
  const Eigen::Matrix3d r0_inverse = r0.inverse();
  const Matrix34& v2c = *calib.Tr_velo_to_cam;
  const Matrix34& i2v = *calib.Tr_imu_to_velo;
  const Matrix34 c2v = transpose_inverse(v2c);
  const Matrix34 v2i = transpose_inverse(i2v);
  const Eigen::Matrix3d imu_from_rect = v2i.leftCols<3>() * c2v.leftCols<3>() * r0_inverse;
  const Eigen::Vector3d imu_from_rect_t = v2i.leftCols<3>() * c2v.col(3) + v2i.col(3);
  const Eigen::Matrix3d rect_from_imu = r0 * v2c.leftCols<3>() * i2v.leftCols<3>();
  const Eigen::Vector3d rect_from_imu_t = r0 * (v2c.leftCols<3>() * i2v.col(3) + v2c.col(3));

  std::vector<AffineTransform> out(packets.size());
  for (std::size_t f = 1; f < packets.size(); ++f) {
    // get_ego_traj(frame f, inverse, only_fut): the previous position in the current IMU frame, and the
    // rotation R_{f-1} R_f^-1, world axes: not the rigid R_f^T R_{f-1}.
    const Eigen::Matrix4d imu_from_world = world_from_imu[f].inverse();
    const Eigen::Vector3d b = (imu_from_world * world_from_imu[f - 1].col(3)).head<3>();
    const Eigen::Matrix3d a =
        world_from_imu[f - 1].topLeftCorner<3, 3>() * world_from_imu[f].topLeftCorner<3, 3>().inverse();
    // egomotion_compensation_ID: rect -> imu, q' = a q + b, imu -> rect.
    out[f].linear = rect_from_imu * a * imu_from_rect;
    out[f].translation = rect_from_imu * (a * imu_from_rect_t + b) + rect_from_imu_t;
    if (!out[f].linear.allFinite() || !out[f].translation.allFinite()) {
      throw ParseError(file_name, packets[f].line, 1, "this packet gives a non-finite ego motion");
    }
  }
  return out;
}

std::vector<AffineTransform> read_ab3dmot_2022_centre_motion(const std::string& oxts_path,
                                                             const std::string& calib_path) {
  return parse_ab3dmot_2022_centre_motion(detail::read_file(oxts_path), oxts_path, read_kitti_calib(calib_path),
                                          calib_path);
}

}  // namespace mot3d::io
