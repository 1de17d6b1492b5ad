#pragma once
/// \file
/// Reader of AB3DMOT detection files.

#include <string>
#include <string_view>
#include <vector>

#include "mot3d/track/presets.hpp"
#include "mot3d/track/tracker.hpp"

namespace mot3d::io {

/// A detection and the frame it belongs to.
struct FrameDetection {
  int frame = 0;
  int line = 0;  ///< 1-based line of the file it was read from (0 when not read from a file)
  Detection detection;
};

/// Parses an AB3DMOT detection file: one detection a line, 15 comma-separated fields
/// `frame, type, x1, y1, x2, y2, score, h, w, l, x, y, z, rot_y, alpha` (KITTI camera frame; see
/// ../shared/data/README.md). `type` is the dataset's numeric class id.
///
/// Every line is checked; the first bad one throws ParseError with file, line and column: a wrong field
/// count, a non-number, NaN or infinity, a negative frame, an unknown class id, a size that is not
/// positive, or a frame smaller than the line before it (frames must be non-decreasing). Blank lines are
/// skipped; an empty file is valid and holds no detections.
[[nodiscard]] std::vector<FrameDetection> parse_ab3dmot_detections(std::string_view text,
                                                                   const std::string& file_name,
                                                                   const Dataset& dataset);

/// Reads and parses the file at `path` (ParseError when it cannot be read).
[[nodiscard]] std::vector<FrameDetection> read_ab3dmot_detections(const std::string& path, const Dataset& dataset);

}  // namespace mot3d::io
