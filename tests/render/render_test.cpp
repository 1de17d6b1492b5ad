// Pictures of the tracks: the projection into the camera, the bird's-eye view's frame, the calib reader,
// the canvas, and mot3d render's pipeline on real KITTI data.

#include <cmath>
#include <set>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mot3d/io/kitti_calib.hpp"
#include "mot3d/io/parse_error.hpp"
#include "mot3d/pipeline/render_run.hpp"
#include "mot3d/pipeline/track_sequences.hpp"
#include "mot3d/render/draw.hpp"
#include "mot3d/render/video.hpp"
#include "test_support.hpp"

namespace mot3d::render {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::write_text;

/// A KITTI-like camera: focal 700 px, principal point (600, 180), no offset.
Eigen::Matrix<double, 3, 4> camera() {
  Eigen::Matrix<double, 3, 4> P;
  P << 700, 0, 600, 0, 0, 700, 180, 0, 0, 0, 1, 0;
  return P;
}

TEST(Projection, APointAheadLandsWherePinholeGeometrySaysAndSegmentsAreClippedToTheImage) {
  Segment s;
  // (1, 0.5, 10) -> (600 + 700 * 0.1, 180 + 700 * 0.05) = (670, 215); (-2, 0, 20) -> (530, 180).
  ASSERT_TRUE(project_segment({1, 0.5, 10}, {-2, 0, 20}, camera(), 1242, 375, s));
  EXPECT_NEAR(s.a.x(), 670, 1e-9);
  EXPECT_NEAR(s.a.y(), 215, 1e-9);
  EXPECT_NEAR(s.b.x(), 530, 1e-9);
  EXPECT_NEAR(s.b.y(), 180, 1e-9);
  // From the centre to far right: cut at the image's right edge (x = 1242) on the line y = 180.
  ASSERT_TRUE(project_segment({0, 0, 10}, {30, 0, 10}, camera(), 1242, 375, s));
  EXPECT_NEAR(s.b.x(), 1242, 1e-9);
  EXPECT_NEAR(s.b.y(), 180, 1e-9);
  // Wholly outside the image, or wholly behind the camera: nothing.
  EXPECT_FALSE(project_segment({100, 0, 10}, {120, 0, 10}, camera(), 1242, 375, s));
  EXPECT_FALSE(project_segment({0, 0, -5}, {1, 0, -10}, camera(), 1242, 375, s));
}

TEST(Projection, AnEdgeThroughTheCameraPlaneIsCutAtTheNearDepthNotFoldedBack) {
  Segment s;
  // From 10 m ahead to 10 m behind, 1 m to the right: the seen part ends at depth 0.1, where x/z = 10,
  // far right of the image, so it runs from x = 670 to the right edge and never to the left half.
  ASSERT_TRUE(project_segment({1, 0, 10}, {1, 0, -10}, camera(), 1242, 375, s));
  EXPECT_NEAR(s.a.x(), 670, 1e-9);
  EXPECT_NEAR(s.b.x(), 1242, 1e-9);
  // A box around the camera: every seen edge is finite and inside the image.
  std::array<Segment, 12> seg;
  const int n = project_box(Box3D{0, 1.5, 0.5, 0.3, 6, 3, 2}, camera(), 1242, 375, seg);
  EXPECT_GT(n, 0);
  for (int i = 0; i < n; ++i) {
    for (const Eigen::Vector2d& p : {seg[static_cast<std::size_t>(i)].a, seg[static_cast<std::size_t>(i)].b}) {
      EXPECT_TRUE(p.allFinite());
      EXPECT_GE(p.x(), -1e-9);
      EXPECT_LE(p.x(), 1242 + 1e-9);
      EXPECT_GE(p.y(), -1e-9);
      EXPECT_LE(p.y(), 375 + 1e-9);
    }
  }
  EXPECT_EQ(project_box(Box3D{0, 1.5, -20, 0, 4, 2, 1.5}, camera(), 1242, 375, seg), 0);  // behind
  EXPECT_EQ(project_box(Box3D{0, 1.5, 20, 0, 4, 2, 1.5}, camera(), 1242, 375, seg), 12);  // ahead, all seen
}

TEST(Projection, TheBirdsEyeViewPutsTheEgoAtTheOriginAndForwardUp) {
  const BevView v;  // x -40..40, z -10..70 on 800 x 800: 10 px a metre
  EXPECT_DOUBLE_EQ(v.scale(), 10.0);
  EXPECT_EQ(v.to_pixel(0, 0), Eigen::Vector2d(400, 700));
  EXPECT_EQ(v.to_pixel(-40, 70), Eigen::Vector2d(0, 0));
  EXPECT_EQ(v.to_pixel(40, -10), Eigen::Vector2d(800, 800));
  const BevView wide{-100, 100, 0, 50, 800, 800};  // 4 px a metre, the 200 m x 50 m view centred vertically
  EXPECT_DOUBLE_EQ(wide.scale(), 4.0);
  EXPECT_EQ(wide.to_pixel(0, 25), Eigen::Vector2d(400, 400));
}

TEST(Colours, EachIdKeepsItsColourAndNeighboursDiffer) {
  std::set<unsigned> seen;
  for (std::int64_t id = 1; id <= 50; ++id) {
    EXPECT_EQ(colour_of(id), colour_of(id));
    seen.insert(colour_of(id));
    const unsigned a = colour_of(id), b = colour_of(id + 1);
    const int d = std::abs(static_cast<int>(a >> 16) - static_cast<int>(b >> 16)) +
                  std::abs(static_cast<int>((a >> 8) & 0xFF) - static_cast<int>((b >> 8) & 0xFF)) +
                  std::abs(static_cast<int>(a & 0xFF) - static_cast<int>(b & 0xFF));
    EXPECT_GT(d, 60) << id;  // consecutive IDs are told apart at a glance
  }
  EXPECT_EQ(seen.size(), 50u);
}

TEST(Trails, KeepTheLastFramesOfEachTrackAndForgetTheGone) {
  Trails trails(3);
  for (int f = 0; f < 5; ++f) {
    FrameScene s;
    s.frame = f;
    s.tracks.push_back({Box3D{f * 1.0, 1, 10, 0, 4, 2, 1.5}, 7, ""});
    if (f == 0) s.tracks.push_back({Box3D{5, 1, 10, 0, 4, 2, 1.5}, 9, ""});
    trails.add(s);
  }
  ASSERT_EQ(trails.paths().at(7).size(), 3u);
  EXPECT_EQ(trails.paths().at(7).front(), Eigen::Vector2d(2, 10));
  EXPECT_FALSE(trails.paths().contains(9));  // not seen for 3 frames
}

TEST(KittiCalib, ReadsP2AndR0AndRefusesBrokenFiles) {
  const std::string p = "P2: 7.2e+02 0 6.0e+02 4.4e+01 0 7.2e+02 1.7e+02 2.1e-01 0 0 1 2.7e-03\n";
  const std::string r = "R0_rect: 1 0 0 0 1 0 0 0 1\n";
  const io::KittiCalib c = io::parse_kitti_calib("P0: 1 2 3 4 5 6 7 8 9 10 11 12\n" + p + r, "c.txt");
  EXPECT_DOUBLE_EQ(c.P2(0, 3), 44.0);
  EXPECT_DOUBLE_EQ(c.P2(2, 3), 2.7e-03);
  EXPECT_TRUE(c.R0_rect.isIdentity());
  const auto error = [](const std::string& text) {
    try {
      (void)io::parse_kitti_calib(text, "c.txt");
    } catch (const io::ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error(r), "c.txt: no P2 (the left colour camera's projection)");
  EXPECT_EQ(error(p), "c.txt: no R0_rect (the rectifying rotation)");
  EXPECT_EQ(error("P2: 1 2 3\n" + r), "c.txt:1:1: P2 needs 12 numbers (3 x 4, row by row), got 3");
  EXPECT_EQ(error(p + p + r), "c.txt:2:1: P2 is given twice");
  // A key without a colon is the KITTI devkit's spelling (R_rect): read, and held to its count.
  EXPECT_EQ(error(p + "R0_rect 1 0 0\n"), "c.txt:2:1: R0_rect needs 9 numbers (3 x 3, row by row), got 3");
  EXPECT_EQ(error(p + "1 0 0\n"),
            "c.txt:2:1: expected \"KEY: numbers\" (a key such as P2: or R_rect, then its numbers)");
  EXPECT_EQ(error(p + "R0_rect: 1 0 nan 0 1 0 0 0 1\n"), "c.txt:2:14: R0_rect must be finite, got \"nan\"");
  EXPECT_EQ(error("P2: 1 0 0 0 0 1 0 0 0 0 0 1\n" + r),
            "c.txt:1:21: P2's last row gives no depth (its first three numbers are 0)");
}

TEST(Canvas, PngRoundTripAndClearErrors) {
  TempDir dir;
  Canvas c(31, 17, 0x336699);
  c.write_png(dir / "a.png");
  const Canvas back = Canvas::from_png(dir / "a.png");
  EXPECT_EQ(back.width(), 31);
  EXPECT_EQ(back.height(), 17);
  EXPECT_EQ(back.png(), c.png());  // same pixels, same encoder: same bytes
  EXPECT_THROW(Canvas(0, 5), std::invalid_argument);
  try {
    (void)Canvas::from_png(dir / "missing.png");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png: no such image"), std::string::npos);
  }
  write_text(dir / "bad.png", "not a png");
  EXPECT_THROW((void)Canvas::from_png(dir / "bad.png"), std::runtime_error);
}

TEST(Render, DrawsKittiTestSequence0003InBothViewsDeterministically) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  const auto seqs =
      read_detection_folders({data / "kitti/detection/pointrcnn_Car_test"}, kitti_dataset(), std::nullopt);
  std::vector<SequenceDetections> only;
  for (const auto& s : seqs) {
    if (s.name == "0003") only.push_back(s);
  }
  TrackRunOptions options;
  options.classes = {*find_preset("kitti-2020")->find("Car")};
  write_kitti_results(track_sequences(only, options), options.classes, dir / "tracks");
  RenderRequest r;
  r.results = dir / "tracks";
  r.calib = data / "kitti/calib/testing";
  r.images = data / "kitti/image_02/testing";
  r.detections = data / "kitti/detection/pointrcnn_Car_test";
  r.max_frames = 25;
  r.video = false;
  r.view.width = r.view.height = 300;
  r.out = dir / "a";
  const RenderSummary s = run_render(r);
  EXPECT_EQ(s.sequences, 1u);
  EXPECT_EQ(s.frames, 25u);
  EXPECT_EQ(s.camera_frames, 3u);  // the images of frames 12, 17, 22
  for (const char* f : {"bev/000000.png", "bev/000024.png", "camera/000017.png", "combined/000022.png"}) {
    EXPECT_TRUE(fs::exists(dir / "a/0003" / f)) << f;
  }
  const Canvas cam = Canvas::from_png(dir / "a/0003/camera/000017.png");
  EXPECT_EQ(cam.width(), 1242);
  EXPECT_EQ(Canvas::from_png(dir / "a/0003/combined/000017.png").width(), 1242 + 375);
  r.out = dir / "b";
  r.threads = 2;
  (void)run_render(r);
  for (const char* f : {"bev/000013.png", "camera/000012.png"}) {
    EXPECT_EQ(testing::read_text(dir / "a/0003" / f), testing::read_text(dir / "b/0003" / f)) << f;
  }
  // A camera image that is not a PNG: named, and refused before anything is drawn.
  const fs::path images = dir / "images";
  fs::create_directories(images / "0003");
  for (const auto& e : fs::directory_iterator(data / "kitti/image_02/testing/0003")) {
    fs::copy_file(e.path(), images / "0003" / e.path().filename());
  }
  write_text(images / "0003/000017.png", "JFIF, not a PNG");
  r.images = images;
  r.out = dir / "d";
  try {
    (void)run_render(r);
    ADD_FAILURE() << "a broken image was drawn on";
  } catch (const io::ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("000017.png: not a PNG image"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "d"));
  // Images without the calib that places boxes in them: refused before anything is drawn.
  r.images = data / "kitti/image_02/testing";
  r.calib.reset();
  r.out = dir / "c";
  EXPECT_THROW((void)run_render(r), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir / "c"));
}

