#pragma once
/// \file
/// The Waymo Open Dataset's formats: `waymo.open_dataset.Objects` files (ground truth and predictions, as
/// the official metrics read them) and TFRecord files of `Frame`s (the released dataset), read and written
/// without TensorFlow. The protobuf messages stay inside the library: callers see plain structs.
///
/// Binary files have no lines: a ParseError from these readers has line and column 0 and names the byte
/// offset, the record or the box in its message.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mot3d/geometry/rigid_transform.hpp"

namespace mot3d::io {

/// Label.Type.
enum class WaymoType : int { kUnknown = 0, kVehicle = 1, kPedestrian = 2, kSign = 3, kCyclist = 4 };

/// "TYPE_VEHICLE", ... as the official tool prints them.
[[nodiscard]] std::string_view waymo_type_name(WaymoType type) noexcept;

/// One box of an Objects file or of a frame's laser labels, in the vehicle frame of its frame (x forward,
/// y left, z up; metres, radians).
struct WaymoObject {
  std::string context_name;           ///< the sequence (a "context")
  std::int64_t timestamp_micros = 0;  ///< the frame
  double center_x = 0.0, center_y = 0.0, center_z = 0.0;
  double length = 0.0;  ///< along the heading
  double width = 0.0;
  double height = 0.0;
  double heading = 0.0;                        ///< about +z, from +x
  std::optional<std::array<double, 2>> speed;  ///< Label.metadata's speed_x, speed_y when given
  WaymoType type = WaymoType::kUnknown;
  std::string id;      ///< the object's identity (ground truth) or track ID (predictions)
  float score = 1.0f;  ///< the proto's default, 1.0, when unset
  bool overlap_with_nlz = false;
  int detection_difficulty = 0;  ///< 0 unset, 1 LEVEL_1, 2 LEVEL_2
  int tracking_difficulty = 0;   ///< likewise; the tracking metrics read this one
  int num_lidar_points = 0;
};

/// A Waymo box (vehicle frame, geometric centre, heading about +z) in mot3d's convention (Box3D: the axes
/// of KITTI's camera frame, the bottom centre, yaw about +y down): x forward stays x, y left becomes z, z up
/// becomes -y, the heading changes sign. The same rectangle and vertical extent, so the same overlaps.
[[nodiscard]] Box3D box_from_waymo(double center_x,
                                   double center_y,
                                   double center_z,
                                   double length,
                                   double width,
                                   double height,
                                   double heading) noexcept;
[[nodiscard]] inline Box3D box_from_waymo(const WaymoObject& o) noexcept {
  return box_from_waymo(o.center_x, o.center_y, o.center_z, o.length, o.width, o.height, o.heading);
}
/// The inverse: sets o's centre, size and heading from a Box3D.
void set_waymo_box(WaymoObject& o, const Box3D& box) noexcept;
/// That change of axes as a rotation: p_mot3d = waymo_axes() * p_vehicle (so a pose world_from_vehicle
/// becomes world_from_sensor = world_from_vehicle * waymo_axes().transpose()).
[[nodiscard]] const Eigen::Matrix3d& waymo_axes() noexcept;

/// Reads a file holding one serialized `Objects` (no framing). ParseError naming the file when it is not
/// one (truncated or corrupt), or when a box is not a box: a non-finite number, a size that is not
/// positive, a type outside Label.Type, a difficulty level outside 0-2, a missing context name.
[[nodiscard]] std::vector<WaymoObject> read_waymo_objects(const std::filesystem::path& path);
/// The same from bytes in memory, named `name` in messages.
[[nodiscard]] std::vector<WaymoObject> parse_waymo_objects(std::string_view bytes, const std::string& name);
/// Calls fn(box, index) for each box of an `Objects` file, checked as read_waymo_objects checks them, without
/// holding the file or its boxes: the file is read in pieces of a few MB (a validation set's ground truth
/// is over 200 MB). Boxes before a bad one have been passed to fn when the ParseError comes.
void for_each_waymo_object(const std::filesystem::path& path,
                           const std::function<void(WaymoObject&& box, std::size_t index)>& fn);
/// The same over bytes in memory, named `name` in messages.
void for_each_waymo_object(std::string_view bytes,
                           const std::string& name,
                           const std::function<void(WaymoObject&& box, std::size_t index)>& fn);

/// Appends one box to serialized `Objects` bytes (a repeated field's element is its own record): boxes
/// appended one by one make the same bytes as serialize_waymo_objects of them all, so a large file can be
/// written without holding its boxes. std::invalid_argument as serialize_waymo_objects.
void append_waymo_object(std::string& objects, const WaymoObject& object);
/// One serialized `Objects` of these boxes (a score of exactly 1.0 is written, not left unset).
/// std::invalid_argument for a type or difficulty level outside the proto's enums.
[[nodiscard]] std::string serialize_waymo_objects(std::span<const WaymoObject> objects);
/// Writes it to `path` atomically (a temporary file renamed into place).
void write_waymo_objects(const std::filesystem::path& path, std::span<const WaymoObject> objects);

// ---- TFRecord ------------------------------------------------------------------------------------------

/// TFRecord's checksum: CRC-32C (Castagnoli), rotated right by 15 bits plus 0xa282ead8.
[[nodiscard]] std::uint32_t tfrecord_masked_crc(std::string_view bytes) noexcept;

/// Appends one record: its length (8 bytes, little-endian), the length's masked CRC, the bytes, their
/// masked CRC.
void append_tfrecord(std::string& out, std::string_view record);

/// Calls fn(record, index) for each record of a TFRecord file, streamed (one record in memory at a time).
/// ParseError naming the file, the record and its byte offset for a truncated record or a checksum that
/// does not match.
void for_each_tfrecord(const std::filesystem::path& path,
                       const std::function<void(std::string_view record, std::size_t index)>& fn);

// ---- Frames ---------------------------------------------------------------------------------------------

/// What mot3d reads of a `Frame`: its context, time, pose (world from vehicle, row-major 4x4) and laser
/// labels (as WaymoObjects of that context and time, no score). Everything else in the record (images,
/// range images, calibrations) is skipped without being copied.
struct WaymoFrame {
  std::string context_name;
  std::int64_t timestamp_micros = 0;
  std::optional<std::array<double, 16>> pose;
  std::vector<WaymoObject> laser_labels;
};

/// Parses one Frame record. ParseError naming `name` and `index` when it is not one, or its labels are not
/// boxes (as read_waymo_objects says).
[[nodiscard]] WaymoFrame parse_waymo_frame(std::string_view record, const std::string& name, std::size_t index);
/// A Frame record holding these fields only.
[[nodiscard]] std::string serialize_waymo_frame(const WaymoFrame& frame);

}  // namespace mot3d::io
