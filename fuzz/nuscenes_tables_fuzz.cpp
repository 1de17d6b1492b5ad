// Fuzz target: the nuScenes table reader. A small valid dataset root is held in memory; the first byte
// of the input picks one of its tables and the rest replaces that table's text.

#include <array>
#include <cstdint>
#include <string>
#include <unordered_map>

#include "mot3d/io/nuscenes.hpp"
#include "mot3d/io/parse_error.hpp"

namespace {

const std::unordered_map<std::string, std::string>& mini_root() {
  static const std::unordered_map<std::string, std::string> tables{
      {"category", R"([{"token": "c1", "name": "vehicle.car"}])"},
      {"attribute", R"([{"token": "a1", "name": "vehicle.moving"}])"},
      {"sensor", R"([{"token": "s1", "channel": "LIDAR_TOP"}])"},
      {"calibrated_sensor", R"([{"token": "k1", "sensor_token": "s1"}])"},
      {"instance", R"([{"token": "i1", "category_token": "c1"}])"},
      {"ego_pose", R"([{"token": "e1", "translation": [1, 2, 0], "rotation": [1, 0, 0, 0]},
                       {"token": "e2", "translation": [2, 2, 0], "rotation": [1, 0, 0, 0]}])"},
      {"sample_data",
       R"([{"token": "d1", "sample_token": "p1", "ego_pose_token": "e1", "calibrated_sensor_token": "k1", "is_key_frame": true},
           {"token": "d2", "sample_token": "p2", "ego_pose_token": "e2", "calibrated_sensor_token": "k1", "is_key_frame": true}])"},
      {"sample", R"([{"token": "p1", "timestamp": 1000000, "scene_token": "n1", "next": "p2"},
                     {"token": "p2", "timestamp": 1500000, "scene_token": "n1", "next": ""}])"},
      {"scene", R"([{"token": "n1", "name": "scene-0103", "nbr_samples": 2, "first_sample_token": "p1"}])"},
      {"sample_annotation",
       R"([{"token": "x1", "sample_token": "p1", "instance_token": "i1", "attribute_tokens": ["a1"],
            "translation": [4, 6, 0.8], "size": [1.8, 4.4, 1.5], "rotation": [1, 0, 0, 0],
            "num_lidar_pts": 3, "num_radar_pts": 0}])"}};
  return tables;
}

constexpr std::array<const char*, 10> kTables{"category", "attribute",        "sensor",      "calibrated_sensor",
                                              "instance", "ego_pose",         "sample_data", "sample",
                                              "scene",    "sample_annotation"};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  auto tables = mini_root();
  tables[kTables[data[0] % kTables.size()]] = std::string(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    (void)mot3d::io::parse_nuscenes_dataset(tables, "v1.0-mini");
  } catch (const mot3d::io::ParseError&) {
  }
  return 0;
}
