#include "mot3d/io/detections.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "mot3d/io/limits.hpp"
#include "text_reader.hpp"

namespace mot3d::io {

std::vector<FrameDetection> parse_ab3dmot_detections(std::string_view text,
                                                     const std::string& file_name,
                                                     const Dataset& dataset) {
  std::vector<FrameDetection> out;
  out.reserve(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1);  // no regrowth copies
  detail::LineScanner scan(file_name, text, ',');
  int prev_frame = -1;
  while (scan.next()) {
    scan.expect_fields(15);
    FrameDetection& fd = out.emplace_back();  // filled in place (a bad line throws, and `out` with it)
    fd.line = scan.line();
    const long long frame = scan.integer(0, "frame");
    if (frame < 0 || frame > kMaxFrame) scan.fail(fmt::format("frame must be in 0..{}, got {}", kMaxFrame, frame), 0);
    fd.frame = static_cast<int>(frame);
    if (fd.frame < prev_frame) {
      scan.fail(
          fmt::format("frames out of order: frame {} after frame {} (frames must not decrease)", fd.frame, prev_frame),
          0);
    }
    prev_frame = fd.frame;
    const long long type = scan.integer(1, "type");
    if (type < 0 || type > 1000 || dataset.find(static_cast<int>(type)) == nullptr) {
      std::string known;
      for (const ObjectClass& c : dataset.classes)
        known += fmt::format("{}{} {}", known.empty() ? "" : ", ", c.id, c.name);
      scan.fail(fmt::format("unknown class id {} for dataset {} (known: {})", type, dataset.name, known), 1);
    }
    Detection& d = fd.detection;
    d.class_id = static_cast<int>(type);
    for (int k = 0; k < 4; ++k) d.bbox_2d[k] = scan.number(2 + k, "2D box");
    d.score = scan.number(6, "score");
    d.box.h = scan.number(7, "h");
    d.box.w = scan.number(8, "w");
    d.box.l = scan.number(9, "l");
    d.box.x = scan.number(10, "x");
    d.box.y = scan.number(11, "y");
    d.box.z = scan.number(12, "z");
    d.box.yaw = scan.number(13, "rot_y");
    d.alpha = scan.number(14, "alpha");
    if (d.box.h <= 0.0) scan.fail(fmt::format("h must be positive, got {}", d.box.h), 7);
    if (d.box.w <= 0.0) scan.fail(fmt::format("w must be positive, got {}", d.box.w), 8);
    if (d.box.l <= 0.0) scan.fail(fmt::format("l must be positive, got {}", d.box.l), 9);
  }
  return out;
}

std::vector<FrameDetection> read_ab3dmot_detections(const std::string& path, const Dataset& dataset) {
  return parse_ab3dmot_detections(detail::read_file(path), path, dataset);
}

}  // namespace mot3d::io
