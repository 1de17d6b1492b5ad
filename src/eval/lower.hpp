#pragma once
// ASCII lower-casing of KITTI type words (internal to eval).

#include <string>
#include <string_view>

namespace mot3d::eval::detail {

inline std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

}  // namespace mot3d::eval::detail
