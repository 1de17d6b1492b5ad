#include "mot3d/sim/scenario.hpp"

#include <set>

#include <gtest/gtest.h>

#include "mot3d/io/detections.hpp"
#include "mot3d/io/kitti_tracking.hpp"
#include "mot3d/pipeline/track_sequences.hpp"
#include "test_support.hpp"

namespace mot3d::sim {
namespace {

TEST(Scenario, SameSeedSameScenesOtherSeedOtherScenes) {
  ScenarioOptions o;
  o.sequences = 2;
  o.frames = 60;
  const auto a = simulate(o);
  const auto b = simulate(o);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].detections.size(), b[0].detections.size());
  for (std::size_t i = 0; i < a[0].detections.size(); ++i)
    EXPECT_EQ(a[0].detections[i].detection.box, b[0].detections[i].detection.box);
  o.seed += 1;
  const auto c = simulate(o);
  EXPECT_NE(a[0].detections.size() + a[0].ground_truth.size(), 0u);
  bool differ = c[0].detections.size() != a[0].detections.size();
  for (std::size_t i = 0; !differ && i < a[0].detections.size(); ++i)
    differ = !(a[0].detections[i].detection.box == c[0].detections[i].detection.box);
  EXPECT_TRUE(differ);
}

TEST(Scenario, WrittenFilesParseBackAndTrack) {
  testing::TempDir dir;
  ScenarioOptions o;
  o.sequences = 2;
  o.frames = 100;
  const auto seqs = simulate(o);
  write_scenario(seqs, dir.path());
  for (const auto& s : seqs) {
    const auto gt = io::read_kitti_tracking((dir / ("label_02/" + s.name + ".txt")).string());
    const auto det = io::read_ab3dmot_detections((dir / ("detection/" + s.name + ".txt")).string(), kitti_dataset());
    EXPECT_EQ(gt.size(), s.ground_truth.size());
    EXPECT_EQ(det.size(), s.detections.size());
    std::set<std::string> types;
    for (const auto& g : gt) types.insert(g.type);
    EXPECT_TRUE(types.contains("Car"));
    EXPECT_TRUE(types.contains("Pedestrian"));
  }
  const auto dets = read_detection_folders({dir / "detection"}, kitti_dataset(), std::nullopt);
  TrackRunOptions options;
  options.classes = find_preset("kitti-2022")->classes;
  const TrackRunResult r = track_sequences(dets, options);
  std::size_t trajectories = 0;
  for (const auto& s : seqs) {
    std::set<std::int64_t> ids;
    for (const auto& g : s.ground_truth) ids.insert(g.track_id);
    trajectories += ids.size();
  }
  // A sane tracker on these scenes finds about one track per trajectory: not ten times as many, not none.
  EXPECT_GT(r.tracks, static_cast<std::int64_t>(trajectories / 2));
  EXPECT_LT(r.tracks, static_cast<std::int64_t>(trajectories * 4));
}

TEST(Scenario, RejectsBadOptions) {
  ScenarioOptions o;
  o.miss_rate = 1.5;
  EXPECT_THROW((void)simulate(o), std::invalid_argument);
  o = ScenarioOptions{};
  o.cars = -1;
  EXPECT_THROW((void)simulate(o), std::invalid_argument);
}

}  // namespace
}  // namespace mot3d::sim
