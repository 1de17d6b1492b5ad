// mot3d simulate / eval --format waymo through the CLI: the official tool's printout on simulated scenes of
// every option (stored in tests/data/waymo_official), the table and JSON, and bad input.

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include "mot3d/io/waymo.hpp"
#include "test_support.hpp"

namespace mot3d {
namespace {

namespace fs = std::filesystem;
using testing::read_text;
using testing::run_command;
using testing::TempDir;

const std::string kCli = MOT3D_CLI_PATH;
const fs::path kFixtures = MOT3D_TEST_FIXTURES;

std::string eval_cmd(const fs::path& dir, const std::string& extra = "") {
  return fmt::format("{} eval --format waymo --gt {} --results {} {}", kCli, (dir / "gt.bin").string(),
                     (dir / "pred.bin").string(), extra);
}

TEST(WaymoCli, SimulatedScenesPrintTheOfficialToolsLines) {
  std::ifstream scenes(kFixtures / "waymo_official" / "scenes.txt");
  std::string line;
  int n = 0;
  while (std::getline(scenes, line)) {
    if (line.empty()) continue;
    const std::string name = line.substr(0, line.find(' '));
    const std::string options = line.substr(line.find(' ') + 1);
    TempDir dir;
    const auto sim =
        run_command(fmt::format("{} simulate --format waymo --out {} {}", kCli, dir.path().string(), options));
    ASSERT_EQ(sim.status, 0) << sim.out;
    const auto ev = run_command(eval_cmd(dir.path()) + " 2>/dev/null");
    ASSERT_EQ(ev.status, 0) << ev.out;
    EXPECT_EQ(ev.out, read_text(kFixtures / "waymo_official" / (name + ".txt"))) << name;
    ++n;
  }
  EXPECT_EQ(n, 6);
}

TEST(WaymoCli, TableAndJsonGiveTheCutoffAndCounts) {
  TempDir dir;
  ASSERT_EQ(run_command(
                fmt::format("{} simulate --format waymo --out {} --sequences 2 --frames 10", kCli, dir.path().string()))
                .status,
            0);
  const fs::path json = dir.path() / "metrics.json";
  const auto r = run_command(eval_cmd(dir.path(), "--table --json " + json.string()));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("OBJECT_TYPE_TYPE_VEHICLE_LEVEL_1"), std::string::npos);
  EXPECT_NE(r.out.find("cutoff"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(read_text(json));
  ASSERT_EQ(j["breakdowns"].size(), 32U);
  EXPECT_EQ(j["contexts"], 2);
  const auto& v = j["breakdowns"][0];
  EXPECT_EQ(v["name"], "OBJECT_TYPE_TYPE_VEHICLE_LEVEL_1");
  const auto& c = v["counts"];
  const double gt = c["gt"];
  EXPECT_NEAR(v["mota"].get<double>(),
              1.0 - (c["misses"].get<double>() + c["fps"].get<double>() + c["mismatches"].get<double>()) / gt, 1e-6);

  // --report: the page and a viewer a context, the detections as a layer; the printout is unchanged.
  const fs::path report = dir.path() / "report";
  const auto with_report = run_command(eval_cmd(
      dir.path(), "--report " + report.string() + " --detections " + (dir.path() / "detections.bin").string()));
  ASSERT_EQ(with_report.status, 0) << with_report.out;
  EXPECT_EQ(with_report.out, run_command(eval_cmd(dir.path())).out);
  EXPECT_TRUE(fs::exists(report / "index.html"));
  EXPECT_TRUE(fs::exists(report / "sequences" / "mot3d_sim_1_0.html"));
  EXPECT_TRUE(fs::exists(report / "TYPE_VEHICLE_mota.png"));
  EXPECT_EQ(run_command(eval_cmd(dir.path(), "--title t")).status, 2);  // a title without a report
}

TEST(WaymoCli, BadInputIsRefusedWithExit2AndNothingWritten) {
  TempDir dir;
  ASSERT_EQ(run_command(
                fmt::format("{} simulate --format waymo --out {} --sequences 1 --frames 5", kCli, dir.path().string()))
                .status,
            0);
  const fs::path json = dir.path() / "m.json";
  // A truncated predictions file.
  {
    std::string bytes = read_text(dir.path() / "pred.bin");
    std::ofstream(dir.path() / "cut.bin", std::ios::binary) << bytes.substr(0, bytes.size() - 7);
    const auto r =
        run_command(fmt::format("{} eval --format waymo --gt {} --results {} --json {}", kCli,
                                (dir.path() / "gt.bin").string(), (dir.path() / "cut.bin").string(), json.string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("cut.bin"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(json));
  }
  // A context the ground truth does not have: refused, and scored with --compat waymo.
  {
    io::WaymoObject o;
    o.context_name = "another_split";
    o.timestamp_micros = 5;
    o.center_x = 10;
    o.length = 4;
    o.width = 2;
    o.height = 1.5;
    o.type = io::WaymoType::kVehicle;
    o.id = "t1";
    std::string bytes = read_text(dir.path() / "pred.bin");
    io::append_waymo_object(bytes, o);
    std::ofstream(dir.path() / "other.bin", std::ios::binary) << bytes;
    const std::string base = fmt::format("{} eval --format waymo --gt {} --results {}", kCli,
                                         (dir.path() / "gt.bin").string(), (dir.path() / "other.bin").string());
    const auto r = run_command(base);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("another_split"), std::string::npos) << r.out;
    const auto c = run_command(base + " --compat waymo 2>/dev/null");
    EXPECT_EQ(c.status, 0) << c.out;
    EXPECT_EQ(std::count(c.out.begin(), c.out.end(), '\n'), 33);
  }
  // Two ground-truth boxes of one ID in a frame: the official tool aborts; exit 2 naming the frame.
  {
    std::vector<io::WaymoObject> gt = io::read_waymo_objects(dir.path() / "gt.bin");
    gt.push_back(gt.front());
    io::write_waymo_objects(dir.path() / "dup_gt.bin", gt);
    const auto r = run_command(fmt::format("{} eval --format waymo --gt {} --results {}", kCli,
                                           (dir.path() / "dup_gt.bin").string(), (dir.path() / "pred.bin").string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(fmt::format("frame {}: two ground-truth", gt.front().timestamp_micros)), std::string::npos)
        << r.out;
  }
  // Empty ground truth; an option of another format.
  {
    std::ofstream(dir.path() / "empty.bin", std::ios::binary).flush();
    const auto r = run_command(fmt::format("{} eval --format waymo --gt {} --results {}", kCli,
                                           (dir.path() / "empty.bin").string(), (dir.path() / "pred.bin").string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("no ground-truth box"), std::string::npos) << r.out;
    EXPECT_EQ(run_command(eval_cmd(dir.path(), "--seqmap x")).status, 2);
    EXPECT_EQ(run_command(eval_cmd(dir.path(), "--compat nuscenes-devkit")).status, 2);
  }
  // The JSON may not overwrite an input.
  {
    const auto r = run_command(eval_cmd(dir.path(), "--json " + (dir.path() / "gt.bin").string()));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(io::read_waymo_objects(dir.path() / "gt.bin").size() > 0, true);
  }
}

TEST(WaymoCli, SimulateIsDeterministicAndRefusesOtherFormatsOptions) {
  TempDir a, b;
  for (const TempDir* d : {&a, &b}) {
    ASSERT_EQ(run_command(fmt::format("{} simulate --format waymo --out {} --sequences 1 --frames 8 --seed 3", kCli,
                                      d->path().string()))
                  .status,
              0);
  }
  EXPECT_EQ(read_text(a.path() / "gt.bin"), read_text(b.path() / "gt.bin"));
  EXPECT_EQ(read_text(a.path() / "pred.bin"), read_text(b.path() / "pred.bin"));
  EXPECT_TRUE(fs::exists(a.path() / "poses" / "mot3d_sim_3_0.txt"));
  EXPECT_EQ(run_command(fmt::format("{} simulate --format waymo --out {} --tiles 2", kCli, a.path().string())).status,
            2);
  EXPECT_EQ(run_command(fmt::format("{} simulate --out {} --signs 2", kCli, a.path().string())).status, 2);
}

TEST(WaymoCli, TuneLearnsTheFormatAndItsConfigTracks) {
  TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_EQ(run_command(fmt::format("{} simulate --format waymo --out {} --sequences 2 --frames 30 --seed 4", kCli, d))
                .status,
            0);
  const std::string tune = fmt::format(
      "{} tune --format waymo {}/detections.bin --gt {}/gt.bin --poses {}/poses "
      "--classes Pedestrian -p max_age=2,4 -o {}/best.yaml",
      kCli, d, d, d, d);
  const auto r = run_command(tune);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("Pedestrian on every sequence: max_age="), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("MOTA/L2 "), std::string::npos) << r.out;
  const std::string yaml = read_text(dir.path() / "best.yaml");
  EXPECT_NE(yaml.find("dataset: waymo"), std::string::npos) << yaml;
  const auto t =
      run_command(fmt::format("{} track --format waymo {}/detections.bin --poses {}/poses --config "
                              "{}/best.yaml --out {}/tracks.bin -q",
                              kCli, d, d, d, d));
  EXPECT_EQ(t.status, 0) << t.out;
  // KITTI's options and objective are refused, as is an output over an input.
  for (const std::string& extra : {std::string(" --seqmap ") + d + "/gt.bin", std::string(" --objective samota"),
                                   std::string(" --compat ab3dmot-2020")}) {
    const auto bad = run_command(tune + extra);
    EXPECT_EQ(bad.status, 2) << extra;
    EXPECT_NE(bad.out.find("rror"), std::string::npos) << extra;
  }
  const auto over =
      run_command(fmt::format("{} tune --format waymo {}/detections.bin --gt {}/gt.bin -p max_age=2,4 "
                              "-o {}/gt.bin",
                              kCli, d, d, d));
  EXPECT_EQ(over.status, 2);
  EXPECT_NE(read_text(dir.path() / "gt.bin").size(), 0u);
}

}  // namespace
}  // namespace mot3d
