#include "mot3d/pipeline/track_sequences.hpp"

#include <mutex>
#include <set>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mot3d/io/parse_error.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "test_support.hpp"

namespace mot3d {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::write_text;

constexpr auto det_line = testing::detection_line;

TEST(TrackSequences, MergesFoldersAndNumbersIdsAcrossSequencesAndClasses) {
  TempDir dir;
  std::string cars_a, cars_b, peds_a;
  for (int f = 0; f < 6; ++f) {
    cars_a += det_line(f, 2, 0, 10 + f) + det_line(f, 2, 8, 30 - f);
    cars_b += det_line(f, 2, -5, 12);
    peds_a += det_line(f, 1, 3, 5 + 0.1 * f);
  }
  write_text(dir / "car/0000.txt", cars_a);
  write_text(dir / "car/0001.txt", cars_b);
  write_text(dir / "ped/0000.txt", peds_a);
  const auto seqs = read_detection_folders({dir / "car", dir / "ped"}, kitti_dataset(), std::nullopt);
  ASSERT_EQ(seqs.size(), 2u);
  EXPECT_EQ(seqs[0].detections.size(), 18u);
  TrackRunOptions options;
  options.classes = {*find_preset("kitti-2020")->find("Car"), *find_preset("kitti-2020")->find("Pedestrian")};
  const TrackRunResult r = track_sequences(seqs, options);
  EXPECT_EQ(r.frames, 12);
  EXPECT_EQ(r.tracks, 4);
  // Sequence 0000: cars 1, 2 then the pedestrian 3; sequence 0001: its car 4.
  std::set<std::pair<int, std::int64_t>> class_ids;
  for (const auto& o : r.sequences[0].objects) class_ids.emplace(o.class_index, o.id);
  EXPECT_EQ(class_ids, (std::set<std::pair<int, std::int64_t>>{{0, 1}, {0, 2}, {1, 3}}));
  for (const auto& o : r.sequences[1].objects) EXPECT_EQ(o.id, 4);
  const std::string text = format_kitti_results(r.sequences[0], options.classes);
  EXPECT_NE(text.find(" Pedestrian 0 0 "), std::string::npos);
}

TEST(TrackSequences, TheReleasingRunFreesEachSequencesDetectionsAndTracksTheSame) {
  // KITTI val Car, every sequence, on one thread and on two: the same rows and IDs as track_sequences,
  // every detection list emptied, the names kept.
  MOT3D_REQUIRE_DATA(data);
  const auto read = [&] {
    return read_detection_folders({data / "kitti/detection/pointrcnn_Car_val"}, kitti_dataset(), std::nullopt);
  };
  const std::vector<SequenceDetections> kept = read();
  TrackRunOptions options;
  options.classes = {*find_preset("kitti-2020")->find("Car")};
  const TrackRunResult expected = track_sequences(kept, options);
  for (const int threads : {1, 2}) {
    options.threads = threads;
    std::vector<SequenceDetections> consumed = read();
    const TrackRunResult got = track_sequences_releasing(consumed, options);
    ASSERT_EQ(got.sequences.size(), expected.sequences.size());
    EXPECT_EQ(got.tracks, expected.tracks);
    EXPECT_EQ(got.frames, expected.frames);
    for (std::size_t i = 0; i < consumed.size(); ++i) {
      EXPECT_TRUE(consumed[i].detections.empty()) << i;
      EXPECT_EQ(consumed[i].name, kept[i].name);
      EXPECT_EQ(format_kitti_results(got.sequences[i], options.classes),
                format_kitti_results(expected.sequences[i], options.classes))
          << kept[i].name;
    }
  }
}

TEST(TrackSequences, TheRunThatReadsAsItTracksTracksAndTalliesTheSame) {
  // KITTI val Car, every sequence read on the worker that tracks it, on one thread and on two: the rows and
  // IDs of track_sequences over the folder read first, each sequence seen once, and a tally whose warnings
  // are setting_warnings' over all the detections (a score_floor below every score: "drops none", with the
  // count and the score range of them all).
  MOT3D_REQUIRE_DATA(data);
  const std::vector<fs::path> folders = {data / "kitti/detection/pointrcnn_Car_val"};
  const std::vector<SequenceDetections> all = read_detection_folders(folders, kitti_dataset(), std::nullopt);
  const Preset& preset = *find_preset("kitti-2020");
  TrackRunOptions options;
  options.classes = {*preset.find("Car")};
  options.classes[0].config.score_floor = -1000.0;
  const TrackRunResult expected = track_sequences(all, options);
  const std::vector<std::string> warnings = setting_warnings(all, options.classes, preset);
  ASSERT_FALSE(warnings.empty());
  const std::vector<DetectionSource> sources = list_detection_folders(folders, std::nullopt);
  ASSERT_EQ(sources.size(), all.size());
  std::vector<std::uintmax_t> bytes;
  for (const DetectionSource& d : sources) bytes.push_back(d.bytes);
  for (const int threads : {1, 2}) {
    options.threads = threads;
    std::vector<DetectionTally> tallies(sources.size());
    std::vector<int> seen(sources.size(), 0);
    const TrackRunResult got = track_sequences_as_read(
        sources.size(), bytes, [&](std::size_t i) { return read_detection_source(sources[i], kitti_dataset()); },
        [&](std::size_t i, const SequenceDetections& s) {
          ++seen[i];
          EXPECT_EQ(s.detections.size(), all[i].detections.size());
          tallies[i].add(s, options.classes);
        },
        options);
    EXPECT_EQ(seen, std::vector<int>(sources.size(), 1));
    ASSERT_EQ(got.sequences.size(), expected.sequences.size());
    EXPECT_EQ(got.tracks, expected.tracks);
    EXPECT_EQ(got.frames, expected.frames);
    EXPECT_GT(got.tracking_seconds, 0.0);
    for (std::size_t i = 0; i < all.size(); ++i) {
      EXPECT_EQ(format_kitti_results(got.sequences[i], options.classes),
                format_kitti_results(expected.sequences[i], options.classes))
          << all[i].name;
    }
    DetectionTally tally;
    for (std::size_t i = tallies.size(); i-- > 0;) tally.merge(tallies[i]);  // any order
    EXPECT_EQ(setting_warnings(tally, options.classes, preset), warnings) << threads;
  }
}

TEST(TrackSequences, FinalGetsEachSequenceOnceWithItsRunWideIds) {
  // KITTI val Car and Pedestrian, in both ID orders, on one thread and on two: `final` sees each sequence
  // once, its rows already numbered as track_sequences numbers them, and (sequence-major) only once every
  // sequence before it is tracked, which a sequence's final finds by its `seen` having been called for
  // all of them. Emptying the rows in `final` keeps the run's counts.
  MOT3D_REQUIRE_DATA(data);
  const std::vector<fs::path> folders = {data / "kitti/detection/pointrcnn_Car_val",
                                         data / "kitti/detection/pointrcnn_Pedestrian_val"};
  const std::vector<SequenceDetections> all = read_detection_folders(folders, kitti_dataset(), std::nullopt);
  const std::vector<DetectionSource> sources = list_detection_folders(folders, std::nullopt);
  ASSERT_EQ(sources.size(), all.size());
  std::vector<std::uintmax_t> bytes;
  for (const DetectionSource& d : sources) bytes.push_back(d.bytes);
  const Preset& preset = *find_preset("kitti-2020");
  TrackRunOptions options;
  options.classes = {*preset.find("Car"), *preset.find("Pedestrian")};
  for (const IdOrder order : {IdOrder::kSequenceMajor, IdOrder::kClassMajor}) {
    options.id_order = order;
    options.threads = 1;
    const TrackRunResult expected = track_sequences(all, options);
    for (const int threads : {1, 2}) {
      options.threads = threads;
      std::mutex mutex;
      std::vector<int> seen(all.size(), 0), finals(all.size(), 0);
      std::vector<std::string> texts(all.size());
      std::vector<int> early_finals(all.size(), 0);  // finals called before some earlier sequence was read
      const TrackRunResult got = track_sequences_as_read(
          sources.size(), bytes, [&](std::size_t i) { return read_detection_source(sources[i], kitti_dataset()); },
          [&](std::size_t i, const SequenceDetections&) {
            const std::lock_guard lock(mutex);
            ++seen[i];
          },
          options,
          [&](std::size_t i, SequenceTracks& tracks) {
            const std::string text = format_kitti_results(tracks, options.classes);
            const std::lock_guard lock(mutex);
            ++finals[i];
            texts[i] = text;
            for (std::size_t j = 0; j <= i; ++j) early_finals[i] += seen[j] == 0 ? 1 : 0;
            if (i % 2 == 1) tracks.objects.clear();  // written and dropped, as the CLI's writer does
          });
      const std::string what =
          fmt::format("{} thread(s), {}", threads, order == IdOrder::kClassMajor ? "class-major" : "sequence-major");
      EXPECT_EQ(finals, std::vector<int>(all.size(), 1)) << what;
      EXPECT_EQ(early_finals, std::vector<int>(all.size(), 0)) << what;
      EXPECT_EQ(got.tracks, expected.tracks) << what;
      EXPECT_EQ(got.frames, expected.frames) << what;
      for (std::size_t i = 0; i < all.size(); ++i) {
        EXPECT_EQ(texts[i], format_kitti_results(expected.sequences[i], options.classes)) << what << " " << all[i].name;
        EXPECT_EQ(got.sequences[i].ids_used, expected.sequences[i].ids_used) << what << " " << all[i].name;
        EXPECT_EQ(got.sequences[i].objects.empty(), i % 2 == 1 || expected.sequences[i].objects.empty()) << what;
      }
    }
  }
}

TEST(TrackSequences, TheRunThatReadsAsItTracksReportsTheFirstSequencesError) {
  // Sequences 0001 and 0003 hold bad lines; 0002 is fine. Whatever the thread count and the order of work
  // (the bad files are the largest), the error is 0001's, and nothing of the run is returned.
  TempDir dir;
  write_text(dir / "d/0001.txt", det_line(0, 2, 0, 10) + "0,2,bad\n" + det_line(1, 2, 0, 10) + det_line(2, 2, 0, 10));
  write_text(dir / "d/0002.txt", det_line(0, 2, 0, 10));
  write_text(dir / "d/0003.txt", det_line(3, 2, 0, 10) + det_line(1, 2, 0, 10) + det_line(4, 2, 0, 10));
  const std::vector<DetectionSource> sources = list_detection_folders({dir / "d"}, std::nullopt);
  ASSERT_EQ(sources.size(), 3u);
  std::vector<std::uintmax_t> bytes;
  for (const DetectionSource& d : sources) bytes.push_back(d.bytes);
  TrackRunOptions options;
  options.classes = {*find_preset("kitti-2020")->find("Car")};
  for (const int threads : {1, 2}) {
    options.threads = threads;
    try {
      (void)track_sequences_as_read(
          sources.size(), bytes, [&](std::size_t i) { return read_detection_source(sources[i], kitti_dataset()); },
          [](std::size_t, const SequenceDetections&) {}, options);
      FAIL() << "no error";
    } catch (const io::ParseError& e) {
      EXPECT_EQ(e.file(), (dir / "d/0001.txt").string());
      EXPECT_EQ(e.line(), 2);
    }
  }
  EXPECT_THROW((void)track_sequences_as_read(
                   2, bytes, [](std::size_t) { return SequenceDetections(); },
                   [](std::size_t, const SequenceDetections&) {}, options),
               std::invalid_argument);  // two sequences, three weights
}

TEST(TrackSequences, FramesWithoutDetectionsAreTracked) {
  TempDir dir;
  write_text(dir / "d/0003.txt", det_line(5, 2, 0, 10) + det_line(9, 2, 0, 10));
  const auto seqs = read_detection_folders({dir / "d"}, kitti_dataset(), std::nullopt);
  TrackRunOptions options;
  options.classes = {*find_preset("kitti-2020")->find("Car")};
  const TrackRunResult r = track_sequences(seqs, options);
  EXPECT_EQ(r.sequences[0].first_frame, 5);
  EXPECT_EQ(r.sequences[0].frames, 5);
  // Frame 5: the first track (warm-up); frame 6: it coasts; frame 7: dead; frame 9: a second track is born.
  std::vector<std::pair<int, std::int64_t>> rows;
  for (const auto& o : r.sequences[0].objects) rows.emplace_back(o.frame, o.id);
  EXPECT_EQ(rows, (std::vector<std::pair<int, std::int64_t>>{{5, 1}, {6, 1}}));
}

TEST(TrackSequences, EachClassStartsAtItsOwnFirstDetectionAsInAOneClassRun) {
  // Cars from frame 0, one pedestrian from frame 10. The pedestrian's tracker must count its frames from 10,
  // so the warm-up rule (report while frame_count <= min_hits) shows it at once, as a pedestrian-only run does.
  TempDir dir;
  std::string cars, peds;
  for (int f = 0; f < 14; ++f) cars += det_line(f, 2, 0, 10 + f);
  for (int f = 10; f < 14; ++f) peds += det_line(f, 1, 3, 5 + 0.1 * f);
  write_text(dir / "car/0000.txt", cars);
  write_text(dir / "ped/0000.txt", peds);
  const ClassConfig& car = *find_preset("kitti-2020")->find("Car");
  const ClassConfig& ped = *find_preset("kitti-2020")->find("Pedestrian");
  const auto pedestrian_frames = [](const TrackRunResult& r, int class_index) {
    std::vector<int> frames;
    for (const auto& o : r.sequences[0].objects) {
      if (o.class_index == class_index) frames.push_back(o.frame);
    }
    return frames;
  };
  TrackRunOptions both;
  both.classes = {car, ped};
  const TrackRunResult together =
      track_sequences(read_detection_folders({dir / "car", dir / "ped"}, kitti_dataset(), std::nullopt), both);
  TrackRunOptions alone;
  alone.classes = {ped};
  const TrackRunResult by_itself =
      track_sequences(read_detection_folders({dir / "ped"}, kitti_dataset(), std::nullopt), alone);
  EXPECT_EQ(pedestrian_frames(together, 1), (std::vector<int>{10, 11, 12, 13}));
  EXPECT_EQ(pedestrian_frames(together, 1), pedestrian_frames(by_itself, 0));
  EXPECT_EQ(together.sequences[0].first_frame, 0);
  EXPECT_EQ(together.sequences[0].frames, 14);
}

TEST(TrackSequences, EmptyFileGivesAnEmptyResult) {
  TempDir dir;
  write_text(dir / "d/0000.txt", "");
  const auto seqs = read_detection_folders({dir / "d"}, kitti_dataset(), std::nullopt);
  TrackRunOptions options;
  options.classes = find_preset("kitti-2020")->classes;
  const TrackRunResult r = track_sequences(seqs, options);
  write_kitti_results(r, options.classes, dir / "out");
  EXPECT_EQ(testing::read_text(dir / "out/data/0000.txt"), "");
  EXPECT_EQ(r.frames, 0);
}

TEST(TrackSequences, SeqmapSelectsSequencesAndChecksRanges) {
  TempDir dir;
  write_text(dir / "d/0000.txt", det_line(0, 2, 0, 10));
  write_text(dir / "d/0001.txt", det_line(50, 2, 0, 10));
  const std::vector<io::SeqmapEntry> only0{{"0000", 0, 10}};
  EXPECT_EQ(read_detection_folders({dir / "d"}, kitti_dataset(), only0).size(), 1u);
  const std::vector<io::SeqmapEntry> short1{{"0001", 0, 10}};
  try {
    (void)read_detection_folders({dir / "d"}, kitti_dataset(), short1);
    FAIL();
  } catch (const io::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 50 is outside the seqmap's range 0..9 for sequence 0001"),
              std::string::npos);
  }
  const std::vector<io::SeqmapEntry> missing{{"0042", 0, 10}};
  EXPECT_THROW((void)read_detection_folders({dir / "d"}, kitti_dataset(), missing), io::ParseError);
  EXPECT_THROW((void)read_detection_folders({dir / "nothing"}, kitti_dataset(), std::nullopt), io::ParseError);
}

