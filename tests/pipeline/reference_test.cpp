// Differential test against AB3DMOT's 2020 release: its tracks on PointRCNN Car val, frame by frame.

#include <algorithm>
#include <map>

#include <gtest/gtest.h>

#include "mot3d/io/kitti_tracking.hpp"
#include "mot3d/pipeline/track_sequences.hpp"
#include "test_support.hpp"

namespace mot3d {
namespace {

namespace fs = std::filesystem;

std::map<int, std::vector<io::KittiObject>> by_frame(std::vector<io::KittiObject> objs) {
  std::map<int, std::vector<io::KittiObject>> out;
  for (auto& o : objs) out[o.frame].push_back(std::move(o));
  for (auto& [f, v] : out) {
    std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.track_id < b.track_id; });
  }
  return out;
}

TEST(Reference, Kitti2020PresetReproducesAB3DMOTOnCarVal) {
  MOT3D_REQUIRE_DATA(data);
  const Preset& preset = *find_preset("kitti-2020");
  const auto seqs = read_detection_folders({data / "kitti/detection/pointrcnn_Car_val"}, kitti_dataset(), std::nullopt);
  ASSERT_EQ(seqs.size(), 21u);
  TrackRunOptions options;
  options.classes = {*preset.find("Car")};
  const TrackRunResult result = track_sequences(seqs, options);
  std::size_t rows = 0;
  for (const SequenceTracks& s : result.sequences) {
    SCOPED_TRACE("sequence " + s.name);
    const auto ours = by_frame(io::parse_kitti_tracking(format_kitti_results(s, options.classes), s.name));
    const auto ref =
        by_frame(io::read_kitti_tracking((data / "reference/ab3dmot_2020_car_val/data" / (s.name + ".txt")).string()));
    ASSERT_EQ(ours.size(), ref.size());
    for (const auto& [frame, expected] : ref) {
      ASSERT_TRUE(ours.contains(frame)) << "frame " << frame;
      const auto& got = ours.at(frame);
      ASSERT_EQ(got.size(), expected.size()) << "frame " << frame;
      for (std::size_t k = 0; k < got.size(); ++k) {
        const io::KittiObject& a = got[k];
        const io::KittiObject& b = expected[k];
        ASSERT_EQ(a.track_id, b.track_id) << "frame " << frame;
        EXPECT_EQ(a.type, b.type);
        EXPECT_EQ(a.alpha, b.alpha);
        EXPECT_EQ(a.bbox_2d, b.bbox_2d);
        EXPECT_EQ(a.score, b.score);
        for (const auto& [x, y] : {std::pair{a.box.h, b.box.h},
                                   {a.box.w, b.box.w},
                                   {a.box.l, b.box.l},
                                   {a.box.x, b.box.x},
                                   {a.box.y, b.box.y},
                                   {a.box.z, b.box.z},
                                   {a.box.yaw, b.box.yaw}}) {
          EXPECT_NEAR(x, y, 1e-4) << "frame " << frame << " id " << a.track_id;
        }
        ++rows;
      }
    }
  }
  EXPECT_EQ(rows, 36398u);
}

TEST(Reference, OutputIsByteIdenticalForAnyThreadCount) {
  MOT3D_REQUIRE_DATA(data);
  const Preset& preset = *find_preset("kitti-2020");
  const auto seqs = read_detection_folders(
      {data / "kitti/detection/pointrcnn_Car_val", data / "kitti/detection/pointrcnn_Pedestrian_val",
       data / "kitti/detection/pointrcnn_Cyclist_val"},
      kitti_dataset(), std::nullopt);
  TrackRunOptions options;
  options.classes = preset.classes;
  std::vector<std::string> first;
  for (int threads : {1, 2, 3}) {
    options.threads = threads;
    const TrackRunResult r = track_sequences(seqs, options);
    std::vector<std::string> files;
    for (const auto& s : r.sequences) files.push_back(format_kitti_results(s, options.classes));
    if (first.empty()) {
      first = files;
    } else {
      EXPECT_EQ(files, first) << threads << " threads";
    }
  }
}

}  // namespace
}  // namespace mot3d