TEST(Video, EncodesNumberedFramesIntoAnMp4WhenFfmpegIsInstalled) {
  const std::optional<fs::path> ffmpeg = find_ffmpeg();
  if (!ffmpeg) {
    if (testing::in_ci()) FAIL() << "ffmpeg is missing: scripts/install-deps.sh installs it";
    GTEST_SKIP() << "ffmpeg is not installed";
  }
  TempDir dir;
  fs::create_directories(dir / "bev");
  const BevRenderer bev(BevView{-20, 20, 0, 40, 120, 120});
  Trails trails;
  for (int f = 5; f < 15; ++f) {
    FrameScene s;
    s.frame = f;
    s.tracks.push_back({Box3D{-10.0 + 2 * f, 1, 20, 0.1 * f, 4, 2, 1.5}, 3, "3 Car"});
    trails.add(s);
    bev.draw(s, trails).write_png(dir / "bev" / fmt::format("{:06d}.png", f));
  }
  encode_video(*ffmpeg, dir / "bev", 5, 10, dir / "v.mp4");
  const std::string mp4 = testing::read_text(dir / "v.mp4");
  ASSERT_GT(mp4.size(), 100u);
  EXPECT_EQ(mp4.substr(4, 4), "ftyp");  // an ISO media file
  EXPECT_FALSE(fs::exists(dir / "v.mp4.log"));
  // Frames that are not there: an error naming the log, and no video.
  EXPECT_THROW(encode_video(*ffmpeg, dir / "bev", 100, 10, dir / "w.mp4"), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir / "w.mp4"));
}

}  // namespace
}  // namespace mot3d::render

