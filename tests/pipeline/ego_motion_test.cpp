// Ego-motion compensation end to end: a simulated ego driving and turning past parked cars, tracked with
// and without its poses, and the pose files it writes read back.

#include <cmath>
#include <filesystem>
#include <map>
#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "mot3d/io/parse_error.hpp"
#include "mot3d/io/poses.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "mot3d/pipeline/track_sequences.hpp"
#include "mot3d/sim/scenario.hpp"
#include "mot3d/track/tracker.hpp"

namespace mot3d {
namespace {

sim::ScenarioOptions turning_past_parked_cars() {
  sim::ScenarioOptions o;
  o.sequences = 2;
  o.frames = 120;
  o.cars = o.pedestrians = o.cyclists = o.crossing_pairs = 0;
  o.parked_cars = 16;
  o.false_positives_per_frame = 0;
  o.miss_rate = 0;
  o.yaw_flip_rate = 0;
  o.position_noise_m = 0.03;
  o.ego_speed_mps = 8.0;
  o.ego_yaw_rate = 0.4;  // 23 degrees a second: a car 30 m away sweeps 1.2 m a frame across the view
  return o;
}

/// ID switches: for each ground-truth object, how often the track holding it changes from one frame it is
/// held to the next. A track holds the object whose box its detection of the frame came from (the same
/// centre to 0.5 m: the scene's objects stand metres apart); `sequence` tags each detection with its
/// index, and a track carries its detection's tag.
int id_switches(const sim::SimulatedSequence& seq, const SequenceTracks& tracks) {
  std::map<std::int64_t, std::int64_t> holder;
  int switches = 0;
  for (const TrackedObject& o : tracks.objects) {
    if (o.time_since_update != 0) continue;
    for (const io::KittiObject& g : seq.ground_truth) {
      if (g.frame != o.frame) continue;
      const Box3D& d = seq.detections.at(static_cast<std::size_t>(o.tag)).detection.box;
      if (std::hypot(d.x - g.box.x, d.z - g.box.z) > 0.5) continue;
      const auto [it, added] = holder.try_emplace(g.track_id, o.id);
      if (!added && it->second != o.id) {
        ++switches;
        it->second = o.id;
      }
    }
  }
  return switches;
}

SequenceDetections sequence(std::string name,
                            std::vector<io::FrameDetection> detections,
                            std::vector<RigidTransform> poses = {}) {
  SequenceDetections s;
  s.name = std::move(name);
  s.detections = std::move(detections);
  for (std::size_t i = 0; i < s.detections.size(); ++i) s.detections[i].detection.tag = static_cast<std::int64_t>(i);
  s.poses = std::move(poses);
  return s;
}

TEST(EgoMotion, PosesRemoveTheIdSwitchesATurningEgoCausesOnStandingCars) {
  const std::vector<sim::SimulatedSequence> sim = sim::simulate(turning_past_parked_cars());
  TrackRunOptions options;
  options.classes = {*find_preset("kitti-2020")->find("Car")};
  int with = 0, without = 0;
  for (const sim::SimulatedSequence& s : sim) {
    ASSERT_EQ(s.poses.size(), 120u);
    SequenceDetections plain = sequence(s.name, s.detections);
    SequenceDetections posed = sequence(s.name, s.detections, s.poses);
    without += id_switches(s, track_sequences({plain}, options).sequences[0]);
    with += id_switches(s, track_sequences({posed}, options).sequences[0]);
  }
  EXPECT_GT(without, 10);
  EXPECT_EQ(with, 0);
}

TEST(EgoMotion, WithoutPosesNothingChanges) {
  // A standing ego writes no poses, and identity poses give the tracks of no poses bit for bit.
  sim::ScenarioOptions o = turning_past_parked_cars();
  o.ego_speed_mps = o.ego_yaw_rate = 0.0;
  o.cars = 10;
  const std::vector<sim::SimulatedSequence> sim = sim::simulate(o);
  EXPECT_TRUE(sim[0].poses.empty());
  TrackRunOptions options;
  options.classes = {*find_preset("kitti-2020")->find("Car")};
  SequenceDetections plain = sequence(sim[0].name, sim[0].detections);
  SequenceDetections posed = sequence(sim[0].name, sim[0].detections, std::vector<RigidTransform>(120));
  const auto a = track_sequences({plain}, options).sequences[0].objects;
  const auto b = track_sequences({posed}, options).sequences[0].objects;
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].box, b[i].box);
  }
}

