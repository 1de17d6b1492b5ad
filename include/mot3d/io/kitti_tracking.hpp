#pragma once
/// \file
/// KITTI tracking files: ground-truth labels (17 fields) and tracking results (18, the last the score).

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "mot3d/geometry/box3d.hpp"
#include "mot3d/track/tracker.hpp"

namespace mot3d::io {

/// One object of one frame in a KITTI tracking file:
/// `frame track_id type truncated occluded alpha x1 y1 x2 y2 h w l x y z rot_y [score]`.
struct KittiObject {
  int frame = 0;
  std::int64_t track_id = -1;  ///< -1 for DontCare regions
  std::string type;            ///< Car, Van, Pedestrian, Person_sitting, Cyclist, DontCare, ...
  double truncated = 0.0;
  int occluded = 0;
  double alpha = -10.0;
  std::array<double, 4> bbox_2d{};  ///< x1, y1, x2, y2, pixels
  Box3D box;                        ///< h, w, l, x, y, z, rot_y of the file, in Box3D's fields
  std::optional<double> score;      ///< the 18th field of tracking results
  int line = 0;                     ///< 1-based line of the file it was read from (0 when not read)
};

/// Parses a KITTI tracking file (space separated, 17 or 18 fields a line). Throws ParseError for a wrong
/// field count, a non-number, a non-finite value or a negative frame. Sizes are not checked here:
/// DontCare rows carry -1 sizes by convention.
[[nodiscard]] std::vector<KittiObject> parse_kitti_tracking(std::string_view text, const std::string& file_name);
[[nodiscard]] std::vector<KittiObject> read_kitti_tracking(const std::string& path);

/// Appends one result row for `track` in `frame`, AB3DMOT's format (printf "%f" precision):
/// `frame id type 0 0 alpha x1 y1 x2 y2 h w l x y z rot_y score`, newline included, with alpha and the
/// image box of the track's last matched detection.
void append_kitti_result(
    fmt::memory_buffer& out, int frame, std::int64_t id, std::string_view type, const Track& track);
/// The same row from its parts: the box and score, and alpha and the image box.
void append_kitti_result(fmt::memory_buffer& out,
                         int frame,
                         std::int64_t id,
                         std::string_view type,
                         const Box3D& box,
                         double score,
                         double alpha,
                         const std::array<double, 4>& bbox_2d);

}  // namespace mot3d::io
