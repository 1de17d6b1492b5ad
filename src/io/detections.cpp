#include "mot3d/io/detections.hpp"

#include <algorithm>
#include <array>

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
  std::array<long long, 2> ints{};  // frame, type
  std::array<double, 13> values{};  // the 2D box, score, h, w, l, x, y, z, rot_y, alpha
  while (scan.next_line()) {
    // A well-formed line is read in one pass; any other is split and read field by field, whose errors
    // (in the same order as the checks below) name the field.
    const bool whole = scan.numbers(ints, values);
    if (!whole) {
      scan.split();
      scan.expect_fields(15);
    }
    const auto number = [&](std::size_t i, std::string_view what) {
      return whole ? values[i - 2] : scan.number(i, what);
    };
    FrameDetection& fd = out.emplace_back();  // filled in place (a bad line throws, and `out` with it)
    fd.line = scan.line();
    const long long frame = whole ? ints[0] : scan.integer(0, "frame");
    if (frame < 0 || frame > kMaxFrame) scan.fail(fmt::format("frame must be in 0..{}, got {}", kMaxFrame, frame), 0);
    fd.frame = static_cast<int>(frame);
    if (fd.frame < prev_frame) {
      scan.fail(
          fmt::format("frames out of order: frame {} after frame {} (frames must not decrease)", fd.frame, prev_frame),
          0);
    }
    prev_frame = fd.frame;
    const long long type = whole ? ints[1] : scan.integer(1, "type");
    if (type < 0 || type > 1000 || dataset.find(static_cast<int>(type)) == nullptr) {
      std::string known;
      for (const ObjectClass& c : dataset.classes)
        known += fmt::format("{}{} {}", known.empty() ? "" : ", ", c.id, c.name);
      scan.fail(fmt::format("unknown class id {} for dataset {} (known: {})", type, dataset.name, known), 1);
    }
    Detection& d = fd.detection;
    d.class_id = static_cast<int>(type);
    for (std::size_t k = 0; k < 4; ++k) d.bbox_2d[k] = number(2 + k, "2D box");
    d.score = number(6, "score");
    d.box.h = number(7, "h");
    d.box.w = number(8, "w");
    d.box.l = number(9, "l");
    d.box.x = number(10, "x");
    d.box.y = number(11, "y");
    d.box.z = number(12, "z");
    d.box.yaw = number(13, "rot_y");
    d.alpha = number(14, "alpha");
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
