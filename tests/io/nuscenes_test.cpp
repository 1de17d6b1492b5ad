#include "mot3d/io/nuscenes.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "../support/test_support.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d::io {
namespace {

using testing::TempDir;
using testing::write_text;

std::filesystem::path synth_root(const std::filesystem::path& data) { return data / "reference/nuscenes_devkit_synth"; }

// The synthetic dataset root of ../shared/data/reference/nuscenes_devkit_synth (its README): 9 scenes of 39
// samples, 8 of the val split and scene-0697 of train. The figures below were counted with Python's json
// module from the tables themselves.
TEST(NuscenesDataset, ReadsTheSyntheticRoot) {
  MOT3D_REQUIRE_DATA(data);
  const NuscenesDataset d = read_nuscenes_dataset(synth_root(data), "v1.0-trainval");
  ASSERT_EQ(d.scenes.size(), 9u);
  EXPECT_EQ(d.scenes.front().name, "scene-0017");
  EXPECT_EQ(d.scenes[6].name, "scene-0697");
  std::size_t samples = 0;
  for (const NuscenesScene& s : d.scenes) {
    EXPECT_EQ(s.samples.size(), 39u) << s.name;
    samples += s.samples.size();
    for (std::size_t i = 1; i < s.samples.size(); ++i) {
      EXPECT_GT(s.samples[i].timestamp_us, s.samples[i - 1].timestamp_us) << s.name;
    }
  }
  EXPECT_EQ(samples, 351u);
  EXPECT_EQ(d.annotations.size(), 8519u);
  // scene-0017 starts at sample 208aec01..., whose key-frame LIDAR_TOP sample_data has ego pose efd34bad...
  const NuscenesSample& first = d.scenes.front().samples.front();
  EXPECT_EQ(first.token, "208aec0101dc144881ecf50ac878ebdf");
  EXPECT_EQ(first.timestamp_us, 1536221180707081);
  EXPECT_DOUBLE_EQ(first.ego.translation.x(), 1401.875359);
  EXPECT_DOUBLE_EQ(first.ego.translation.y(), 940.216533);
  EXPECT_NEAR(first.ego.rotation.w(), 0.4731213971128453, 1e-12);
  ASSERT_NE(d.find_sample("208aec0101dc144881ecf50ac878ebdf"), nullptr);
  EXPECT_EQ(d.find_sample("nope"), nullptr);
  ASSERT_NE(d.find_scene("scene-0930"), nullptr);
  // The first annotation record: a car of sample 7284a6c2... with 1,582 lidar and 3 radar points.
  const NuscenesSample* s = d.find_sample("7284a6c226e1b792d7a6721b7c1f1f00");
  ASSERT_NE(s, nullptr);
  bool found = false;
  for (const NuscenesAnnotation& a : d.annotations_of(*s)) {
    if (a.token != "4e03c448b9fd4c06c2ce4b5e7b47170f") continue;
    found = true;
    EXPECT_EQ(a.category, "vehicle.car");
    EXPECT_EQ(nuscenes_tracking_class(a.category), "car");
    EXPECT_EQ(a.num_lidar_pts, 1582);
    EXPECT_EQ(a.num_radar_pts, 3);
    EXPECT_EQ(a.attributes, std::vector<std::string>{"vehicle.parked"});
    EXPECT_DOUBLE_EQ(a.translation.z(), 0.937);
    EXPECT_DOUBLE_EQ(a.size.y(), 4.709);  // l
  }
  EXPECT_TRUE(found);
}

TEST(NuscenesDataset, TheValSplitHasEightScenesAndItsTrackingClassesAsCounted) {
  MOT3D_REQUIRE_DATA(data);
  const NuscenesDataset d = read_nuscenes_dataset(synth_root(data), "v1.0-trainval");
  const auto val = scenes_in_split(d, "val");
  ASSERT_EQ(val.size(), 8u);
  std::map<std::string, int> per_class;
  std::size_t samples = 0;
  for (const NuscenesScene* scene : val) {
    EXPECT_NE(scene->name, "scene-0697");
    for (const NuscenesSample& s : scene->samples) {
      ++samples;
      for (const NuscenesAnnotation& a : d.annotations_of(s)) {
        const std::string_view c = nuscenes_tracking_class(a.category);
        if (!c.empty()) ++per_class[std::string(c)];
      }
    }
  }
  EXPECT_EQ(samples, 312u);
  // Strollers, wheelchairs, emergency vehicles and construction vehicles are not tracked.
  const std::map<std::string, int> expected{{"bicycle", 532},     {"bus", 268},    {"car", 2337}, {"motorcycle", 305},
                                            {"pedestrian", 1774}, {"trailer", 78}, {"truck", 442}};
  EXPECT_EQ(per_class, expected);
  EXPECT_EQ(scenes_in_split(d, "train").size(), 1u);
  EXPECT_THROW((void)scenes_in_split(d, "mini_val"), std::invalid_argument);  // a v1.0-mini split
  EXPECT_THROW((void)scenes_in_split(d, "test"), std::invalid_argument);
  EXPECT_THROW((void)scenes_in_split(d, "value"), std::invalid_argument);
}

TEST(NuscenesSplits, AreTheDevkitsThousandScenes) {
  EXPECT_EQ(nuscenes_split_scenes("train").size(), 700u);
  EXPECT_EQ(nuscenes_split_scenes("val").size(), 150u);
  EXPECT_EQ(nuscenes_split_scenes("test").size(), 150u);
  EXPECT_EQ(nuscenes_split_scenes("train_detect").size(), 350u);
  EXPECT_EQ(nuscenes_split_scenes("train_track").size(), 350u);
  EXPECT_EQ(nuscenes_split_scenes("mini_val"), (std::vector<std::string>{"scene-0103", "scene-0916"}));
  EXPECT_EQ(nuscenes_split_scenes("val").front(), "scene-0003");
  EXPECT_EQ(nuscenes_split_scenes("val").back(), "scene-1073");
  std::set<std::string> all;
  for (const char* split : {"train", "val", "test"}) {
    for (const std::string& s : nuscenes_split_scenes(split)) all.insert(s);
  }
  EXPECT_EQ(all.size(), 1000u);
  std::set<std::string> halves;
  for (const char* split : {"train_detect", "train_track"}) {
    for (const std::string& s : nuscenes_split_scenes(split)) halves.insert(s);
  }
  const auto train = nuscenes_split_scenes("train");
  EXPECT_EQ(halves, std::set<std::string>(train.begin(), train.end()));
  EXPECT_THROW((void)nuscenes_split_scenes("trainval"), std::invalid_argument);
  EXPECT_TRUE(nuscenes_split_fits_version("val", "v1.0-trainval"));
  EXPECT_FALSE(nuscenes_split_fits_version("val", "v1.0-mini"));
  EXPECT_TRUE(nuscenes_split_fits_version("mini_val", "v1.0-mini"));
  EXPECT_TRUE(nuscenes_split_fits_version("test", "v1.0-test"));
}

TEST(NuscenesSubmission, ReadsTheSyntheticDetectionAndTrackingSubmissions) {
  MOT3D_REQUIRE_DATA(data);
  const NuscenesDataset d = read_nuscenes_dataset(synth_root(data), "v1.0-trainval");
  const auto det_path = synth_root(data) / "results_det.json";
  const NuscenesSubmission det = read_nuscenes_submission(det_path, NuscenesSubmissionKind::kDetection);
  EXPECT_EQ(det.samples.size(), 312u);
  EXPECT_EQ(det.boxes.size(), 6087u);
  EXPECT_NE(det.meta_json.find("\"use_lidar\""), std::string::npos);
  const NuscenesSubmission trk =
      read_nuscenes_submission(synth_root(data) / "results_trk.json", NuscenesSubmissionKind::kTracking);
  EXPECT_EQ(trk.samples.size(), 312u);
  EXPECT_EQ(trk.boxes.size(), 4668u);
  const auto first = trk.boxes_of("208aec0101dc144881ecf50ac878ebdf");
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first[0].tracking_id, "1");
  EXPECT_EQ(first[0].name, "bicycle");
  EXPECT_DOUBLE_EQ(first[0].score, 0.2835);
  EXPECT_DOUBLE_EQ(first[0].velocity.y(), 0.301);
  const auto val = scenes_in_split(d, "val");
  EXPECT_NO_THROW(check_submission_covers(det, det_path, d, val));
  EXPECT_NO_THROW(check_submission_covers(trk, "results_trk.json", d, val));
  // Against train (scene-0697 only) the first sample is not in the split, and all of 0697's are missing.
  try {
    check_submission_covers(det, det_path, d, scenes_in_split(d, "train"));
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("is not in the split"), std::string::npos) << e.what();
  }
}

