// Fuzz target: the Waymo Objects reader (ground truth and predictions).

#include <cstdint>
#include <string_view>

#include "mot3d/io/parse_error.hpp"
#include "mot3d/io/waymo.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    (void)mot3d::io::parse_waymo_objects(bytes, "fuzz");
  } catch (const mot3d::io::ParseError&) {
  }
  return 0;
}
