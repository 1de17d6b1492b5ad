// The third review's defects, each reproduced through the CLI as the review found it (issue 25): wrong
// figures with exit 0, memory that followed frame numbers, inputs written over, real files refused and
// options taken and ignored. Every test here failed on the code before the fix it names.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include "test_support.hpp"

namespace mot3d {
namespace {

namespace fs = std::filesystem;
using testing::read_text;
using testing::run_command;
using testing::TempDir;
using testing::write_text;

const std::string kCli = MOT3D_CLI_PATH;

/// A KITTI label or result line of a car at x (z = 10 m), with a score when score >= 0.
std::string car(int frame, int id, double x, double score = -1.0) {
  std::string line = fmt::format("{} {} Car 0 0 0 100 100 200 200 1.5 1.8 4 {} 1.6 10 0", frame, id, x);
  if (score >= 0.0) line += fmt::format(" {}", score);
  return line + "\n";
}

nlohmann::json eval_json(const TempDir& dir, const std::string& options) {
  const auto r = run_command(kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "res").string() +
                             " --classes car --json " + (dir / "e.json").string() + " " + options);
  EXPECT_EQ(r.status, 0) << r.out;
  return nlohmann::json::parse(read_text(dir / "e.json"));
}

// Item 3: the worst AMOTP of an unreached recall point is the matching distance, not the devkit's 2 m:
// tracks 3 m off in all frames must not score worse than the same tracks in half of them.
TEST(CliReview, NuscenesProtocolAmotpOfUnreachedPointsIsTheThreshold) {
  TempDir dir;
  std::string gt, all, half;
  for (int f = 0; f < 10; ++f) {
    gt += car(f, 0, 0.0);
    all += car(f, 1, 3.0, 0.9);
    if (f < 5) half += car(f, 1, 3.0, 0.9);
  }
  write_text(dir / "gt/0000.txt", gt);
  write_text(dir / "res/0000.txt", all);
  const double full = eval_json(dir, "--protocol nuscenes --threshold 4")["classes"]["car"]["AMOTP"].get<double>();
  EXPECT_NEAR(full, 3.0, 1e-9);
  write_text(dir / "res/0000.txt", half);
  const double part = eval_json(dir, "--protocol nuscenes --threshold 4")["classes"]["car"]["AMOTP"].get<double>();
  EXPECT_GT(part, full) << "missing half the frames cannot give a better AMOTP";
  EXPECT_LE(part, 4.0);
}

// Item 4: one object's figures do not depend on another object elsewhere in the sequence: gaps are filled
// over the sequence's frames, not only over those that hold some box of the class.
TEST(CliReview, NuscenesProtocolFillsGapsOverTheSequence) {
  TempDir dir;
  // A car annotated and tracked at frames 0 and 10 only: the devkit fills both gaps, 9 boxes each.
  std::string gt = car(0, 0, 0.0) + car(10, 0, 0.0);
  std::string res = car(0, 1, 0.0, 0.9) + car(10, 1, 0.0, 0.9);
  write_text(dir / "gt/0000.txt", gt);
  write_text(dir / "res/0000.txt", res);
  const nlohmann::json alone = eval_json(dir, "--protocol nuscenes")["classes"]["car"];
  // Another car far away, annotated and tracked perfectly in every frame.
  for (int f = 0; f < 11; ++f) {
    gt += car(f, 5, 20.0);
    res += car(f, 6, 20.0, 0.9);
  }
  write_text(dir / "gt/0000.txt", gt);
  write_text(dir / "res/0000.txt", res);
  const nlohmann::json both = eval_json(dir, "--protocol nuscenes")["classes"]["car"];
  EXPECT_EQ(alone["matches"], 11) << alone.dump();
  EXPECT_EQ(both["matches"], 22) << both.dump();
  EXPECT_EQ(alone["FN"], 0);
  EXPECT_EQ(both["FN"], 0);
}

// Item 8: a frame number far past any sequence's is refused at once, not after gigabytes.
TEST(CliReview, FarFrameNumbersAreRefusedWithFileAndLine) {
  TempDir dir;
  write_text(dir / "gt/0000.txt", car(0, 0, 0.0) + car(100000000, 0, 0.0));
  write_text(dir / "res/0000.txt", car(0, 1, 0.0, 0.9));
  auto r = run_command(kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "res").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("0000.txt:2:1: frame must be in 0..999999, got 100000000"), std::string::npos) << r.out;
  write_text(dir / "res/0000.txt", car(0, 1, 0.0, 0.9) + car(999999, 1, 0.0, 0.9));
  r = run_command(kCli + " render --results " + (dir / "res").string() + " --out " + (dir / "r").string() +
                  " --no-video");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("more than the 100000 frames a sequence render draws"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "r/0000/bev/000000.png")) << "nothing drawn";
  write_text(dir / "seqmap.txt", "0000 empty 000000 100000001\n");
  r = run_command(kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "res").string() + " --seqmap " +
                  (dir / "seqmap.txt").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("seqmap.txt:1:"), std::string::npos) << r.out;
}