TEST(NuscenesFrames, BoxesTurnIntoMot3dsConventionAndBack) {
  // Heading 0.3 rad about z: the length axis points along (cos 0.3, sin 0.3) in global x-y, which is
  // mot3d's BEV (x, z); Box3D's length axis is (cos yaw, -sin yaw), so yaw = -0.3.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(nuscenes_yaw(q), 0.3, 1e-15);
  const Box3D b = box_from_nuscenes({10, 20, 1.5}, {1.9, 4.5, 1.6}, nuscenes_yaw(q));
  EXPECT_DOUBLE_EQ(b.x, 10);
  EXPECT_DOUBLE_EQ(b.z, 20);
  EXPECT_DOUBLE_EQ(b.y, 0.8 - 1.5);  // the bottom face at global z 0.7, y pointing down
  EXPECT_DOUBLE_EQ(b.l, 4.5);
  EXPECT_DOUBLE_EQ(b.w, 1.9);
  EXPECT_NEAR(std::cos(b.yaw), std::cos(0.3), 1e-15);
  EXPECT_NEAR(-std::sin(b.yaw), std::sin(0.3), 1e-15);
  const NuscenesGeometry g = nuscenes_from_box(b);
  EXPECT_NEAR((g.centre - Eigen::Vector3d(10, 20, 1.5)).norm(), 0.0, 1e-12);
  EXPECT_EQ(g.size_wlh, Eigen::Vector3d(1.9, 4.5, 1.6));
  EXPECT_NEAR(g.rotation.angularDistance(q), 0.0, 1e-12);
  // Turned half a turn: the yaw stays in [-pi, pi).
  EXPECT_LT(box_from_nuscenes({0, 0, 0}, {1, 1, 1}, -std::numbers::pi).yaw, std::numbers::pi);
}

