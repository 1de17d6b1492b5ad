#include "mot3d/io/kitti_tracking.hpp"

#include "fixed_format.hpp"

#include <charconv>
#include <iterator>
#include <system_error>

#include <fmt/compile.h>

#include "mot3d/io/limits.hpp"
#include "text_reader.hpp"

namespace mot3d::io {

std::vector<KittiObject> parse_kitti_tracking(std::string_view text, const std::string& file_name) {
  std::vector<KittiObject> out;
  detail::LineScanner scan(file_name, text, ' ');
  while (scan.next()) {
    const std::size_t n = scan.fields().size();
    if (n != 17 && n != 18) scan.fail(fmt::format("expected 17 or 18 fields, got {}", n));
    KittiObject o;
    o.line = scan.line();
    const long long frame = scan.integer(0, "frame");
    if (frame < 0 || frame > kMaxFrame) scan.fail(fmt::format("frame must be in 0..{}, got {}", kMaxFrame, frame), 0);
    o.frame = static_cast<int>(frame);
    o.track_id = scan.integer(1, "track id");
    o.type = std::string(scan.text(2));
    o.truncated = scan.number(3, "truncated");
    o.occluded = static_cast<int>(scan.integer(4, "occluded"));
    o.alpha = scan.number(5, "alpha");
    for (int k = 0; k < 4; ++k) o.bbox_2d[k] = scan.number(6 + k, "2D box");
    o.box.h = scan.number(10, "h");
    o.box.w = scan.number(11, "w");
    o.box.l = scan.number(12, "l");
    o.box.x = scan.number(13, "x");
    o.box.y = scan.number(14, "y");
    o.box.z = scan.number(15, "z");
    o.box.yaw = scan.number(16, "rot_y");
    if (n == 18) o.score = scan.number(17, "score");
    out.push_back(std::move(o));
  }
  return out;
}

std::vector<KittiObject> read_kitti_tracking(const std::string& path) {
  return parse_kitti_tracking(detail::read_file(path), path);
}

void append_kitti_result(
    fmt::memory_buffer& out, int frame, std::int64_t id, std::string_view type, const Track& track) {
  append_kitti_result(out, frame, id, type, track.box, track.score, track.detection.alpha, track.detection.bbox_2d);
}

void append_kitti_result(fmt::memory_buffer& out,
                         int frame,
                         std::int64_t id,
                         std::string_view type,
                         const Box3D& b,
                         double score,
                         double alpha,
                         const std::array<double, 4>& bbox_2d) {
  fmt::format_to(std::back_inserter(out), FMT_COMPILE("{} {} {} 0 0"), frame, id, type);
  // The numbers are written straight into the buffer, sized first for the longest they can be.
  const double values[] = {alpha, bbox_2d[0], bbox_2d[1], bbox_2d[2], bbox_2d[3], b.h,  b.w,
                           b.l,   b.x,        b.y,        b.z,        b.yaw,      score};
  const std::size_t start = out.size();
  out.resize(start + std::size(values) * (1 + detail::kMaxFixed6) + 1);
  char* const begin = out.data() + start;
  char* p = begin;
  for (const double v : values) {
    *p++ = ' ';
    p = detail::write_fixed6(p, v);
  }
  *p++ = '\n';
  out.resize(start + static_cast<std::size_t>(p - begin));
}

}  // namespace mot3d::io