// Item 9: a second render into the same folder holds only its own frames (and its video only those).
TEST(CliReview, RenderIntoAnEarlierRunsFolderKeepsOnlyItsFrames) {
  TempDir dir;
  std::string res;
  for (int f = 0; f < 30; ++f) res += car(f, 1, 0.0, 0.9);
  write_text(dir / "res/0000.txt", res);
  const std::string base =
      kCli + " render --results " + (dir / "res").string() + " --out " + (dir / "r").string() + " --no-video -q";
  ASSERT_EQ(run_command(base).status, 0);
  EXPECT_TRUE(fs::exists(dir / "r/0000/bev/000029.png"));
  ASSERT_EQ(run_command(base + " --max-frames 10").status, 0);
  std::size_t frames = 0;
  for (const auto& e : fs::directory_iterator(dir / "r/0000/bev")) frames += e.path().extension() == ".png";
  EXPECT_EQ(frames, 10u);
  EXPECT_FALSE(fs::exists(dir / "r/0000/bev/000029.png"));
}

// Item 10: a truncated camera PNG is found before any frame is written.
TEST(CliReview, RenderDecodesEveryImageBeforeDrawing) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  const fs::path images = data / "kitti/image_02/training";
  fs::path seq_dir;
  for (const auto& e : fs::directory_iterator(images)) {
    if (e.is_directory()) seq_dir = e.path();
  }
  ASSERT_FALSE(seq_dir.empty());
  const std::string seq = seq_dir.filename().string();
  std::vector<fs::path> pngs;
  for (const auto& e : fs::directory_iterator(seq_dir)) pngs.push_back(e.path());
  std::sort(pngs.begin(), pngs.end());
  ASSERT_GE(pngs.size(), 2u);
  const int first = std::stoi(pngs.front().stem().string());
  const int last = std::stoi(pngs.back().stem().string());
  fs::create_directories(dir / "img" / seq);
  for (const fs::path& p : pngs) fs::copy_file(p, dir / "img" / seq / p.filename());
  // The last image cut in half: its signature is fine, its data is not.
  const std::string bytes = read_text(pngs.back());
  write_text(dir / "img" / seq / pngs.back().filename(), bytes.substr(0, bytes.size() / 2));
  std::string res;
  for (int f = first; f <= last; ++f) res += car(f, 1, 0.0, 0.9);
  write_text(dir / "res" / (seq + ".txt"), res);
  const auto r = run_command(kCli + " render --results " + (dir / "res").string() + " --out " + (dir / "r").string() +
                             " --calib " + (data / "kitti/calib/training").string() + " --images " +
                             (dir / "img").string() + " --no-video -q");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("a PNG that does not decode"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "r" / seq / "bev")) << "nothing written";
}

// Item 11: an output that is one of the inputs is refused, and the input is left as it was.
TEST(CliReview, OutputsThatAreInputsAreRefused) {
  TempDir dir;
  write_text(dir / "dets/0000.txt", "0,2,100,100,200,200,0.9,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n");
  const std::string dets = read_text(dir / "dets/0000.txt");
  auto r = run_command(kCli + " track " + (dir / "dets").string() + " --out " + dir.path().string() + " --json " +
                       (dir / "dets/0000.txt").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("refusing to write over it"), std::string::npos) << r.out;
  write_text(dir / "gt/0000.txt", car(0, 0, 0.0));
  for (const std::string& out : {std::string("--json ") + (dir / "gt/0000.txt").string(),
                                 std::string("--curves ") + (dir / "dets/0000.txt").string(),
                                 std::string("--ab3dmot-report ") + (dir / "gt/0000.txt").string()}) {
    r = run_command(kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "dets").string() + " " + out);
    EXPECT_EQ(r.status, 2) << out << "\n" << r.out;
  }
  EXPECT_EQ(read_text(dir / "dets/0000.txt"), dets);
  EXPECT_EQ(read_text(dir / "gt/0000.txt"), car(0, 0, 0.0));
  // Tracking results written into the detection folder itself.
  write_text(dir / "d2/data/0000.txt", dets);
  r = run_command(kCli + " track " + (dir / "d2/data").string() + " --out " + (dir / "d2").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(read_text(dir / "d2/data/0000.txt"), dets);
  // Rendering into a folder that holds an input.
  write_text(dir / "res/0000.txt", car(0, 1, 0.0, 0.9));
  r = run_command(kCli + " render --results " + (dir / "res").string() + " --out " + dir.path().string() +
                  " --detections " + (dir / "0000").string());
  EXPECT_NE(r.status, 0) << r.out;
}