TEST(EgoMotion, TooFewPosesAreRefused) {
  SequenceDetections s = sequence("0000", {}, std::vector<RigidTransform>(3));
  io::FrameDetection fd;
  fd.frame = 5;
  fd.detection.box = Box3D{0, 1.6, 20, 0, 4, 1.8, 1.5};
  s.detections.push_back(fd);
  TrackRunOptions options;
  options.classes = {*find_preset("kitti-2020")->find("Car")};
  options.classes[0].object_class.id = 0;
  EXPECT_THROW((void)track_sequences({s}, options), std::invalid_argument);
}

TEST(Poses, WrittenFilesReadBackAndBadOnesNameTheirLine) {
  const std::vector<sim::SimulatedSequence> sim = sim::simulate(turning_past_parked_cars());
  const auto dir = std::filesystem::temp_directory_path() / "mot3d_poses_test";
  std::filesystem::remove_all(dir);
  io::write_poses(dir / "0000.txt", sim[0].poses);
  const std::vector<RigidTransform> back = io::read_poses((dir / "0000.txt").string());
  ASSERT_EQ(back.size(), sim[0].poses.size());
  for (std::size_t f = 0; f < back.size(); ++f) {
    EXPECT_EQ(back[f].rotation, sim[0].poses[f].rotation);
    EXPECT_EQ(back[f].translation, sim[0].poses[f].translation);
  }
  std::filesystem::remove_all(dir);
  const auto error = [](std::string_view text) {
    try {
      (void)io::parse_poses(text, "p.txt");
    } catch (const io::ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error(""), "p.txt: no poses (the file is empty)");
  EXPECT_EQ(error("0 1 0 0 0 0 1 0 0 0 0 1\n"), "p.txt:1: expected 13 fields, got 12");
  EXPECT_EQ(error("0 1 0 0 0 0 1 0 0 0 0 1 0\n2 1 0 0 0 0 1 0 0 0 0 1 0\n"),
            "p.txt:2:1: frame 2 where frame 1 was expected (one line a frame, from 0, in order)");
  EXPECT_EQ(error("0 2 0 0 0 0 1 0 0 0 0 1 0\n"),
            "p.txt:1:3: the rotation is not orthonormal with determinant 1 (to 1e-3)");
  EXPECT_NE(error("0 1 0 0 nan 0 1 0 0 0 0 1 0\n").find("p.txt:1:9"), std::string::npos);
}

// Review 3, item 13: one tolerance where poses are read and where the tracker takes them. A pose written
// with 5 decimals (off a rotation by about 1e-5) is read, made exactly rigid, and tracked with.
TEST(Poses, FewDecimalsAreReadAsExactRotationsAndTracked) {
  const double c = std::round(std::cos(0.3) * 1e5) / 1e5, s = std::round(std::sin(0.3) * 1e5) / 1e5;
  const std::string text = fmt::format("0 1 0 0 0 0 1 0 0 0 0 1 0\n1 {} 0 {} 1 0 1 0 0 {} 0 {} 2\n", c, s, -s, c);
  const std::vector<RigidTransform> poses = io::parse_poses(text, "p.txt");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_FALSE(is_rigid(
      RigidTransform{(Eigen::Matrix3d() << c, 0, s, 0, 1, 0, -s, 0, c).finished(), Eigen::Vector3d::Zero()}, 1e-6))
      << "the file's own rotation is off by more than the old per-frame check allowed";
  EXPECT_TRUE(is_rigid(poses[1], 1e-12));
  EXPECT_NEAR(poses[1].rotation(0, 0), c, 1e-5);
  EXPECT_EQ(poses[0].rotation, Eigen::Matrix3d::Identity()) << "an exact rotation is kept bit for bit";
  // The tracker takes the same tolerance: an ego motion off by 1e-5 is used (as its nearest rotation),
  // one off by 1e-2 is refused.
  Tracker t{TrackerConfig{}};
  FrameContext context;
  context.ego_motion =
      RigidTransform{(Eigen::Matrix3d() << c, 0, s, 0, 1, 0, -s, 0, c).finished(), Eigen::Vector3d(1, 0, 2)};
  Detection d;
  d.box = Box3D{0, 1.6, 10, 0, 4, 1.8, 1.5};
  EXPECT_NO_THROW((void)t.update(std::span<const Detection>(&d, 1), {}));
  EXPECT_NO_THROW((void)t.update(std::span<const Detection>(&d, 1), context));
  context.ego_motion->rotation(0, 0) += 1e-2;
  EXPECT_THROW((void)t.update(std::span<const Detection>(&d, 1), context), std::invalid_argument);
}

TEST(Poses, OrthonormalizedIsTheNearestRotationAndLeavesRotationsAlone) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    RigidTransform exact{q.toRotationMatrix(), {n(rng), n(rng), n(rng)}};
    const RigidTransform same = orthonormalized(exact);
    EXPECT_EQ(same.rotation, exact.rotation);
    RigidTransform noisy = exact;
    for (int i = 0; i < 9; ++i) noisy.rotation(i / 3, i % 3) += 1e-5 * n(rng);
    const RigidTransform fixed = orthonormalized(noisy);
    EXPECT_TRUE(is_rigid(fixed, 1e-12));
    EXPECT_LT((fixed.rotation - exact.rotation).cwiseAbs().maxCoeff(), 1e-4);
    EXPECT_EQ(fixed.translation, noisy.translation);
  }
}

