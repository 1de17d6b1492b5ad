#include "mot3d/track/presets.hpp"

#include <gtest/gtest.h>

namespace mot3d {
namespace {

TEST(Presets, Kitti2020UsesIou001HungarianEverywhere) {
  const Preset* p = find_preset("kitti-2020");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->dataset, &kitti_dataset());
  ASSERT_EQ(p->classes.size(), 3u);
  for (const ClassConfig& c : p->classes) {
    EXPECT_EQ(c.config.metric, AffinityMetric::kIou3d);
    EXPECT_DOUBLE_EQ(c.config.threshold, 0.01);
    EXPECT_EQ(c.config.algorithm, MatchAlgorithm::kHungarian);
    EXPECT_EQ(c.config.min_hits, 3);
    EXPECT_EQ(c.config.max_age, 2);
    EXPECT_TRUE(c.config.orientation_correction);
  }
}

TEST(Presets, Kitti2022AndNuscenesFollowThe2022Release) {
  const Preset* k = find_preset("KITTI-2022");  // names are case-insensitive
  ASSERT_NE(k, nullptr);
  const ClassConfig* ped = k->find("pedestrian");
  ASSERT_NE(ped, nullptr);
  EXPECT_EQ(ped->config.metric, AffinityMetric::kGiou3d);
  EXPECT_DOUBLE_EQ(ped->config.threshold, -0.4);
  EXPECT_EQ(ped->config.algorithm, MatchAlgorithm::kGreedy);
  EXPECT_EQ(ped->config.min_hits, 1);
  EXPECT_EQ(ped->config.max_age, 4);
  const ClassConfig* cyc = k->find("Cyclist");
  EXPECT_EQ(cyc->config.metric, AffinityMetric::kDist3d);
  EXPECT_EQ(cyc->config.max_age, 4);

  const Preset* n = find_preset("nuscenes-2022");
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->classes.size(), 7u);
  const ClassConfig* moto = n->find("Motorcycle");
  ASSERT_NE(moto, nullptr);
  EXPECT_DOUBLE_EQ(moto->config.threshold, -0.8);
  EXPECT_EQ(moto->config.min_hits, 3);
  EXPECT_EQ(moto->object_class.id, 4);
  for (const ClassConfig& c : n->classes) EXPECT_EQ(c.config.algorithm, MatchAlgorithm::kGreedy);
}

TEST(Presets, EveryPresetValidates) {
  for (const Preset& p : builtin_presets()) {
    for (const ClassConfig& c : p.classes) EXPECT_NO_THROW(validate(c.config)) << p.name << " " << c.object_class.name;
  }
  EXPECT_EQ(find_preset("nope"), nullptr);
}

TEST(Datasets, ClassTables) {
  EXPECT_EQ(kitti_dataset().find(2)->name, "Car");
  EXPECT_EQ(kitti_dataset().find(3)->name, "Cyclist");
  EXPECT_EQ(nuscenes_dataset().find(3)->name, "Bicycle");
  EXPECT_EQ(nuscenes_dataset().find("truck")->id, 7);
  EXPECT_EQ(kitti_dataset().find(9), nullptr);
  EXPECT_EQ(find_dataset("NuScenes"), &nuscenes_dataset());
}

}  // namespace
}  // namespace mot3d