/// A minimal dataset root: one scene of two samples, one car annotated in both.
struct MiniRoot {
  TempDir dir;
  std::map<std::string, std::string> tables{
      {"category", R"([{"token": "c1", "name": "vehicle.car"}])"},
      {"attribute", R"([{"token": "a1", "name": "vehicle.moving"}])"},
      {"sensor", R"([{"token": "s1", "channel": "LIDAR_TOP"}, {"token": "s2", "channel": "CAM_FRONT"}])"},
      {"calibrated_sensor", R"([{"token": "k1", "sensor_token": "s1"}, {"token": "k2", "sensor_token": "s2"}])"},
      {"instance", R"([{"token": "i1", "category_token": "c1"}])"},
      {"ego_pose",
       R"([{"token": "e1", "translation": [1, 2, 0], "rotation": [1, 0, 0, 0]},
           {"token": "e2", "translation": [2, 2, 0], "rotation": [1, 0, 0, 0]},
           {"token": "e3", "translation": [9, 9, 0], "rotation": [1, 0, 0, 0]}])"},
      {"sample_data",
       R"([{"token": "d1", "sample_token": "p1", "ego_pose_token": "e1", "calibrated_sensor_token": "k1", "is_key_frame": true},
           {"token": "d3", "sample_token": "p1", "ego_pose_token": "e3", "calibrated_sensor_token": "k2", "is_key_frame": true},
           {"token": "d2", "sample_token": "p2", "ego_pose_token": "e2", "calibrated_sensor_token": "k1", "is_key_frame": true}])"},
      {"sample",
       R"([{"token": "p1", "timestamp": 1000000, "scene_token": "n1", "prev": "", "next": "p2"},
           {"token": "p2", "timestamp": 1500000, "scene_token": "n1", "prev": "p1", "next": ""}])"},
      {"scene", R"([{"token": "n1", "name": "scene-0103", "nbr_samples": 2, "first_sample_token": "p1"}])"},
      {"sample_annotation",
       R"([{"token": "x2", "sample_token": "p2", "instance_token": "i1", "attribute_tokens": ["a1"],
            "translation": [5, 6, 0.8], "size": [1.8, 4.4, 1.5], "rotation": [1, 0, 0, 0], "num_lidar_pts": 10, "num_radar_pts": 0},
           {"token": "x1", "sample_token": "p1", "instance_token": "i1", "attribute_tokens": [],
            "translation": [4, 6, 0.8], "size": [1.8, 4.4, 1.5], "rotation": [1, 0, 0, 0], "num_lidar_pts": 0, "num_radar_pts": 2}])"}};

  std::filesystem::path write() const {
    for (const auto& [name, text] : tables) write_text(dir / fmt::format("v1.0-mini/{}.json", name), text);
    return dir.path();
  }

  /// The ParseError message of reading the root, or "" when it reads.
  std::string error() const {
    try {
      (void)read_nuscenes_dataset(write(), "v1.0-mini");
    } catch (const ParseError& e) {
      return e.what();
    }
    return "";
  }
};

