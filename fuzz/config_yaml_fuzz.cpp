// Fuzz target: the YAML tracker config reader.

#include <cstdint>
#include <string_view>

#include "mot3d/io/config_yaml.hpp"
#include "mot3d/io/parse_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)mot3d::io::parse_tracker_config(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const mot3d::io::ParseError&) {
  }
  return 0;
}
