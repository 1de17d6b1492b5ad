#include "mot3d/io/config_yaml.hpp"

#include <filesystem>

#include <gtest/gtest.h>

#include "mot3d/io/parse_error.hpp"
#include "mot3d/pipeline/track_run.hpp"

namespace mot3d::io {
namespace {

std::string error_of(const std::string& yaml) {
  try {
    (void)parse_tracker_config(yaml, "cfg.yaml");
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ConfigYaml, OverridesAPresetPerClass) {
  const Preset p = parse_tracker_config(
      "preset: kitti-2020\n"
      "default:\n"
      "  max_age: 3\n"
      "classes:\n"
      "  Pedestrian: {metric: dist_3d, threshold: 1.5, algorithm: greedy}\n"
      "  Car:\n"
      "    noise: {measurement_variance: 0.5}\n"
      "    angular_velocity: true\n",
      "cfg.yaml");
  EXPECT_EQ(p.dataset, &kitti_dataset());
  ASSERT_EQ(p.classes.size(), 3u);
  const TrackerConfig& ped = p.find("Pedestrian")->config;
  EXPECT_EQ(ped.metric, AffinityMetric::kDist3d);
  EXPECT_DOUBLE_EQ(ped.threshold, 1.5);
  EXPECT_EQ(ped.algorithm, MatchAlgorithm::kGreedy);
  EXPECT_EQ(ped.max_age, 3);
  const TrackerConfig& car = p.find("Car")->config;
  EXPECT_DOUBLE_EQ(car.noise.measurement_variance, 0.5);
  EXPECT_TRUE(car.angular_velocity);
  EXPECT_EQ(car.max_age, 3);
  EXPECT_EQ(p.find("Cyclist")->config.max_age, 3);
}

TEST(ConfigYaml, FromScratchTracksOnlyTheListedClasses) {
  const Preset p =
      parse_tracker_config("dataset: nuscenes\nclasses:\n  Truck: {metric: giou_3d, threshold: -0.3}\n", "c");
  ASSERT_EQ(p.classes.size(), 1u);
  EXPECT_EQ(p.classes[0].object_class.id, 7);
  EXPECT_DOUBLE_EQ(p.classes[0].config.threshold, -0.3);
}

TEST(ConfigYaml, AWaymoConfigNamesTheDatasetsTypes) {
  const Preset p = parse_tracker_config(
      "dataset: waymo\nclasses:\n  Vehicle: {metric: giou_3d, threshold: -0.4}\n  Cyclist: {}\n", "c");
  ASSERT_EQ(p.classes.size(), 2u);
  EXPECT_EQ(p.classes[0].object_class.id, 1);  // Label.Type's numbers
  EXPECT_EQ(p.classes[1].object_class.id, 4);
  EXPECT_DOUBLE_EQ(p.classes[0].config.threshold, -0.4);
  EXPECT_EQ(error_of("dataset: argoverse\nclasses: {Car: {}}\n"),
            "cfg.yaml:1:10: unknown dataset \"argoverse\" (kitti, nuscenes, waymo)");
}

TEST(ConfigYaml, ErrorsNameLineAndColumn) {
  EXPECT_EQ(
      error_of("preset: kitti-2020\nclasses:\n  Car: {metric: iou}\n"),
      "cfg.yaml:3:17: unknown metric \"iou\" (iou_3d, giou_3d, iou_bev, giou_bev, dist_3d, dist_bev, mahalanobis)");
  EXPECT_EQ(error_of("preset: kitti-2020\nclasses:\n  Car: {min_hits: three}\n"),
            "cfg.yaml:3:19: min_hits must be an integer, got \"three\"");
  EXPECT_EQ(error_of("preset: kitti-2020\nclasses:\n  Truck: {}\n"),
            "cfg.yaml:3:3: unknown class \"Truck\" for dataset kitti");
  EXPECT_EQ(error_of("preset: kitti-2020\nclasss: {}\n"),
            "cfg.yaml:2:1: unknown key \"classs\" (preset, dataset, default, classes)");
  EXPECT_EQ(error_of("preset: kitti-1999\n"), "cfg.yaml:1:9: unknown preset \"kitti-1999\"");
  EXPECT_EQ(error_of("classes: {}\n"), "cfg.yaml: needs a preset or a dataset");
  EXPECT_EQ(error_of("preset: [unclosed\n"), "cfg.yaml:2:1: end of sequence flow not found");
  EXPECT_EQ(error_of("- a\n- b\n"), "cfg.yaml: a tracker config must be a YAML map");
}

TEST(ConfigYaml, DuplicateKeysAreRefusedAtEveryLevel) {
  // yaml-cpp keeps both entries, and which one wins differs by level: refuse them all.
  EXPECT_EQ(error_of("preset: kitti-2020\nclasses:\n  Car: {threshold: 0.5, threshold: 0.9}\n"),
            "cfg.yaml:3:25: duplicate key \"threshold\"");
  EXPECT_EQ(error_of("preset: kitti-2020\nclasses: {}\nclasses: {Car: {}}\n"),
            "cfg.yaml:3:1: duplicate key \"classes\"");
  EXPECT_EQ(error_of("dataset: kitti\ndataset: nuscenes\nclasses: {Car: {}}\n"),
            "cfg.yaml:2:1: duplicate key \"dataset\"");
  EXPECT_EQ(error_of("preset: kitti-2020\nclasses:\n  Car: {}\n  car: {}\n"), "cfg.yaml:4:3: duplicate key \"car\"");
  EXPECT_EQ(error_of("preset: kitti-2020\ndefault: {noise: {process_variance: 1, process_variance: 2}}\n"),
            "cfg.yaml:2:40: duplicate key \"process_variance\"");
}

TEST(ConfigYaml, KeysThatAreNotPlainNamesAreBadInput) {
  EXPECT_EQ(error_of("preset: kitti-2020\nclasses: {? [a, b] : {}}\n"),
            "cfg.yaml:2:13: a key must be a plain name, not a list or a map");
  EXPECT_EQ(error_of("{? {x: 1} : 2}\n"), "cfg.yaml:1:4: a key must be a plain name, not a list or a map");
}

TEST(ConfigYaml, ClassesAreValidatedWhenUsedAndNameTheirConfigLine) {
  // kitti-2022's Pedestrian (giou_3d -0.4) cannot take the default's metric: only a run that tracks
  // Pedestrian fails, at the line that set it.
  const Preset p = parse_tracker_config(
      "preset: kitti-2022\ndefault: {metric: iou_3d}\nclasses:\n  Car: {threshold: 0.5}\n", "cfg.yaml");
  EXPECT_NO_THROW((void)select_classes(p, {"Car"}));
  try {
    (void)select_classes(p, {"Car", "Pedestrian"});
    ADD_FAILURE() << "expected a ParseError";
  } catch (const ParseError& e) {
    EXPECT_STREQ(e.what(), "cfg.yaml:2:10: class Pedestrian: threshold for iou_3d must be in (0, 1], got -0.4");
  }
  const Preset q = parse_tracker_config("preset: kitti-2020\nclasses:\n  Car: {threshold: 2}\n", "cfg.yaml");
  try {
    (void)select_classes(q, {});
    ADD_FAILURE() << "expected a ParseError";
  } catch (const ParseError& e) {
    EXPECT_STREQ(e.what(), "cfg.yaml:3:8: class Car: threshold for iou_3d must be in (0, 1], got 2");
  }
  EXPECT_THROW((void)select_classes(q, {"Pedestrian", "pedestrian"}), std::invalid_argument);
}

TEST(ConfigYaml, AFolderIsNotAConfig) {
  try {
    (void)read_tracker_config(std::filesystem::temp_directory_path().string());
    ADD_FAILURE() << "expected a ParseError";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder, not a file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mot3d::io
