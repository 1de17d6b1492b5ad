// Fuzz target: the AB3DMOT detection reader, then the tracker on whatever it accepted.

#include <cstdint>
#include <string_view>
#include <vector>

#include "mot3d/io/detections.hpp"
#include "mot3d/io/parse_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto dets = mot3d::io::parse_ab3dmot_detections(text, "fuzz", mot3d::kitti_dataset());
    mot3d::Tracker tracker;
    std::vector<mot3d::Detection> frame;
    for (std::size_t i = 0; i < dets.size() && i < 200; ++i) {
      frame.push_back(dets[i].detection);
      if (i + 1 == dets.size() || dets[i + 1].frame != dets[i].frame) {
        (void)tracker.update(frame);
        frame.clear();
      }
    }
  } catch (const mot3d::io::ParseError&) {
  }
  return 0;
}
