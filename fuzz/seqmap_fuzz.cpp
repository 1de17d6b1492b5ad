// Fuzz target: the seqmap reader.

#include <cstdint>
#include <string_view>

#include "mot3d/io/parse_error.hpp"
#include "mot3d/io/seqmap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)mot3d::io::parse_seqmap(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz");
  } catch (const mot3d::io::ParseError&) {
  }
  return 0;
}
