// Fuzz target: the nuScenes submission reader, both kinds (the first byte picks detection or tracking).

#include <cstdint>
#include <string_view>

#include "mot3d/io/nuscenes.hpp"
#include "mot3d/io/parse_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const auto kind =
      data[0] % 2 == 0 ? mot3d::io::NuscenesSubmissionKind::kDetection : mot3d::io::NuscenesSubmissionKind::kTracking;
  try {
    (void)mot3d::io::parse_nuscenes_submission(std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1),
                                               "fuzz", kind);
  } catch (const mot3d::io::ParseError&) {
  }
  return 0;
}