TEST(NuscenesDataset, ReadsAHandMadeRootInSampleOrder) {
  MiniRoot root;
  const NuscenesDataset d = read_nuscenes_dataset(root.write(), "v1.0-mini");
  ASSERT_EQ(d.scenes.size(), 1u);
  ASSERT_EQ(d.scenes[0].samples.size(), 2u);
  EXPECT_EQ(d.scenes[0].samples[1].ego.translation.x(), 2.0);  // the LIDAR_TOP pose, not the camera's
  EXPECT_EQ(d.scenes[0].samples[0].ego.translation.x(), 1.0);
  // Annotations grouped by sample in scene order, though the table lists p2's first.
  ASSERT_EQ(d.annotations_of(d.scenes[0].samples[0]).size(), 1u);
  EXPECT_EQ(d.annotations_of(d.scenes[0].samples[0])[0].token, "x1");
  EXPECT_EQ(d.annotations_of(d.scenes[0].samples[1])[0].token, "x2");
  EXPECT_EQ(scenes_in_split(d, "mini_val").size(), 1u);
}

TEST(NuscenesDataset, RefusesBrokenTablesNamingFileAndPlace) {
  // `reported_in`: the table the error names when it is not the one changed (a scene's sample chain is
  // walked, and checked, from scene.json).
  const auto expect_error = [](const std::string& table, const std::string& text, const std::string& needle,
                               const std::string& reported_in = "") {
    MiniRoot root;
    root.tables[table] = text;
    const std::string e = root.error();
    EXPECT_NE(e.find(needle), std::string::npos) << table << ": " << e;
    EXPECT_NE(e.find(fmt::format("v1.0-mini/{}.json:", reported_in.empty() ? table : reported_in)), std::string::npos)
        << e;
  };
  expect_error("scene", R"([{"token": "n1", "name": "scene-0103", "nbr_samples": 2, "first_sample_token": "p1"})",
               "not a JSON array of records");  // unterminated
  expect_error("scene", R"([{"token": "n1", "name": "scene-0103", "nbr_samples": 3, "first_sample_token": "p1"}])",
               "nbr_samples 3");
  expect_error("scene", R"([{"token": "n1", "name": "scene-0103", "first_sample_token": "p1"}])",
               "missing field 'nbr_samples'");
  expect_error("scene", R"([{"token": "n1", "name": "scene-0103", "nbr_samples": 2, "first_sample_token": "p9"}])",
               "'p9' is not in the dataset");
  expect_error("sample",
               R"([{"token": "p1", "timestamp": 1000000, "scene_token": "n1", "next": "p2"},
                   {"token": "p2", "timestamp": 1500000, "scene_token": "n1", "next": "p1"}])",
               "loop back", "scene");
  expect_error("sample",
               R"([{"token": "p1", "timestamp": 1000000, "scene_token": "n1", "next": "p2"},
                   {"token": "p2", "timestamp": 900000, "scene_token": "n1", "next": ""}])",
               "not later", "scene");
  expect_error(
      "sample_data",
      R"([{"token": "d1", "sample_token": "p1", "ego_pose_token": "e1", "calibrated_sensor_token": "k1", "is_key_frame": true}])",
      "has no key-frame LIDAR_TOP", "scene");
  expect_error("ego_pose", R"([{"token": "e1", "translation": [1, 2, 0], "rotation": [1, 0, 0, 0.1]}])",
               "not a unit quaternion");
  expect_error("ego_pose", R"([{"token": "e1", "translation": [1, 2], "rotation": [1, 0, 0, 0]}])",
               "expected 3 numbers, got 2");
  expect_error("sample_annotation",
               R"([{"token": "x1", "sample_token": "p1", "instance_token": "i1", "attribute_tokens": [],
                    "translation": [4, 6, 0.8], "size": [1.8, -4.4, 1.5], "rotation": [1, 0, 0, 0], "num_lidar_pts": 0, "num_radar_pts": 2}])",
               "negative size");
  expect_error("sample_annotation",
               R"([{"token": "x1", "sample_token": "p1", "instance_token": "i7", "attribute_tokens": [],
                    "translation": [4, 6, 0.8], "size": [1.8, 4.4, 1.5], "rotation": [1, 0, 0, 0], "num_lidar_pts": 0, "num_radar_pts": 2}])",
               "instance_token 'i7'");
  expect_error("instance", "{}", "not a JSON array of records");
  // A missing table is named.
  MiniRoot root;
  const auto path = root.write();
  std::filesystem::remove(path / "v1.0-mini/instance.json");
  try {
    (void)read_nuscenes_dataset(path, "v1.0-mini");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("v1.0-mini/instance.json: no such file"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)read_nuscenes_dataset(path, "v1.0-trainval"), ParseError);  // no such version folder
}

