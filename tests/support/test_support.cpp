#include "test_support.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include <sys/wait.h>

#include <fmt/format.h>

namespace mot3d::testing {
namespace fs = std::filesystem;

std::optional<fs::path> data_dir() {
  const char* env = std::getenv("MOT3D_DATA");
  fs::path p = (env != nullptr && *env != '\0') ? fs::path(env) : fs::path(MOT3D_DEFAULT_DATA_DIR);
  std::error_code ec;
  if (fs::is_directory(p / "kitti", ec)) return fs::canonical(p, ec);
  return std::nullopt;
}

bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

TempDir::TempDir() {
  std::random_device rd;
  path_ = fs::temp_directory_path() / ("mot3d-test-" + std::to_string(rd()) + std::to_string(rd()));
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void write_text(const fs::path& p, const std::string& text) {
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out << text;
}

std::string detection_line(int frame, int type, double x, double z) {
  return fmt::format("{},{},100,100,200,200,0.9,1.5,1.8,4.0,{},1.6,{},0.1,0.1\n", frame, type, x, z);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path copy_synthetic_nuscenes_tables(const fs::path& data, const fs::path& root) {
  const fs::path synth = data / "reference/nuscenes_devkit_synth";
  fs::create_directories(root);
  fs::copy(synth / "v1.0-trainval", root / "v1.0-trainval");
  return synth;
}

CommandResult run_command(const std::string& command_line) {
  CommandResult r;
  const std::string cmd = command_line + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::map<std::string, std::string> nuscenes_scene_tables(int key_frames, const std::string& scene_name) {
  std::map<std::string, std::string> t;
  t["category"] = R"([{"token": "c1", "name": "vehicle.car"}])";
  t["attribute"] = "[]";
  t["sensor"] = R"([{"token": "s1", "channel": "LIDAR_TOP"}])";
  t["calibrated_sensor"] = R"([{"token": "k1", "sensor_token": "s1"}])";
  std::string poses = "[", data = "[", samples = "[";
  for (int k = 0; k < key_frames; ++k) {
    const char* sep = k == 0 ? "" : ", ";
    poses += fmt::format(R"({}{{"token": "e{}", "translation": [0, 0, 0], "rotation": [1, 0, 0, 0]}})", sep, k);
    data += fmt::format(
        R"({}{{"token": "d{}", "sample_token": "p{}", "ego_pose_token": "e{}", "calibrated_sensor_token": "k1", "is_key_frame": true}})",
        sep, k, k, k);
    samples += fmt::format(R"({}{{"token": "p{}", "timestamp": {}, "scene_token": "n1", "next": "{}"}})", sep, k,
                           1000000 + 500000 * k, k + 1 < key_frames ? fmt::format("p{}", k + 1) : "");
  }
  t["ego_pose"] = poses + "]";
  t["sample_data"] = data + "]";
  t["sample"] = samples + "]";
  t["scene"] = fmt::format(R"([{{"token": "n1", "name": "{}", "nbr_samples": {}, "first_sample_token": "p0"}}])",
                           scene_name, key_frames);
  return t;
}

}  // namespace mot3d::testing