// Item 14: the KITTI tracking devkit's own calibration files (keys without a colon) are read; item 6:
// a calibration whose rotation is not one is refused naming file, line and key.
TEST(CliReview, CalibrationInTheDevkitsSpellingAndNonRigidOnes) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  const std::string text = read_text(data / "kitti/calib/training/0001.txt");
  std::string devkit = text;
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"R0_rect:", "R_rect"},
                                 {"Tr_velo_to_cam:", "Tr_velo_cam"},
                                 {"Tr_imu_to_velo:", "Tr_imu_velo"}}) {
    devkit.replace(devkit.find(from), from.size(), to);
  }
  write_text(dir / "calib/0001.txt", devkit);
  fs::create_directories(dir / "oxts");
  fs::copy_file(data / "kitti/oxts/training/0001.txt", dir / "oxts/0001.txt");
  const std::string track = kCli + " track " + (data / "kitti/detection/pointrcnn_Car_val").string() +
                            " --classes Car --seqmap " + (dir / "seqmap.txt").string() + " --oxts " +
                            (dir / "oxts").string() + " --calib " + (dir / "calib").string() + " -q --out ";
  write_text(dir / "seqmap.txt", "0001 empty 000000 000447\n");
  auto r = run_command(track + (dir / "a").string());
  EXPECT_EQ(r.status, 0) << r.out;
  write_text(dir / "calib/0001.txt", text);
  r = run_command(track + (dir / "b").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(read_text(dir / "a/data/0001.txt"), read_text(dir / "b/data/0001.txt")) << "the same calibration";
  // R0_rect doubled.
  const std::size_t r0 = text.find("R0_rect:");
  write_text(dir / "calib/0001.txt",
             text.substr(0, r0) + "R0_rect: 2 0 0 0 2 0 0 0 2\n" + text.substr(text.find('\n', r0) + 1));
  r = run_command(track + (dir / "c").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("calib/0001.txt:5:10: R0_rect's rotation is not a rotation"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "c/data/0001.txt"));
}

// Item 13: pose files written with 5 decimals (rotations off by 1e-5) are read and tracked, not refused
// mid-run by a tighter check.
TEST(CliReview, PoseFilesWithFewDecimalsTrack) {
  TempDir dir;
  const double c = std::cos(0.3), s = std::sin(0.3);
  std::string poses, dets;
  for (int f = 0; f < 20; ++f) {
    // A rotation about y rounded to 5 decimals: orthonormal to about 1e-5.
    poses += fmt::format("{} {:.5f} 0 {:.5f} 0 0 1 0 0 {:.5f} 0 {:.5f} {:.5f}\n", f, f % 2 ? c : 1.0, f % 2 ? s : 0.0,
                         f % 2 ? -s : 0.0, f % 2 ? c : 1.0, 0.5 * f);
    dets += fmt::format("{},2,100,100,200,200,0.9,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n", f);
  }
  write_text(dir / "poses/0000.txt", poses);
  write_text(dir / "dets/0000.txt", dets);
  const auto r = run_command(kCli + " track " + (dir / "dets").string() + " --poses " + (dir / "poses").string() +
                             " --out " + (dir / "out").string() + " -q");
  EXPECT_EQ(r.status, 0) << r.out;
  write_text(dir / "poses/0000.txt", "0 1 0 0 0 0 1 0 0 0 0 1.1 0\n");
  const auto bad = run_command(kCli + " track " + (dir / "dets").string() + " --poses " + (dir / "poses").string() +
                               " --out " + (dir / "out2").string() + " -q");
  EXPECT_EQ(bad.status, 2) << bad.out;
  EXPECT_NE(bad.out.find("poses/0000.txt:1:"), std::string::npos) << bad.out;
}