TEST(NuscenesDataset, AMalformedTableIsReportedAtItsLineAndColumn) {
  MiniRoot root;
  root.tables["sample"] = "[{\"token\": \"p1\", \"timestamp\": 1000000,\n  \"scene_token\": \"n1\", \"next\": tru}]";
  const std::string e = root.error();
  EXPECT_NE(e.find("v1.0-mini/sample.json:2:"), std::string::npos) << e;
}

// Review 3, items 1 and 2: Python's json.load refuses a second value after the first ("Extra data") and
// keeps the last of a duplicated key; a reader that stops at the first value or takes the first key scores
// another file than the devkit does. Both are refused, naming the file, the place and the key.
TEST(NuscenesDataset, RefusesContentAfterTheTableAndDuplicateKeys) {
  {
    MiniRoot root;
    root.tables["sample_annotation"] += "\n[{\"token\": \"x9\"}]";  // a second table after the first
    const std::string e = root.error();
    EXPECT_NE(e.find("v1.0-mini/sample_annotation.json:5:"), std::string::npos) << e;
    EXPECT_NE(e.find("unexpected content after the JSON value"), std::string::npos) << e;
  }
  {
    MiniRoot root;
    root.tables["scene"] += "{}";
    EXPECT_NE(root.error().find("v1.0-mini/scene.json:1:"), std::string::npos) << root.error();
  }
  {
    MiniRoot root;  // whitespace after the value is fine
    root.tables["scene"] += "\n\n  \t\n";
    EXPECT_EQ(root.error(), "");
  }
  {
    MiniRoot root;
    root.tables["sample_annotation"] =
        R"([{"token": "x1", "sample_token": "p1", "instance_token": "i1", "attribute_tokens": [],
            "translation": [4, 6, 0.8], "size": [1.8, 4.4, 1.5], "rotation": [1, 0, 0, 0], "num_lidar_pts": 0,
            "num_radar_pts": 2, "translation": [40, 60, 0.8]}])";
    const std::string e = root.error();
    EXPECT_NE(e.find("v1.0-mini/sample_annotation.json:"), std::string::npos) << e;
    EXPECT_NE(e.find("record 0: key 'translation' is given twice"), std::string::npos) << e;
  }
  {
    MiniRoot root;  // a key the reader does not use, given twice, is refused all the same
    root.tables["sample_annotation"] =
        R"([{"token": "x1", "sample_token": "p1", "instance_token": "i1", "attribute_tokens": [], "prev": "",
            "translation": [4, 6, 0.8], "size": [1.8, 4.4, 1.5], "rotation": [1, 0, 0, 0], "num_lidar_pts": 0,
            "num_radar_pts": 2, "prev": "x0"}])";
    EXPECT_NE(root.error().find("record 0: key 'prev' is given twice"), std::string::npos) << root.error();
  }
  {
    MiniRoot root;  // every field is still required
    root.tables["sample_annotation"] =
        R"([{"token": "x1", "sample_token": "p1", "instance_token": "i1", "attribute_tokens": [],
            "translation": [4, 6, 0.8], "size": [1.8, 4.4, 1.5], "num_lidar_pts": 0, "num_radar_pts": 2}])";
    EXPECT_NE(root.error().find("record 0: missing field 'rotation'"), std::string::npos) << root.error();
  }
}

