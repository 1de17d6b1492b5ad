#pragma once
/// \file
/// KITTI seqmap files: which sequences, and which frames, form a split.

#include <string>
#include <string_view>
#include <vector>

namespace mot3d::io {

/// One sequence of a seqmap: `name empty first_frame last_frame_plus_one`.
struct SeqmapEntry {
  std::string name;
  int first_frame = 0;
  int last_frame_plus_one = 0;  ///< exclusive
};

/// Parses a seqmap (four space-separated fields a line). ParseError for a wrong field count, non-integer
/// frames, an empty or negative range, or a sequence listed twice.
[[nodiscard]] std::vector<SeqmapEntry> parse_seqmap(std::string_view text, const std::string& file_name);
[[nodiscard]] std::vector<SeqmapEntry> read_seqmap(const std::string& path);

}  // namespace mot3d::io