// Item 7: kitti-mot3d's score rules are in PointRCNN's units; on scores in [0, 1] mot3d says so.
TEST(CliReview, ScoreRulesThatPutEveryDetectionOnOneSideAreWarnedAbout) {
  TempDir dir;
  std::string dets;
  for (int f = 0; f < 10; ++f) dets += fmt::format("{},2,100,100,200,200,0.9,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n", f);
  write_text(dir / "dets/0000.txt", dets);
  const auto r = run_command(kCli + " track " + (dir / "dets").string() +
                             " --preset kitti-mot3d --classes Car -q --out " + (dir / "out").string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("warning: Car: two_stage_score 2 puts every one of its 10 detections"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("PointRCNN's scores"), std::string::npos) << r.out;
  const auto p = run_command(kCli + " presets");
  EXPECT_NE(p.out.find("scores: PointRCNN's scores"), std::string::npos) << p.out;
  const auto quiet =
      run_command(kCli + " track " + (dir / "dets").string() + " --classes Car -q --out " + (dir / "out2").string());
  EXPECT_EQ(quiet.out, "") << "kitti-2020 has no score rule";
}

// Item 12: a grid too large is refused at once, before anything is read or built.
TEST(CliReview, TuneRefusesAHugeGridAtOnce) {
  TempDir dir;
  write_text(dir / "seqmap.txt", "0000 empty 000000 000010\n");
  fs::create_directories(dir / "d");
  fs::create_directories(dir / "g");
  std::string values;
  for (int i = 0; i < 1000; ++i) values += fmt::format("{}{}", i ? "," : "", 1 + i % 5);
  const std::string base = kCli + " tune " + (dir / "d").string() + " --gt " + (dir / "g").string() + " --seqmap " +
                           (dir / "seqmap.txt").string() + " --out " + (dir / "t.yaml").string();
  const auto r =
      run_command(base + " --search grid -p min_hits=" + values + " -p max_age=" + values + " -p threshold=" + values);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("more than the 10000 a grid search takes a class"), std::string::npos) << r.out;
  // Options that the search would ignore (item 15).
  auto o = run_command(base + " --search grid --rounds 2 -p min_hits=1,2");
  EXPECT_EQ(o.status, 2) << o.out;
  o = run_command(base + " --objective samota --weight 0.3 -p min_hits=1,2");
  EXPECT_EQ(o.status, 2) << o.out;
  // The margin objective is over a baseline, and a baseline is only its reference.
  o = run_command(base + " --objective margin -p min_hits=1,2");
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("give --baseline"), std::string::npos) << o.out;
  o = run_command(base + " --baseline kitti-2022 -p min_hits=1,2");
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("--baseline is the reference of --objective margin"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(dir / "t.yaml"));
}

// Items 18 and 19: a config tuned from a nuScenes preset reads back; folds follow the seqmap's order.
TEST(CliReview, TuneWritesThePresetsDatasetAndFoldsBySeqmapOrder) {
  TempDir dir;
  // The demo's nuScenes data in KITTI's files: Car, Pedestrian, Bicycle, ... labels and detections.
  ASSERT_EQ(run_command(kCli + " demo --preset nuscenes-2022 --out " + (dir / "sim").string() +
                        " --sequences 3 --frames 20 -j 1")
                .status,
            0);
  write_text(dir / "seqmap.txt", "0002 empty 000000 000020\n0000 empty 000000 000020\n0001 empty 000000 000020\n");
  const auto r =
      run_command(kCli + " tune " + (dir / "sim/detection").string() + " --gt " + (dir / "sim/label_02").string() +
                  " --seqmap " + (dir / "seqmap.txt").string() +
                  " --preset nuscenes-2022 --classes Car -p min_hits=1,2 --folds 2 --out " + (dir / "t.yaml").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(read_text(dir / "t.yaml").find("dataset: nuscenes"), std::string::npos);
  EXPECT_NE(r.out.find("Car fold 1 (tuned on 2 sequences)"), std::string::npos) << r.out;
  EXPECT_EQ(run_command(kCli + " presets --config " + (dir / "t.yaml").string()).status, 0);
}

// Item 15: options that do nothing in the command they are given to are refused.
TEST(CliReview, OptionsThatWouldBeIgnoredAreRefused) {
  TempDir dir;
  write_text(dir / "gt/0000.txt", car(0, 0, 0.0));
  write_text(dir / "res/0000.txt", car(0, 1, 0.0, 0.9));
  write_text(dir / "dets/0000.txt", "0,2,100,100,200,200,0.9,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n");
  const std::string eval = kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "res").string();
  for (const std::string& o : {std::string(" --split val"), std::string(" --version v1.0-mini"),
                               " --protocol nuscenes --detections " + (dir / "dets").string()}) {
    const auto r = run_command(eval + o);
    EXPECT_EQ(r.status, 2) << o << "\n" << r.out;
  }
  const std::string render = kCli + " render --results " + (dir / "res").string() + " --out " + (dir / "r").string();
  for (const std::string& o : {std::string(" --threshold 0.5"), std::string(" --classes Carr")}) {
    const auto r = run_command(render + o);
    EXPECT_EQ(r.status, 2) << o << "\n" << r.out;
  }
  fs::create_directories(dir / "calib");
  fs::create_directories(dir / "img/0000");
  const auto r = run_command(render + " --calib " + (dir / "calib").string() + " --images " + (dir / "img").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("missing calibration file"), std::string::npos) << r.out;
  const auto t =
      run_command(kCli + " track " + (dir / "dets").string() + " --out " + (dir / "o").string() + " --split val");
  EXPECT_EQ(t.status, 2) << t.out;
}

