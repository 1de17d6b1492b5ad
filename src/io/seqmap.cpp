#include "mot3d/io/seqmap.hpp"

#include <set>

#include <fmt/format.h>

#include "mot3d/io/limits.hpp"
#include "text_reader.hpp"

namespace mot3d::io {

std::vector<SeqmapEntry> parse_seqmap(std::string_view text, const std::string& file_name) {
  std::vector<SeqmapEntry> out;
  std::set<std::string, std::less<>> seen;
  detail::LineScanner scan(file_name, text, ' ');
  while (scan.next()) {
    scan.expect_fields(4);
    SeqmapEntry e;
    e.name = std::string(scan.text(0));
    const long long first = scan.integer(2, "first frame");
    const long long last = scan.integer(3, "last frame + 1");
    if (first < 0 || last <= first) scan.fail(fmt::format("frame range {}..{} is empty or negative", first, last), 2);
    if (last > kMaxFrame + 1LL) {
      scan.fail(fmt::format("frame range {}..{} goes past frame {}, the largest mot3d reads", first, last, kMaxFrame),
                3);
    }
    if (!seen.insert(e.name).second) scan.fail(fmt::format("sequence {} is listed twice", e.name), 0);
    e.first_frame = static_cast<int>(first);
    e.last_frame_plus_one = static_cast<int>(last);
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<SeqmapEntry> read_seqmap(const std::string& path) { return parse_seqmap(detail::read_file(path), path); }

}  // namespace mot3d::io
