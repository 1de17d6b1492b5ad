#include "mot3d/pipeline/waymo_track.hpp"

#include <cmath>
#include <set>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "../support/test_support.hpp"
#include "mot3d/eval/waymo_tracking.hpp"
#include "mot3d/io/parse_error.hpp"
#include "mot3d/io/poses.hpp"
#include "mot3d/io/waymo.hpp"
#include "mot3d/sim/waymo_scenario.hpp"

namespace mot3d {
namespace {

using testing::TempDir;
using testing::write_text;

TEST(WaymoBoxes, TheChangeOfAxesIsARotationAndTheBoxesRoundTrip) {
  const Eigen::Matrix3d& a = io::waymo_axes();
  EXPECT_NEAR(a.determinant(), 1.0, 1e-15);
  EXPECT_TRUE((a * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(1, 0, 0)));   // forward
  EXPECT_TRUE((a * Eigen::Vector3d(0, 1, 0)).isApprox(Eigen::Vector3d(0, 0, 1)));   // left: the BEV z
  EXPECT_TRUE((a * Eigen::Vector3d(0, 0, 1)).isApprox(Eigen::Vector3d(0, -1, 0)));  // up: -y
  io::WaymoObject o;
  o.center_x = 12.5;
  o.center_y = -3.25;
  o.center_z = 0.9;
  o.length = 4.5;
  o.width = 1.9;
  o.height = 1.6;
  o.heading = 0.4;
  const Box3D b = io::box_from_waymo(o);
  EXPECT_DOUBLE_EQ(b.x, 12.5);
  EXPECT_DOUBLE_EQ(b.z, -3.25);
  EXPECT_DOUBLE_EQ(b.y, -0.1);  // the bottom, 0.1 m up: y points down
  EXPECT_DOUBLE_EQ(b.yaw, -0.4);
  // The length axis: (cos 0.4, sin 0.4, 0) in the vehicle frame, (cos yaw, 0, -sin yaw) in mot3d's.
  const Eigen::Vector3d axis = a * Eigen::Vector3d(std::cos(0.4), std::sin(0.4), 0);
  EXPECT_NEAR(axis.x(), std::cos(b.yaw), 1e-15);
  EXPECT_NEAR(axis.z(), -std::sin(b.yaw), 1e-15);
  io::WaymoObject back;
  io::set_waymo_box(back, b);
  EXPECT_DOUBLE_EQ(back.center_x, o.center_x);
  EXPECT_DOUBLE_EQ(back.center_y, o.center_y);
  EXPECT_NEAR(back.center_z, o.center_z, 1e-15);
  EXPECT_DOUBLE_EQ(back.heading, o.heading);
  EXPECT_DOUBLE_EQ(back.length, o.length);
}

TEST(WaymoPoses, ReadInTimeOrderAndRefusedOtherwise) {
  const auto poses = io::parse_waymo_poses("100 1 0 0 5 0 1 0 2 0 0 1 0\n200 0 -1 0 6 1 0 0 2 0 0 1 0\n", "p.txt");
  ASSERT_EQ(poses.size(), 2U);
  EXPECT_EQ(poses[1].timestamp_micros, 200);
  EXPECT_DOUBLE_EQ(poses[1].world_from_vehicle.translation.x(), 6.0);
  EXPECT_DOUBLE_EQ(poses[1].world_from_vehicle.rotation(1, 0), 1.0);
  const auto error = [](const std::string& text) {
    try {
      (void)io::parse_waymo_poses(text, "p.txt");
    } catch (const io::ParseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("200 1 0 0 5 0 1 0 2 0 0 1 0\n100 1 0 0 5 0 1 0 2 0 0 1 0\n").find("p.txt:2"), std::string::npos);
  EXPECT_NE(error("200 1 0 0 5 0 1 0 2 0 0 1 0\n200 1 0 0 5 0 1 0 2 0 0 1 0\n").find("not after"), std::string::npos);
  EXPECT_NE(error("100 1 0 0 5 0 1 0 2 0 0 1\n").find("p.txt:1"), std::string::npos);
  EXPECT_NE(error("100 2 0 0 5 0 1 0 2 0 0 1 0\n").find("orthonormal"), std::string::npos);
  EXPECT_NE(error("").find("no poses"), std::string::npos);
}

/// One context: the ego drives 1 m a frame along x; a parked car stands at world x = 30, y = 4.
struct Drive {
  TempDir dir;
  WaymoTrackRequest request;
  Drive(int frames = 8) {
    std::vector<io::WaymoObject> dets;
    std::string poses;
    for (int k = 0; k < frames; ++k) {
      const std::int64_t t = 1000 + 100000LL * k;
      poses += fmt::format("{} 1 0 0 {} 0 1 0 0 0 0 1 0\n", t, k);
      io::WaymoObject o;
      o.context_name = "drive";
      o.timestamp_micros = t;
      o.center_x = 30.0 - k;  // the vehicle frame
      o.center_y = 4.0;
      o.center_z = 0.8;
      o.length = 4.5;
      o.width = 1.9;
      o.height = 1.6;
      o.heading = 0.1;
      o.type = io::WaymoType::kVehicle;
      o.score = 0.9f;
      dets.push_back(o);
    }
    std::filesystem::create_directories(dir / "poses");
    write_text(dir / "poses" / "drive.txt", poses);
    io::write_waymo_objects(dir / "dets.bin", dets);
    request.detections = dir / "dets.bin";
    request.poses = dir / "poses";
    request.out = dir / "tracks.bin";
  }
};

TEST(WaymoTrack, APoseFollowingTrackReportsTheParkedCarWhereItIsInEachFrame) {
  Drive d;
  const TrackSummary s = run_waymo_tracking(d.request);
  EXPECT_EQ(s.preset, "waymo");
  const std::vector<io::WaymoObject> tracks = io::read_waymo_objects(d.request.out);
  ASSERT_EQ(tracks.size(), 8U);  // every frame: AB3DMOT's warm-up reports tracks in the first min_hits frames
  std::set<std::string> ids;
  for (const io::WaymoObject& t : tracks) {
    ids.insert(t.id);
    EXPECT_EQ(t.context_name, "drive");
    EXPECT_EQ(t.type, io::WaymoType::kVehicle);
    const int k = static_cast<int>((t.timestamp_micros - 1000) / 100000);
    EXPECT_NEAR(t.center_x, 30.0 - k, 1e-6);  // in that frame's vehicle frame
    EXPECT_NEAR(t.center_y, 4.0, 1e-6);
    EXPECT_NEAR(t.center_z, 0.8, 1e-9);
    EXPECT_NEAR(t.heading, 0.1, 1e-9);
    EXPECT_FLOAT_EQ(t.score, 0.9f);
  }
  EXPECT_EQ(ids.size(), 1U);
}

TEST(WaymoTrack, BadInputIsRefusedBeforeAnythingIsWritten) {
  const auto error = [](const WaymoTrackRequest& r) {
    try {
      (void)run_waymo_tracking(r);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  {
    Drive d;
    std::filesystem::remove(d.dir / "poses" / "drive.txt");
    EXPECT_NE(error(d.request).find("no pose file for context drive"), std::string::npos);
  }
  {
    Drive d;
    write_text(d.dir / "poses" / "drive.txt", "1000 1 0 0 0 0 1 0 0 0 0 1 0\n");
    EXPECT_NE(error(d.request).find("box 1 (context drive) is at 101000 us"), std::string::npos) << error(d.request);
  }
  {
    Drive d;
    d.request.preset = "kitti-2020";
    EXPECT_NE(error(d.request).find("not the Waymo Open Dataset"), std::string::npos);
    d.request.preset.reset();
    d.request.out = d.request.detections;
    EXPECT_NE(error(d.request).find("the tracks"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(d.dir / "tracks.bin"));
  }
  {
    Drive d;
    std::vector<io::WaymoObject> dets = io::read_waymo_objects(d.request.detections);
    dets[3].center_y = std::nan("");
    io::write_waymo_objects(d.request.detections, dets);
    EXPECT_NE(error(d.request).find("box 3: center_y is nan"), std::string::npos) << error(d.request);
    EXPECT_FALSE(std::filesystem::exists(d.request.out));
  }
}

TEST(WaymoTrack, WithoutPosesTheFramesAreTheDetectionsTimesAndUnknownTypesAreDropped) {
  Drive d;
  d.request.poses.reset();
  std::vector<io::WaymoObject> dets = io::read_waymo_objects(d.request.detections);
  io::WaymoObject unknown = dets[0];
  unknown.type = io::WaymoType::kUnknown;
  unknown.center_y = -10;
  dets.push_back(unknown);
  io::write_waymo_objects(d.request.detections, dets);
  (void)run_waymo_tracking(d.request);
  const std::vector<io::WaymoObject> tracks = io::read_waymo_objects(d.request.out);
  ASSERT_EQ(tracks.size(), 8U);
  for (const io::WaymoObject& t : tracks) EXPECT_EQ(t.type, io::WaymoType::kVehicle);
}

TEST(WaymoTrack, TracksOfASimulatedSetScoreAboveTheRawDetectionsAndAreIdenticalForAnyThreads) {
  TempDir dir;
  sim::WaymoScenarioOptions o;
  o.seed = 21;
  o.contexts = 3;
  o.frames = 40;
  (void)sim::write_waymo_scenario(o, dir.path());
  WaymoTrackRequest r;
  r.detections = dir / "detections.bin";
  r.poses = dir / "poses";
  r.out = dir / "tracks.bin";
  (void)run_waymo_tracking(r);
  r.threads = 2;
  r.out = dir / "tracks2.bin";
  (void)run_waymo_tracking(r);
  EXPECT_EQ(testing::read_text(dir / "tracks.bin"), testing::read_text(dir / "tracks2.bin"));
  const auto mota = [&](const std::filesystem::path& results) {
    eval::WaymoEvalInput in;
    for (const io::WaymoObject& g : io::read_waymo_objects(dir / "gt.bin")) in.add_ground_truth(g);
    for (const io::WaymoObject& p : io::read_waymo_objects(results)) in.add_prediction(p);
    const std::vector<eval::WaymoContext> contexts = std::move(in).finish();
    return eval::evaluate_waymo_tracking(contexts)[1].mota;  // VEHICLE LEVEL_2
  };
  // The simulated tracker's boxes are the detections with its IDs: tracking them does better.
  EXPECT_GT(mota(dir / "tracks.bin"), mota(dir / "pred.bin") + 0.05f);
}

}  // namespace
}  // namespace mot3d
