// Fuzz target: the KITTI calibration reader (both key spellings, the rotation checks).

#include <cstdint>
#include <string_view>

#include "mot3d/io/kitti_calib.hpp"
#include "mot3d/io/parse_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)mot3d::io::parse_kitti_calib(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const mot3d::io::ParseError&) {
  }
  return 0;
}