TEST(Poses, OxtsPacketsBecomeCameraPosesAsKittisDevkitMakesThem) {
  // Two packets: the vehicle 10 m further east (the Mercator x, at latitude 49) and turned 0.1 rad about
  // the IMU's z (up). With an identity calibration chain but the axes of KITTI (camera x = -imu y,
  // y = -imu z, z = imu x), the camera moves 10 m along the IMU's x, its z axis, and turns about its y.
  io::KittiCalib calib;
  Eigen::Matrix<double, 3, 4> velo_to_cam = Eigen::Matrix<double, 3, 4>::Zero();
  velo_to_cam(0, 1) = -1;
  velo_to_cam(1, 2) = -1;
  velo_to_cam(2, 0) = 1;
  calib.Tr_velo_to_cam = velo_to_cam;
  Eigen::Matrix<double, 3, 4> imu_to_velo = Eigen::Matrix<double, 3, 4>::Zero();
  imu_to_velo.leftCols<3>().setIdentity();
  calib.Tr_imu_to_velo = imu_to_velo;
  const double lat = 49.0, lon = 8.4;
  const double scale = std::cos(lat * M_PI / 180.0);
  const double dlon = 10.0 / (scale * 6378137.0) * 180.0 / M_PI;
  const std::string rest = " 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0";
  const std::string text =
      fmt::format("{} {} 100 0 0 0{}\n{} {} 100 0 0 0.1{}\n", lat, lon, rest, lat, lon + dlon, rest);
  const std::vector<RigidTransform> poses = io::parse_oxts_poses(text, "o.txt", calib, "c.txt");
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_TRUE(poses[0].rotation.isIdentity(1e-12));
  EXPECT_TRUE(poses[0].translation.isZero(1e-9));
  // The world is the first camera: 10 m east is 10 m along its z (forward).
  EXPECT_NEAR(poses[1].translation.z(), 10.0, 1e-6);
  EXPECT_NEAR(poses[1].translation.x(), 0.0, 1e-6);
  // A heading along the second camera's x axis, seen from the first: the ego's left turn lowers KITTI's
  // rot_y (about y, which points down) by 0.1.
  EXPECT_NEAR(rotate_yaw(poses[1].rotation, 0.0), -0.1, 1e-9);
  io::KittiCalib no_tr;
  EXPECT_THROW((void)io::parse_oxts_poses(text, "o.txt", no_tr, "c.txt"), io::ParseError);
  EXPECT_THROW((void)io::parse_oxts_poses("49 8\n", "o.txt", calib, "c.txt"), io::ParseError);
}

}  // namespace
}  // namespace mot3d
