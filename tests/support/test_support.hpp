#pragma once
// Helpers shared by the tests: where the real data is, temporary folders, running the CLI.

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <gtest/gtest.h>

namespace mot3d::testing {

/// The shared data folder: $MOT3D_DATA, else ../shared/data beside the repository. Empty when absent.
std::optional<std::filesystem::path> data_dir();

/// True under CI=true: tests that need real data must then fail instead of skipping.
bool in_ci();

/// A fresh empty folder under the system temp folder, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& s) const { return path_ / s; }

 private:
  std::filesystem::path path_;
};

/// Writes a text file (creating folders).
void write_text(const std::filesystem::path& p, const std::string& text);
std::string read_text(const std::filesystem::path& p);

/// One AB3DMOT detection line: a 4 x 1.8 x 1.5 m box of KITTI class `type` (1 Pedestrian, 2 Car,
/// 3 Cyclist) at (x, 1.6, z) in frame `frame`, score 0.9, yaw 0.1.
std::string detection_line(int frame, int type, double x, double z);

/// The tables of a one-scene nuScenes dataset root with one car category and one lidar, keyed by table name
/// (`category`, `attribute`, `sensor`, `calibrated_sensor`, `ego_pose`, `sample_data`, `sample`, `scene`):
/// key frames p0, p1, ... half a second apart from t = 1 s, each with ego pose e<k> at the origin and lidar
/// sample_data d<k>, in scene n1 named `scene_name`. `instance` and `sample_annotation` are left to the
/// caller.
std::map<std::string, std::string> nuscenes_scene_tables(int key_frames, const std::string& scene_name);

/// Copies the tables of the shared data's synthetic nuScenes root (reference/nuscenes_devkit_synth) to
/// `root`/v1.0-trainval, for a test that changes them; returns the original root.
std::filesystem::path copy_synthetic_nuscenes_tables(const std::filesystem::path& data,
                                                     const std::filesystem::path& root);

/// Result of running a command: exit status and what it printed.
struct CommandResult {
  int status = -1;
  std::string out;  // stdout and stderr together
};
CommandResult run_command(const std::string& command_line);

}  // namespace mot3d::testing

/// Skips the test (or fails it under CI=true) when the shared data is not there; binds `dir`.
#define MOT3D_REQUIRE_DATA(dir)                                                                   \
  const auto dir##_opt = ::mot3d::testing::data_dir();                                            \
  if (!dir##_opt) {                                                                               \
    if (::mot3d::testing::in_ci()) FAIL() << "shared data missing (set MOT3D_DATA); CI needs it"; \
    GTEST_SKIP() << "shared data not found: set MOT3D_DATA to ../shared/data";                    \
  }                                                                                               \
  const std::filesystem::path dir = *dir##_opt
