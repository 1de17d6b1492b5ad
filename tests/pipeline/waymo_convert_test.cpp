#include "mot3d/pipeline/waymo_convert.hpp"

#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "../support/test_support.hpp"
#include "mot3d/io/parse_error.hpp"
#include "mot3d/io/waymo.hpp"

namespace mot3d {
namespace {

using testing::TempDir;

io::WaymoObject label(double x, const std::string& id, io::WaymoType type) {
  io::WaymoObject o;
  o.center_x = x;
  o.center_y = 1.0;
  o.center_z = 0.8;
  o.length = 4.0;
  o.width = 2.0;
  o.height = 1.5;
  o.heading = 0.1;
  o.type = type;
  o.id = id;
  o.tracking_difficulty = 1;
  return o;
}

io::WaymoFrame frame(const std::string& context, std::int64_t t, double dx) {
  io::WaymoFrame f;
  f.context_name = context;
  f.timestamp_micros = t;
  f.pose = std::array<double, 16>{1, 0, 0, dx, 0, 1, 0, 2.5, 0, 0, 1, 0.25, 0, 0, 0, 1};
  f.laser_labels = {label(10 + dx, "car-1", io::WaymoType::kVehicle), label(-3, "ped-1", io::WaymoType::kPedestrian)};
  return f;
}

/// A segment file of these frames, each record followed in the file by a megabyte-sized field mot3d does not
/// read (as camera images are).
std::filesystem::path segment(const TempDir& dir, const std::string& name, const std::vector<io::WaymoFrame>& frames) {
  std::string file;
  for (const io::WaymoFrame& f : frames) {
    std::string record = io::serialize_waymo_frame(f);
    record += std::string("\x22\x80\x80\x40", 4);  // field 4 (images), 1 MiB of bytes
    record += std::string(std::size_t{1} << 20, '\x11');
    io::append_tfrecord(file, record);
  }
  const auto p = dir / name;
  std::ofstream(p, std::ios::binary) << file;
  return p;
}

std::string error_of(const WaymoConvertRequest& r) {
  try {
    (void)convert_waymo_tfrecords(r);
  } catch (const io::ParseError& e) {
    return e.what();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(WaymoConvert, SegmentsBecomeGroundTruthObjectsAndOnePoseFileAContext) {
  TempDir dir;
  WaymoConvertRequest r;
  r.tfrecords = {segment(dir, "a.tfrecord", {frame("ctx_a", 200, 1.0), frame("ctx_a", 100, 0.0)}),
                 segment(dir, "b.tfrecord", {frame("ctx_b", 50, 7.0)})};
  r.out = dir / "gt.bin";
  r.poses = dir / "poses";
  const WaymoConvertSummary s = convert_waymo_tfrecords(r);
  EXPECT_EQ(s.files, 2U);
  EXPECT_EQ(s.frames, 3U);
  EXPECT_EQ(s.contexts, 2U);
  EXPECT_EQ(s.boxes, 6U);
  const std::vector<io::WaymoObject> gt = io::read_waymo_objects(r.out);
  ASSERT_EQ(gt.size(), 6U);
  EXPECT_EQ(gt[0].context_name, "ctx_a");
  EXPECT_EQ(gt[0].timestamp_micros, 200);
  EXPECT_EQ(gt[0].center_x, 11.0);
  EXPECT_EQ(gt[0].id, "car-1");
  EXPECT_EQ(gt[1].type, io::WaymoType::kPedestrian);
  EXPECT_EQ(gt[5].context_name, "ctx_b");
  EXPECT_EQ(gt[5].timestamp_micros, 50);
  // Poses in time order, the 3x4 of world from vehicle.
  EXPECT_EQ(testing::read_text(dir / "poses/ctx_a.txt"),
            "100 1 0 0 0 0 1 0 2.5 0 0 1 0.25\n200 1 0 0 1 0 1 0 2.5 0 0 1 0.25\n");
  EXPECT_EQ(testing::read_text(dir / "poses/ctx_b.txt"), "50 1 0 0 7 0 1 0 2.5 0 0 1 0.25\n");
}

TEST(WaymoConvert, BadSegmentsAreRefusedAndNothingIsWritten) {
  TempDir dir;
  WaymoConvertRequest r;
  r.out = dir / "gt.bin";
  r.poses = dir / "poses";
  const auto nothing_written = [&] {
    EXPECT_FALSE(std::filesystem::exists(r.out));
    EXPECT_FALSE(std::filesystem::exists(*r.poses));
  };
  // A corrupt record in the second file, after a good first one.
  const auto good = segment(dir, "good.tfrecord", {frame("ctx_a", 100, 0.0)});
  auto bad = segment(dir, "bad.tfrecord", {frame("ctx_b", 100, 0.0), frame("ctx_b", 200, 0.0)});
  {
    std::fstream f(bad, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(1'100'000);  // inside the second record's data
    f.put('\x00');
  }
  r.tfrecords = {good, bad};
  EXPECT_NE(error_of(r).find("bad.tfrecord: record 1 at byte"), std::string::npos) << error_of(r);
  EXPECT_NE(error_of(r).find("checksum does not match"), std::string::npos);
  nothing_written();
  // Two frames of one context at the same time.
  r.tfrecords = {good, segment(dir, "again.tfrecord", {frame("ctx_a", 100, 1.0)})};
  EXPECT_NE(error_of(r).find("context ctx_a has two frames at 100 us"), std::string::npos) << error_of(r);
  nothing_written();
  // A frame without its pose, when poses are asked for (without them it is fine).
  io::WaymoFrame no_pose = frame("ctx_c", 100, 0.0);
  no_pose.pose.reset();
  r.tfrecords = {segment(dir, "nopose.tfrecord", {no_pose})};
  EXPECT_NE(error_of(r).find("frame 0 (ctx_c at 100): no pose"), std::string::npos) << error_of(r);
  nothing_written();
  // A context name that is not a file name.
  r.tfrecords = {segment(dir, "slash.tfrecord", {frame("../up", 100, 0.0)})};
  EXPECT_NE(error_of(r).find("context name \"../up\" cannot name a pose file"), std::string::npos) << error_of(r);
  nothing_written();
  r.poses.reset();
  r.tfrecords = {segment(dir, "nopose.tfrecord", {no_pose})};
  EXPECT_EQ(error_of(r), "");
  EXPECT_EQ(io::read_waymo_objects(r.out).size(), 2U);
  // The output over an input.
  r.out = r.tfrecords.front();
  EXPECT_NE(error_of(r).find("--out"), std::string::npos) << error_of(r);
}

TEST(WaymoConvert, TheCommandExitsTwoOnACorruptSegment) {
  TempDir dir;
  const auto good = segment(dir, "good.tfrecord", {frame("ctx_a", 100, 0.0)});
  const std::string cli = MOT3D_CLI_PATH;
  if (cli.empty()) GTEST_SKIP() << "the CLI is not built";
  const auto ok = testing::run_command(fmt::format("{} convert --format waymo {} --out {} --poses {}", cli,
                                                   good.string(), (dir / "gt.bin").string(), (dir / "poses").string()));
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(ok.out.find("1 file, 1 contexts, 1 frames, 2 ground-truth boxes"), std::string::npos) << ok.out;
  std::ofstream(dir / "short.tfrecord", std::ios::binary) << testing::read_text(good).substr(0, 100);
  const auto bad = testing::run_command(fmt::format("{} convert --format waymo {} --out {}", cli,
                                                    (dir / "short.tfrecord").string(), (dir / "gt2.bin").string()));
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("short.tfrecord: record 0 at byte 0: truncated"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "gt2.bin"));
}

}  // namespace
}  // namespace mot3d
