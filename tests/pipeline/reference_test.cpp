// Differential test against AB3DMOT's 2020 release: its tracks on PointRCNN Car val, frame by frame.

#include <algorithm>
#include <cstring>
#include <map>
#include <span>

#include <fmt/format.h>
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
  const std::vector<fs::path> folders = {data / "kitti/detection/pointrcnn_Car_val",
                                         data / "kitti/detection/pointrcnn_Pedestrian_val",
                                         data / "kitti/detection/pointrcnn_Cyclist_val"};
  TrackRunOptions options;
  options.classes = preset.classes;
  std::vector<std::string> first;
  std::int64_t first_tracks = 0;
  for (int threads : {1, 2, 3}) {
    const auto seqs = read_detection_folders(folders, kitti_dataset(), std::nullopt, threads);
    options.threads = threads;
    const TrackRunResult r = track_sequences(seqs, options);
    std::vector<std::string> files;
    for (const auto& s : r.sequences) files.push_back(format_kitti_results(s, options.classes));
    if (first.empty()) {
      first = files;
      first_tracks = r.tracks;
    } else {
      EXPECT_EQ(files, first) << threads << " threads";
      EXPECT_EQ(r.tracks, first_tracks) << threads << " threads";
    }
  }
}

// A worker keeps its trackers from sequence to sequence (reset between them), so their gain memo is warm
// with the covariances of earlier sequences: the tracks must be those of a fresh tracker, bit for bit.
TEST(Reference, AResetTrackerTracksEverySequenceAsAFreshOne) {
  MOT3D_REQUIRE_DATA(data);
  for (const char* preset : {"kitti-2020", "kitti-2022"}) {
    for (const char* cls : {"Car", "Pedestrian"}) {
      const auto seqs = read_detection_folders({data / fmt::format("kitti/detection/pointrcnn_{}_val", cls)},
                                               kitti_dataset(), std::nullopt);
      const TrackerConfig config = find_preset(preset)->find(cls)->config;
      Tracker reused(config);
#ifdef NDEBUG
      const std::size_t n = seqs.size();
#else
      const std::size_t n = 4;  // the sanitizer build runs about 50 times slower: a slice, warm all the same
#endif
      for (const SequenceDetections& s : std::span(seqs).first(std::min(n, seqs.size()))) {
        if (s.detections.empty()) continue;
        reused.reset();
        Tracker fresh(config);
        std::size_t k = 0;
        for (int frame = s.detections.front().frame; frame <= s.detections.back().frame; ++frame) {
          std::vector<Detection> dets;
          for (; k < s.detections.size() && s.detections[k].frame == frame; ++k)
            dets.push_back(s.detections[k].detection);
          const auto a = fresh.update(dets);
          const std::vector<Track> want(a.begin(), a.end());
          const auto b = reused.update(dets);
          ASSERT_EQ(b.size(), want.size()) << preset << " " << cls << " " << s.name << " frame " << frame;
          for (std::size_t t = 0; t < want.size(); ++t) {
            ASSERT_EQ(b[t].id, want[t].id);
            ASSERT_EQ(std::memcmp(&b[t].box, &want[t].box, sizeof(Box3D)), 0)
                << preset << " " << cls << " " << s.name << " frame " << frame << " track " << want[t].id;
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace mot3d