namespace mot3d::render {
namespace {

// The errors on the pictures are mot3d eval's: on KITTI val Car (AB3DMOT's reference tracks), every frame
// drawn, the false positives, misses, ID switches and fragmentations marked sum to the evaluation's counts
// at its best-MOTA threshold, by default and in compat ab3dmot-2020, 3D and 2D.
TEST(Render, ErrorsMarkedSumToTheEvaluationsCountsOnKittiValCar) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  RenderRequest r;
  r.results = data / "reference/ab3dmot_2020_car_val";
  r.gt = data / "kitti/label_02";
  r.seqmap = data / "kitti/seqmap_val.txt";
#ifndef NDEBUG
  r.sequences = {"0006", "0019"};  // the sanitizer build runs far slower: two sequences (their counts all the same)
#endif
  r.classes = {"Car"};
  r.video = false;
  r.trail = 0;
  r.view.width = r.view.height = 100;
  r.threads = 2;
  for (const auto mode : {eval::MatchMode::kIou3d, eval::MatchMode::kIou2d}) {
    for (const auto compat : {eval::Compat::kNone, eval::Compat::kAb3dmot2020}) {
      r.eval.mode = mode;
      r.eval.threshold = eval::default_threshold(mode);
      r.eval.compat = compat;
      r.out = dir / fmt::format("out{}{}", static_cast<int>(mode), static_cast<int>(compat));
      const RenderSummary s = run_render(r);
      ASSERT_EQ(s.evaluated.size(), 1u);
      const eval::ClearMetrics& m = s.evaluated.front().second;
      EXPECT_EQ(s.errors_drawn[0], m.FP);
      EXPECT_EQ(s.errors_drawn[1], m.FN);
      EXPECT_EQ(s.errors_drawn[2], m.IDS);
      EXPECT_EQ(s.errors_drawn[3], m.FRAG);
      EXPECT_GT(m.FP + m.FN, 10);
#ifdef NDEBUG
      if (mode == eval::MatchMode::kIou3d && compat == eval::Compat::kNone) {  // the table's own figures
        EXPECT_EQ(m.FP, 367);
        EXPECT_EQ(m.FN, 738);
        EXPECT_EQ(m.FRAG, 15);
      }
#endif
    }
  }
}

}  // namespace
}  // namespace mot3d::render