/// A submission file around the given box JSON (one sample, "p1").
std::string submission(const std::string& boxes) {
  return fmt::format(R"({{"meta": {{"use_lidar": true}}, "results": {{"p1": [{}]}}}})", boxes);
}

std::string trk_box(const std::string& name = "car",
                    const std::string& size = "[1.8, 4.4, 1.5]",
                    const std::string& rotation = "[1, 0, 0, 0]") {
  return fmt::format(R"({{"sample_token": "p1", "translation": [4, 6, 0.8], "size": {}, "rotation": {},
      "velocity": [1, 0], "tracking_id": 7, "tracking_name": "{}", "tracking_score": 0.5}})",
                     size, rotation, name);
}

TEST(NuscenesSubmission, RefusesBadSubmissionsNamingThePlace) {
  TempDir dir;
  const auto error_of = [&](const std::string& text, NuscenesSubmissionKind kind = NuscenesSubmissionKind::kTracking) {
    write_text(dir / "s.json", text);
    try {
      (void)read_nuscenes_submission(dir / "s.json", kind);
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const NuscenesSubmission ok = [&] {
    write_text(dir / "ok.json", submission(trk_box()));
    return read_nuscenes_submission(dir / "ok.json", NuscenesSubmissionKind::kTracking);
  }();
  ASSERT_EQ(ok.boxes.size(), 1u);
  EXPECT_EQ(ok.boxes[0].tracking_id, "7");  // integer IDs are taken as their decimal text
  EXPECT_NE(error_of(submission(trk_box("tank"))).find("unknown tracking_name 'tank'"), std::string::npos);
  EXPECT_NE(error_of(submission(trk_box()), NuscenesSubmissionKind::kDetection).find("detection_name"),
            std::string::npos);
  EXPECT_NE(error_of(submission(trk_box("car", "[1.8, -4.4, 1.5]"))).find("negative size"), std::string::npos);
  EXPECT_NE(error_of(submission(trk_box("car", "[1.8, 4.4, 1.5]", "[2, 0, 0, 0]"))).find("not a unit quaternion"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"meta": {}})").find("no 'results'"), std::string::npos);
  EXPECT_NE(error_of(R"({"results": {}})").find("no 'meta'"), std::string::npos);
  EXPECT_NE(error_of("{\"meta\": {},\n \"results\": {\"p1\": [1, }}").find("s.json:2:"), std::string::npos);
  EXPECT_NE(error_of(R"({"meta": {}, "results": {"p1": [], "p1": []}})").find("listed twice"), std::string::npos);
  EXPECT_NE(
      error_of(fmt::format(R"({{"meta": {{}}, "results": {{"p2": [{}]}}}})", trk_box())).find("under sample 'p2'"),
      std::string::npos);
  std::string many;
  for (std::size_t i = 0; i <= kNuscenesMaxBoxesPerSample; ++i) many += fmt::format("{}{}", i ? "," : "", trk_box());
  EXPECT_NE(error_of(submission(many)).find("has 501 boxes"), std::string::npos);
  std::string no_score = trk_box();
  no_score.replace(no_score.find("\"tracking_score\""), 16, "\"score\"");
  EXPECT_NE(error_of(submission(no_score)).find("missing field 'tracking_score'"), std::string::npos);
}

TEST(NuscenesSubmission, RefusesContentAfterTheSubmissionAndDuplicateKeys) {
  TempDir dir;
  const auto error_of = [&](const std::string& text) {
    write_text(dir / "s.json", text);
    try {
      (void)read_nuscenes_submission(dir / "s.json", NuscenesSubmissionKind::kTracking);
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of(submission(trk_box()) + "\n"), "");
  const std::string e = error_of(submission(trk_box()) + "\n" + submission(trk_box()));
  EXPECT_NE(e.find("s.json:3:1: unexpected content after the JSON value"), std::string::npos) << e;
  // A root whose brackets do not close where the file ends is refused by the parser itself.
  for (const std::string& tail : {std::string(" [{\"token\":\"x\"}]"), std::string("]")}) {
    EXPECT_NE(error_of(submission(trk_box()) + tail).find("s.json:"), std::string::npos) << tail;
  }
  std::string twice = trk_box();
  twice.replace(twice.find("\"tracking_score\""), 0, R"("translation": [40, 60, 0.8], )");
  EXPECT_NE(error_of(submission(twice)).find("box 0: key 'translation' is given twice"), std::string::npos)
      << error_of(submission(twice));
  std::string unknown = trk_box();  // a key the reader does not use counts too
  unknown.replace(unknown.find("\"tracking_score\""), 0, R"("extra": 1, "extra": 2, )");
  EXPECT_NE(error_of(submission(unknown)).find("box 0: key 'extra' is given twice"), std::string::npos)
      << error_of(submission(unknown));
  std::string escaped = trk_box();  // the same key spelled with an escape is the same key
  escaped.replace(escaped.find("\"tracking_score\""), 0, R"("\u0074ranslation": [40, 60, 0.8], )");
  EXPECT_NE(error_of(submission(escaped)).find("key 'translation' is given twice"), std::string::npos)
      << error_of(submission(escaped));
  EXPECT_NE(error_of(R"({"meta": {}, "results": {}, "meta": {}})").find("key 'meta' is given twice"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"meta": {}, "results": {}, "results": {}})").find("key 'results' is given twice"),
            std::string::npos);
}

// Review 3, item 17: tracking never uses the velocity, and a submission made from ground truth has NaN
// velocities (the devkit writes them as Python's json does, NaN): tracking submissions take them, detection
// submissions (whose velocities a tracker may use) do not.
TEST(NuscenesSubmission, TrackingSubmissionsTakeNanVelocities) {
  TempDir dir;
  std::string box = trk_box();
  box.replace(box.find("[1, 0]"), 6, "[NaN, NaN]");
  write_text(dir / "t.json", submission(box));
  const NuscenesSubmission t = read_nuscenes_submission(dir / "t.json", NuscenesSubmissionKind::kTracking);
  ASSERT_EQ(t.boxes.size(), 1u);
  EXPECT_TRUE(std::isnan(t.boxes[0].velocity.x()));
  EXPECT_TRUE(std::isnan(t.boxes[0].velocity.y()));
  std::string det = box;
  det.replace(det.find("\"tracking_id\": 7, "), 19, "");
  det.replace(det.find("tracking_name"), 13, "detection_name");
  det.replace(det.find("tracking_score"), 14, "detection_score");
  write_text(dir / "d.json", submission(det));
  EXPECT_THROW((void)read_nuscenes_submission(dir / "d.json", NuscenesSubmissionKind::kDetection), ParseError);
  std::string inf = trk_box();
  inf.replace(inf.find("[1, 0]"), 6, "[Infinity, 0]");
  write_text(dir / "i.json", submission(inf));
  EXPECT_THROW((void)read_nuscenes_submission(dir / "i.json", NuscenesSubmissionKind::kTracking), ParseError);
}

TEST(NuscenesSubmission, MustCoverTheSplitExactly) {
  MiniRoot root;
  const NuscenesDataset d = read_nuscenes_dataset(root.write(), "v1.0-mini");
  TempDir dir;
  write_text(dir / "s.json", submission(trk_box()));  // p1 only
  const NuscenesSubmission s = read_nuscenes_submission(dir / "s.json", NuscenesSubmissionKind::kTracking);
  try {
    check_submission_covers(s, dir / "s.json", d, scenes_in_split(d, "mini_val"));
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("misses 1 of the split's 2 samples (the first: 'p2' of scene-0103)"),
              std::string::npos)
        << e.what();
  }
  write_text(dir / "t.json", R"({"meta": {}, "results": {"p1": [], "p2": [], "q9": []}})");
  try {
    check_submission_covers(read_nuscenes_submission(dir / "t.json", NuscenesSubmissionKind::kTracking), dir / "t.json",
                            d, scenes_in_split(d, "mini_val"));
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("sample 'q9' is not in the dataset"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mot3d::io