TEST(TrackSequences, RejectsBadOptions) {
  TrackRunOptions options;
  EXPECT_THROW((void)track_sequences({}, options), std::invalid_argument);
  options.classes = find_preset("kitti-2020")->classes;
  options.threads = 0;
  EXPECT_THROW((void)track_sequences({}, options), std::invalid_argument);
}

TEST(TrackSequences, OfflineSmoothingMovesTheCentresAndNothingElse) {
  // A car driving along z seen with a +-0.4 m zig-zag along x: smoothed, the same rows (frames, IDs,
  // sizes, scores) with centres much nearer the true line x = 0, the last frame's unchanged.
  TempDir dir;
  std::string text;
  for (int f = 0; f < 30; ++f) text += det_line(f, 2, f % 2 == 0 ? 0.4 : -0.4, 20.0 + f);
  write_text(dir / "d/0000.txt", text);
  auto seqs = read_detection_folders({dir / "d"}, kitti_dataset(), std::nullopt);
  TrackRunOptions options;
  options.classes = {*find_preset("kitti-2020")->find("Car")};
  const TrackRunResult plain = track_sequences(seqs, options);
  options.classes[0].config.offline_smoothing = true;
  const TrackRunResult smoothed = track_sequences(seqs, options);
  const auto& a = plain.sequences[0].objects;
  const auto& b = smoothed.sequences[0].objects;
  ASSERT_EQ(a.size(), b.size());
  double error_plain = 0.0, error_smoothed = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].frame, b[k].frame);
    EXPECT_EQ(a[k].id, b[k].id);
    EXPECT_EQ(a[k].box.l, b[k].box.l);
    EXPECT_EQ(a[k].score, b[k].score);
    if (a[k].frame >= 5 && a[k].frame < 25) {
      error_plain += std::abs(a[k].box.x);
      error_smoothed += std::abs(b[k].box.x);
    }
  }
  EXPECT_LT(error_smoothed, 0.5 * error_plain);
  EXPECT_NEAR(a.back().box.x, b.back().box.x, 1e-9);
  // The 2022 release's centre motion is no motion model the smoother knows.
  seqs[0].centre_motion.resize(30);
  EXPECT_THROW((void)track_sequences(seqs, options), std::invalid_argument);
}

}  // namespace
}  // namespace mot3d
