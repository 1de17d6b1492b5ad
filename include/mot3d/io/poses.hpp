#pragma once
/// \file
/// Ego poses of a sequence: the generic pose file (KITTI odometry's layout) and KITTI's oxts packets.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mot3d/geometry/rigid_transform.hpp"
#include "mot3d/io/kitti_calib.hpp"

namespace mot3d::io {

/// A pose file: one line a frame, `frame r11 r12 r13 t1 r21 r22 r23 t2 r31 r32 r33 t3`, the frame number
/// then the 3x4 world_from_camera matrix row by row in the KITTI rectified camera frame (as KITTI odometry
/// writes its poses, with the frame number first), space separated. Frames run 0, 1, 2, ... without gaps;
/// the world frame is any fixed frame (only the motion between frames is used). Returns the poses indexed
/// by frame. ParseError naming file, line and column for a wrong field count, a non-number, a frame out
/// of order, a rotation that is not orthonormal with determinant 1 (to 1e-3), or an empty file.
[[nodiscard]] std::vector<RigidTransform> parse_poses(std::string_view text, const std::string& file_name);
[[nodiscard]] std::vector<RigidTransform> read_poses(const std::string& path);

/// Writes a pose file (the format above), atomically; numbers in shortest round-trip form.
void write_poses(const std::filesystem::path& path, const std::vector<RigidTransform>& world_from_camera);

/// One frame's pose in a Waymo pose file.
struct TimedPose {
  std::int64_t timestamp_micros = 0;
  RigidTransform world_from_vehicle;  ///< the Waymo vehicle frame (x forward, y left, z up)
};

/// A Waymo pose file (`mot3d convert --format waymo --poses` and `mot3d simulate --format waymo` write one a
/// context, `<context_name>.txt`): one line a frame, `timestamp_micros r11 r12 r13 t1 r21 r22 r23 t2 r31
/// r32 r33 t3`, the frame's time then its 3x4 world_from_vehicle matrix row by row. ParseError naming file,
/// line and column for a wrong field count, a non-number, a time not after the line before's (frames out of
/// order or twice), a rotation that is not orthonormal with determinant 1 (to 1e-3), or an empty file.
[[nodiscard]] std::vector<TimedPose> parse_waymo_poses(std::string_view text, const std::string& file_name);
[[nodiscard]] std::vector<TimedPose> read_waymo_poses(const std::string& path);

/// KITTI oxts files (`oxts/<seq>.txt`, one GPS/IMU packet a line and a frame, 30 numbers: lat, lon, alt,
/// roll, pitch, yaw, ...) as camera poses, the way KITTI's devkit turns packets into poses
/// (convertOxtsToPose): a Mercator projection scaled at the first packet's latitude for the position, the
/// altitude, R = Rz(yaw) Ry(pitch) Rx(roll), all relative to the first packet's pose; then carried from
/// the IMU to the rectified camera with the calibration, cam_from_imu = R0_rect * Tr_velo_to_cam *
/// Tr_imu_to_velo, the world being the first frame's camera (its pose the identity). ParseError for a line without 30
/// numbers, a latitude outside (-90, 90), an empty file, or a calibration without Tr_velo_to_cam or Tr_imu_to_velo
/// (named by `calib_file`).
[[nodiscard]] std::vector<RigidTransform> parse_oxts_poses(std::string_view text,
                                                           const std::string& file_name,
                                                           const KittiCalib& calib,
                                                           const std::string& calib_file);
[[nodiscard]] std::vector<RigidTransform> read_oxts_poses(const std::string& oxts_path, const std::string& calib_path);

/// AB3DMOT 2022's ego compensation from the same oxts and calibration, quirks included (for
/// FrameContext::centre_motion, `--compat ab3dmot-2022`): entry f moves a point of frame f-1's rectified
/// camera coordinates the way the release moves a track's centre into frame f (entry 0, for a frame with
/// no previous one, is the identity). kitti_oxts.py takes the IMU poses with absolute east-north-up
/// rotations R_f and composes the rotation as R_{f-1} R_f^-1 in world axes, which the rigid change of frame
/// would take as R_f^-1 R_{f-1}; the translation R_f^-1 (t_{f-1} - t_f) is the rigid one. Points pass from
/// the rectified camera to the IMU through inverse_rigid_trans (the transposed rotation) of Tr_velo_to_cam
/// and Tr_imu_to_velo and the inverse of R0_rect, and back through the matrices as given. The same errors
/// as parse_oxts_poses.
[[nodiscard]] std::vector<AffineTransform> parse_ab3dmot_2022_centre_motion(std::string_view text,
                                                                            const std::string& file_name,
                                                                            const KittiCalib& calib,
                                                                            const std::string& calib_file);
[[nodiscard]] std::vector<AffineTransform> read_ab3dmot_2022_centre_motion(const std::string& oxts_path,
                                                                           const std::string& calib_path);

}  // namespace mot3d::io