// Item 5: tiles shifted in the world, so a turning ego's poses agree with its scene: tracked with the
// poses, the tiled scene scores as well as the one tile alone does.
TEST(CliReview, TiledScenesWithATurningEgoAgreeWithTheirPoses) {
  TempDir dir;
  const auto sim = [&](const std::string& name, int tiles) {
    const auto r = run_command(kCli + " simulate --out " + (dir / name).string() +
                               " --sequences 1 --frames 60 --cars 30 --pedestrians 0 --cyclists 0 --seed 3 "
                               "--ego-speed 8 --ego-yaw-rate 0.3 --tiles " +
                               std::to_string(tiles));
    ASSERT_EQ(r.status, 0) << r.out;
    const auto t = run_command(kCli + " track " + (dir / name / "detection").string() + " --classes Car --poses " +
                               (dir / name / "poses").string() + " -q --out " + (dir / name / "trk").string());
    ASSERT_EQ(t.status, 0) << t.out;
  };
  sim("tiled", 4);
  const auto e = run_command(kCli + " eval --gt " + (dir / "tiled/label_02").string() + " --results " +
                             (dir / "tiled/trk").string() + " --classes car --json " + (dir / "e.json").string());
  ASSERT_EQ(e.status, 0) << e.out;
  const double samota = nlohmann::json::parse(read_text(dir / "e.json"))["classes"]["car"]["sAMOTA"].get<double>();
  EXPECT_GT(samota, 0.6) << "with the tiles shifted in sensor axes the poses moved every far tile: sAMOTA fell to 0.3";
}

// Item 16: a split without annotations (the test split) is refused, as the devkit refuses it, instead of
// printing n/a everywhere with exit 0; item 15: --format nuscenes --classes scores only those classes.
TEST(CliReview, NuscenesEvaluationRefusesASplitWithoutAnnotationsAndHonoursClasses) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  const fs::path synth = testing::copy_synthetic_nuscenes_tables(data, dir / "root");
  const std::string base = kCli + " eval --format nuscenes --dataroot " + (dir / "root").string() + " --results " +
                           (synth / "results_trk.json").string();
  const auto some = run_command(base + " --classes car,pedestrian");
  ASSERT_EQ(some.status, 0) << some.out;
  EXPECT_NE(some.out.find("\ncar "), std::string::npos) << some.out;
  EXPECT_EQ(some.out.find("\nbus "), std::string::npos) << "only the classes asked for: " << some.out;
  EXPECT_EQ(run_command(base + " --classes bogus,car").status, 2);
  EXPECT_EQ(run_command(base + " --classes car,car").status, 2);
  write_text(dir / "root/v1.0-trainval/sample_annotation.json", "[]");
  const auto none = run_command(base);
  EXPECT_EQ(none.status, 2) << none.out;
  EXPECT_NE(none.out.find("hold no annotation"), std::string::npos) << none.out;
}

}  // namespace
}  // namespace mot3d
