// End-to-end tests of the mot3d binary: exit codes, messages, outputs.

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace mot3d {
namespace {

namespace fs = std::filesystem;
using testing::read_text;
using testing::run_command;
using testing::TempDir;
using testing::write_text;

const std::string kCli = MOT3D_CLI_PATH;

std::string det_line(int frame, double x, double z) {
  return std::to_string(frame) + ",2,100,100,200,200,0.9,1.5,1.8,4.0," + std::to_string(x) + ",1.6," +
         std::to_string(z) + ",0.1,0.1\n";
}

TEST(Cli, HelpAndVersion) {
  EXPECT_EQ(run_command(kCli + " --help").status, 0);
  const auto v = run_command(kCli + " --version");
  EXPECT_EQ(v.status, 0);
  EXPECT_NE(v.out.find("mot3d 0.1.0"), std::string::npos);
  EXPECT_EQ(run_command(kCli).status, 2);
  EXPECT_EQ(run_command(kCli + " track").status, 2);
}

TEST(Cli, TrackWritesResultsAndAJsonSummary) {
  TempDir dir;
  std::string dets;
  for (int f = 0; f < 10; ++f) dets += det_line(f, 0, 10 + f);
  write_text(dir / "dets/0000.txt", dets);
  const auto r = run_command(kCli + " track " + (dir / "dets").string() + " --out " + (dir / "out").string() +
                             " --classes Car --json " + (dir / "summary.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("frames/s"), std::string::npos);
  const std::string result = read_text(dir / "out/data/0000.txt");
  EXPECT_EQ(std::count(result.begin(), result.end(), '\n'), 10);
  EXPECT_EQ(result.rfind("0 1 Car 0 0 ", 0), 0u);
  const auto j = nlohmann::json::parse(read_text(dir / "summary.json"));
  EXPECT_EQ(j["sequences"], 1);
  EXPECT_EQ(j["frames"], 10);
  EXPECT_EQ(j["tracks"], 1);
  for (const char* key : {"tracking_seconds", "fps", "total_seconds"}) EXPECT_TRUE(j[key].is_number()) << key;
}

TEST(Cli, BadInputExitsTwoNamingFileAndLineAndWritesNothing) {
  TempDir dir;
  write_text(dir / "dets/0000.txt", det_line(0, 0, 10));
  write_text(dir / "dets/0001.txt", det_line(0, 0, 10) + "1,2,100,100,200,200,0.9,1.5,1.8,4.0,nan,1.6,10,0.1,0.1\n");
  const auto r = run_command(kCli + " track " + (dir / "dets").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("0001.txt:2:37: x must be finite, got \"nan\""), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out")) << "a failed run must not leave results";
  // Sequence 0000 is tracked and its file written aside before 0001 is read: a results folder given deeper
  // is still not made, and one that holds results keeps them as they were.
  EXPECT_EQ(run_command(kCli + " track " + (dir / "dets").string() + " --out " + (dir / "a/b/out").string()).status, 2);
  EXPECT_FALSE(fs::exists(dir / "a"));
  write_text(dir / "old/data/0000.txt", "old\n");
  EXPECT_EQ(run_command(kCli + " track " + (dir / "dets").string() + " --out " + (dir / "old").string()).status, 2);
  EXPECT_EQ(read_text(dir / "old/data/0000.txt"), "old\n");
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::recursive_directory_iterator(dir / "old")) ++files;
  EXPECT_EQ(files, 2) << "data/ and its one file: no temporary left";
}

TEST(Cli, EveryKindOfBadInputIsReported) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"0,2,100,100,200\n", "0000.txt:1: expected 15 fields, got 5"},
      {"0,7,100,100,200,200,0.9,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n", "0000.txt:1:3: unknown class id 7"},
      {"0,2,100,100,200,200,0.9,1.5,-1.8,4.0,0,1.6,10,0.1,0.1\n", "w must be positive, got -1.8"},
      {"3,2,100,100,200,200,0.9,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n1,2,100,100,200,200,0.9,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n",
       "0000.txt:2:1: frames out of order: frame 1 after frame 3"},
      {"0,2,100,100,200,200,high,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n", "expected a number for score, got \"high\""},
  };
  for (const auto& [content, message] : cases) {
    TempDir dir;
    write_text(dir / "dets/0000.txt", content);
    const auto r = run_command(kCli + " track " + (dir / "dets").string() + " --out " + (dir / "out").string());
    EXPECT_EQ(r.status, 2) << message;
    EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
}

TEST(Cli, UnknownPresetClassOrMissingFolder) {
  TempDir dir;
  write_text(dir / "dets/0000.txt", det_line(0, 0, 10));
  const std::string base = kCli + " track " + (dir / "dets").string() + " --out " + (dir / "out").string();
  auto r = run_command(base + " --preset nope");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("unknown preset \"nope\""), std::string::npos) << r.out;
  r = run_command(base + " --classes Truck");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("class \"Truck\" is not configured by kitti-2020"), std::string::npos) << r.out;
  r = run_command(kCli + " track " + (dir / "missing").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.status, 2);
  write_text(dir / "bad.yaml", "preset: kitti-2020\nclasses:\n  Car: {max_age: 0}\n");
  r = run_command(base + " --config " + (dir / "bad.yaml").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("bad.yaml:3:8: class Car: max_age must be at least 1, got 0"), std::string::npos) << r.out;
}

TEST(Cli, ThreadCountDoesNotChangeTheOutput) {
  TempDir dir;
  ASSERT_EQ(run_command(kCli + " simulate --out " + (dir / "sim").string() + " --sequences 5 --frames 80").status, 0);
  for (const char* j : {"1", "2", "4"}) {
    const auto r = run_command(kCli + " track " + (dir / "sim/detection").string() + " --preset kitti-2022 -q -j " + j +
                               " --out " + (dir / ("out" + std::string(j))).string());
    ASSERT_EQ(r.status, 0) << r.out;
  }
  for (int s = 0; s < 5; ++s) {
    const std::string name = "data/000" + std::to_string(s) + ".txt";
    EXPECT_EQ(read_text(dir / ("out1/" + name)), read_text(dir / ("out2/" + name)));
    EXPECT_EQ(read_text(dir / ("out1/" + name)), read_text(dir / ("out4/" + name)));
  }
}

TEST(Cli, DemoRunsWithoutData) {
  TempDir dir;
  const auto r = run_command(kCli + " demo --out " + (dir / "demo").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("tracks"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "demo/tracks/data/0000.txt"));
  EXPECT_TRUE(fs::exists(dir / "demo/label_02/0000.txt"));
}

TEST(Cli, PresetsListsEveryPreset) {
  const auto r = run_command(kCli + " presets");
  ASSERT_EQ(r.status, 0);
  for (const char* p : {"kitti-2020", "kitti-paper", "kitti-2022", "nuscenes-2022"})
    EXPECT_NE(r.out.find(p), std::string::npos);
}

TEST(Cli, TracksRealCarValAgainstTheSeqmap) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  const auto r =
      run_command(kCli + " track " + (data / "kitti/detection/pointrcnn_Car_val").string() + " --seqmap " +
                  (data / "kitti/seqmap_val.txt").string() + " --classes Car --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("sequences  11"), std::string::npos) << r.out;
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "out/data")) ++files;
  EXPECT_EQ(files, 11);
  EXPECT_FALSE(fs::exists(dir / "out/data/0000.txt"));  // not in the validation split
}

}  // namespace
}  // namespace mot3d

namespace mot3d {
namespace {

TEST(CliEval, ReproducesTheReferencePrintoutAndWritesEveryOutput) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  const auto r = run_command(kCli + " eval --gt " + (data / "kitti/label_02").string() + " --results " +
                             (data / "reference/ab3dmot_2020_car_val").string() + " --seqmap " +
                             (data / "kitti/seqmap_val.txt").string() + " --compat ab3dmot-2020 --json " +
                             (dir / "e.json").string() + " --curves " + (dir / "c.csv").string() + " --plots " +
                             (dir / "plots").string() + " --ab3dmot-report " + (dir / "report.txt").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("car           93.28   45.43   77.41   86.24   78.43     0    15    365    788   9279"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(read_text(dir / "report.txt"), read_text(data / "reference/ab3dmot_2020_car_val/eval_3d_iou0.25.txt"));
  const auto j = nlohmann::json::parse(read_text(dir / "e.json"));
  EXPECT_NEAR(j["classes"]["car"]["sAMOTA"].get<double>(), 0.9328, 5e-5);
  EXPECT_EQ(j["classes"]["car"]["FN"], 788);
  // Pedestrians have ground truth but no tracks here: they score 0 with every box missed, and count in the
  // summary, which says which classes it averages.
  const auto& ped = j["classes"]["pedestrian"];
  EXPECT_TRUE(ped["has_ground_truth"].get<bool>());
  EXPECT_FALSE(ped["has_tracks"].get<bool>());
  EXPECT_EQ(ped["sAMOTA"].get<double>(), 0.0);
  EXPECT_EQ(ped["TP"], 0);
  EXPECT_GT(ped["FN"].get<int>(), 3000);
  EXPECT_TRUE(ped["MOTP"].is_null()) << "undefined without a true positive";
  EXPECT_EQ(j["summary"]["classes"], nlohmann::json({"car", "pedestrian", "cyclist"}));
  EXPECT_EQ(j["summary"]["FN"].get<int>(), 788 + ped["FN"].get<int>() + j["classes"]["cyclist"]["FN"].get<int>());
  EXPECT_TRUE(fs::exists(dir / "plots/car_sMOTA.png"));
  const std::string csv = read_text(dir / "c.csv");
  // header + 38 recall points x 9 figures (car) + 19 alphas x 8 figures (car, and the classes without tracks)
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 38 * 9 + 3 * 19 * 8);
}

TEST(CliEval, BadInputExitsTwo) {
  TempDir dir;
  write_text(dir / "gt/0000.txt", "0 0 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0\n");
  write_text(dir / "res/0000.txt",
             "0 1 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0 0.9\n0 1 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 "
             "0 0.9\n");
  auto r = run_command(kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "res").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("0000.txt:2: track id 1 appears twice in frame 0"), std::string::npos) << r.out;
  write_text(dir / "res/0000.txt", "0 1 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0\n");
  r = run_command(kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "res").string() +
                  " --classes car,boat");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("unknown evaluation class \"boat\""), std::string::npos) << r.out;
  write_text(dir / "res/0000.txt", "0 1 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 x\n");
  r = run_command(kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "res").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("0000.txt:1:"), std::string::npos) << r.out;
  r = run_command(kCli + " eval --gt " + (dir / "nope").string() + " --results " + (dir / "res").string());
  EXPECT_EQ(r.status, 2);
}

TEST(CliEval, MissingResultFileMeansNoTracks) {
  TempDir dir;
  write_text(dir / "gt/0000.txt", "0 0 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0\n");
  write_text(dir / "gt/0001.txt", "0 0 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0\n");
  write_text(dir / "res/0000.txt", "0 1 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0 0.9\n");
  const auto r = run_command(kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "res").string() +
                             " --classes car --json " + (dir / "e.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(read_text(dir / "e.json"));
  EXPECT_EQ(j["classes"]["car"]["TP"], 1);
  EXPECT_EQ(j["classes"]["car"]["FN"], 1);  // sequence 0001 has no results file: its car is missed
}

TEST(CliEval, DemoEvaluatesItsRun) {
  TempDir dir;
  const auto r = run_command(kCli + " demo --out " + (dir / "demo").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("sAMOTA"), std::string::npos);
  const auto j = nlohmann::json::parse(read_text(dir / "demo/eval.json"));
  EXPECT_GT(j["classes"]["car"]["sAMOTA"].get<double>(), 0.5);
}

}  // namespace
}  // namespace mot3d

namespace mot3d {
namespace {

TEST(CliEval, NuscenesProtocolOnKittiAndSyntheticData) {
  TempDir dir;
  ASSERT_EQ(run_command(kCli + " demo --out " + (dir / "demo").string()).status, 0);
  auto r = run_command(kCli + " eval --gt " + (dir / "demo/label_02").string() + " --results " +
                       (dir / "demo/tracks").string() + " --protocol nuscenes --json " + (dir / "n.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("AMOTP(m)"), std::string::npos);
  const auto j = nlohmann::json::parse(read_text(dir / "n.json"));
  EXPECT_EQ(j["protocol"], "nuscenes");
  EXPECT_GT(j["classes"]["car"]["AMOTA"].get<double>(), 0.3);
  EXPECT_EQ(j["classes"]["car"]["curve"].size(), 40u);  // the devkit's 40 recall points from 0.1
  MOT3D_REQUIRE_DATA(data);
  r = run_command(kCli + " eval --gt " + (data / "kitti/label_02").string() + " --results " +
                  (data / "reference/ab3dmot_2020_car_val").string() + " --seqmap " +
                  (data / "kitti/seqmap_val.txt").string() + " --protocol nuscenes --classes car");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("car "), std::string::npos);
}

TEST(CliEval, HtmlReportAndPerSequence) {
  TempDir dir;
  ASSERT_EQ(run_command(kCli + " demo --out " + (dir / "demo").string()).status, 0);
  EXPECT_TRUE(fs::exists(dir / "demo/report/index.html"));
  const auto r = run_command(kCli + " eval --gt " + (dir / "demo/label_02").string() + " --results " +
                             (dir / "demo/tracks").string() + " --per-sequence --json " + (dir / "e.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("car per sequence"), std::string::npos);
  const auto j = nlohmann::json::parse(read_text(dir / "e.json"));
  EXPECT_TRUE(j["classes"]["car"]["sequences"].contains("0002"));
  EXPECT_TRUE(j["classes"]["car"]["sequences"]["0002"].contains("HOTA"));
}

}  // namespace
}  // namespace mot3d

namespace mot3d {
namespace {

TEST(CliRender, DrawsKittiValInBothViewsAndRefusesImagesWithoutCalib) {
  MOT3D_REQUIRE_DATA(data);
  testing::TempDir dir;
  const std::string k = (data / "kitti").string();
  const std::string base = kCli + " render --results " + (data / "reference/ab3dmot_2020_car_val").string() + " --gt " +
                           k + "/label_02 --images " + k + "/image_02/training";
  // KITTI val: sequence 0001 (images of frames 10, 15, 20) and 0016 (2, 7, 12), 25 frames each.
  auto r = run_command(base + " --calib " + k + "/calib/training --seqmap " + k +
                       "/seqmap_val.txt --sequences 0001,0016 --max-frames 25 --no-video --size 200 --out " +
                       (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("2 sequences, 50 bird's-eye-view frames, 6 camera frames"), std::string::npos) << r.out;
  for (const char* f :
       {"0001/bev/000000.png", "0001/bev/000024.png", "0001/camera/000015.png", "0016/combined/000012.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f;
  }
  r = run_command(base + " --out " + (dir / "bad").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("camera images need --calib"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
  r = run_command(kCli + " render --results " + (data / "reference/ab3dmot_2020_car_val").string() +
                  " --sequences 9999 --out " + (dir / "bad").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("sequence 9999 is not in"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace mot3d

namespace mot3d {
namespace {

// `mot3d track --format nuscenes` on the synthetic dataset root: a tracking submission; bad input (a split
// of another version, a submission that does not cover the split, a missing --dataroot) exits 2 and
// writes nothing.
TEST(Cli, TracksANuscenesSplitAndRefusesWhatDoesNotFit) {
  MOT3D_REQUIRE_DATA(data);
  const fs::path root = data / "reference/nuscenes_devkit_synth";
  TempDir dir;
  const std::string base = kCli + " track --format nuscenes " + (root / "results_det.json").string();
  const auto ok = run_command(base + " --dataroot " + root.string() + " --out " + (dir / "trk.json").string());
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(ok.out.find("preset nuscenes-2022"), std::string::npos) << ok.out;
  const auto j = nlohmann::json::parse(read_text(dir / "trk.json"));
  EXPECT_EQ(j["results"].size(), 312u);
  EXPECT_TRUE(j["meta"]["use_lidar"].get<bool>());
  const auto mini =
      run_command(base + " --dataroot " + root.string() + " --split mini_val --out " + (dir / "bad.json").string());
  EXPECT_EQ(mini.status, 2);
  EXPECT_NE(mini.out.find("not a split of v1.0-trainval"), std::string::npos) << mini.out;
  const auto train =
      run_command(base + " --dataroot " + root.string() + " --split train --out " + (dir / "bad.json").string());
  EXPECT_EQ(train.status, 2);
  EXPECT_NE(train.out.find("is not in the split being evaluated"), std::string::npos) << train.out;
  const auto no_root = run_command(base + " --out " + (dir / "bad.json").string());
  EXPECT_EQ(no_root.status, 2);
  EXPECT_NE(no_root.out.find("needs --dataroot"), std::string::npos) << no_root.out;
  EXPECT_FALSE(fs::exists(dir / "bad.json"));
}

}  // namespace
}  // namespace mot3d

namespace mot3d {
namespace {

// `mot3d track --format nuscenes` then `mot3d eval --format nuscenes` on the synthetic dataset root, end
// to end; and the reference submission in compat mode writes the devkit's two files with its figures.
TEST(Cli, EvaluatesANuscenesSubmissionAsTheDevkitDoes) {
  MOT3D_REQUIRE_DATA(data);
  const fs::path root = data / "reference/nuscenes_devkit_synth";
  TempDir dir;
  const auto track =
      run_command(kCli + " track --format nuscenes --dataroot " + root.string() + " " +
                  (root / "results_det.json").string() + " --out " + (dir / "trk.json").string() + " -q");
  ASSERT_EQ(track.status, 0) << track.out;
  const auto ours = run_command(kCli + " eval --format nuscenes --dataroot " + root.string() + " --results " +
                                (dir / "trk.json").string() + " --out " + (dir / "ours").string());
  ASSERT_EQ(ours.status, 0) << ours.out;
  EXPECT_NE(ours.out.find("mean "), std::string::npos) << ours.out;
  EXPECT_TRUE(fs::exists(dir / "ours/metrics_details.json"));
  const auto ref = run_command(kCli + " eval --format nuscenes --dataroot " + root.string() + " --results " +
                               (root / "results_trk.json").string() + " --compat nuscenes-devkit --out " +
                               (dir / "ref").string() + " -q");
  ASSERT_EQ(ref.status, 0) << ref.out;
  std::string text = read_text(dir / "ref/metrics_summary.json");
  for (std::size_t at = text.find("NaN"); at != std::string::npos; at = text.find("NaN", at))
    text.replace(at, 3, "null");
  const auto j = nlohmann::json::parse(text);
  EXPECT_NEAR(j["amota"].get<double>(), 0.6450494656948382, 1e-9);
  EXPECT_EQ(j["ids"].get<double>(), 18);
  EXPECT_EQ(j["frag"].get<double>(), 162);
  // Bad input exits 2 and writes nothing: a tracking file that misses the split, --gt with nuscenes.
  write_text(dir / "partial.json", R"({"meta": {}, "results": {"208aec0101dc144881ecf50ac878ebdf": []}})");
  const auto partial = run_command(kCli + " eval --format nuscenes --dataroot " + root.string() + " --results " +
                                   (dir / "partial.json").string() + " --out " + (dir / "bad").string());
  EXPECT_EQ(partial.status, 2);
  EXPECT_NE(partial.out.find("misses 311 of the split's 312 samples"), std::string::npos) << partial.out;
  const auto gt = run_command(kCli + " eval --format nuscenes --dataroot " + root.string() + " --gt x --results " +
                              (dir / "trk.json").string());
  EXPECT_EQ(gt.status, 2);
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

}  // namespace
}  // namespace mot3d

namespace mot3d {
namespace {

// `mot3d demo --format nuscenes`: a synthetic dataset root, tracked into a submission, evaluated.
TEST(Cli, TheNuscenesDemoRunsTheWholeLoop) {
  TempDir dir;
  const auto r = run_command(kCli + " demo --format nuscenes --sequences 2 --out " + (dir / "demo").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("mean        AMOTA"), std::string::npos) << r.out;
  for (const char* f : {"v1.0-trainval/sample_annotation.json", "results_det.json", "tracks.json",
                        "metrics/metrics_summary.json", "metrics/metrics_details.json"}) {
    EXPECT_TRUE(fs::exists(dir / "demo" / f)) << f;
  }
  const auto big = run_command(kCli + " simulate --format nuscenes --sequences 151 --out " + (dir / "big").string());
  EXPECT_EQ(big.status, 2);
  EXPECT_NE(big.out.find("at most 150 scenes"), std::string::npos) << big.out;
}

}  // namespace
}  // namespace mot3d

namespace mot3d {
namespace {

// The ego-motion loop from the CLI: a turning ego past parked cars, simulated with its poses, tracked with
// and without them (fewer ID switches with), and bad pose input refused before anything is written.
TEST(Cli, TracksATurningEgoWithItsPosesAndRefusesBadOnes) {
  TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_EQ(run_command(kCli + " simulate --out " + d + " --sequences 2 --frames 100 --cars 0 --pedestrians 0" +
                        " --cyclists 0 --crossing-pairs 0 --parked-cars 16 --ego-speed 8 --ego-yaw-rate 0.35" +
                        " --false-positives 0")
                .status,
            0);
  ASSERT_TRUE(fs::exists(dir / "poses/0001.txt"));
  const auto ids = [&](const std::string& extra, const char* out) {
    const auto t = run_command(kCli + " track " + d + "/detection --classes Car -q --out " + d + "/" + out + extra);
    EXPECT_EQ(t.status, 0) << t.out;
    const auto e = run_command(kCli + " eval --gt " + d + "/label_02 --seqmap " + d + "/seqmap.txt --results " + d +
                               "/" + out + " --classes Car --json " + d + "/" + out + ".json");
    EXPECT_EQ(e.status, 0) << e.out;
    return nlohmann::json::parse(read_text(dir / (std::string(out) + ".json")))["classes"]["car"]["IDS"].get<int>();
  };
  const int without = ids("", "plain");
  const int with = ids(" --poses " + d + "/poses", "posed");
  EXPECT_LT(with, without);
  // A pose file of 10 frames for a sequence with detections up to frame 24, and --oxts without --calib.
  const std::string all_poses = read_text(dir / "poses/0000.txt");
  std::string short_poses;
  for (std::size_t at = 0, line = 0; line < 10; ++line) {
    const std::size_t end = all_poses.find('\n', at) + 1;
    short_poses += all_poses.substr(at, end - at);
    at = end;
  }
  write_text(dir / "bad/0000.txt", short_poses);
  write_text(dir / "bad/0001.txt", read_text(dir / "poses/0001.txt"));
  const auto r = run_command(kCli + " track " + d + "/detection --classes Car --out " + d + "/x --poses " + d + "/bad");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("0000.txt: 10 poses, but sequence 0000 has detections up to frame 24"), std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(dir / "x"));
  EXPECT_EQ(run_command(kCli + " track " + d + "/detection --out " + d + "/x --oxts " + d + "/bad").status, 2);
}

TEST(Cli, TrackCompatAb3dmot2022TracksEveryFrameAndRefusesWhatItCannotHonour) {
  TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_EQ(run_command(kCli + " simulate --out " + d + " --sequences 1 --frames 30").status, 0);
  // Without a seqmap or oxts the sequence's length is unknown: refused, nothing written.
  const auto unknown = run_command(kCli + " track " + d + "/detection --out " + d + "/a --compat ab3dmot-2022");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.out.find("needs its frame range"), std::string::npos) << unknown.out;
  EXPECT_FALSE(fs::exists(dir / "a/data"));
  const auto ok = run_command(kCli + " track " + d + "/detection --out " + d + "/b --seqmap " + d +
                              "/seqmap.txt --compat ab3dmot-2022 --json " + d + "/b.json");
  ASSERT_EQ(ok.status, 0) << ok.out;
  EXPECT_EQ(nlohmann::json::parse(read_text(dir / "b.json"))["frames"].get<int>(), 30);
  // The release's compensation is defined on oxts, not on pose files; other formats have no such mode.
  const auto poses = run_command(kCli + " track " + d + "/detection --out " + d + "/c --seqmap " + d +
                                 "/seqmap.txt --compat ab3dmot-2022 --poses " + d + "/detection");
  EXPECT_EQ(poses.status, 2);
  EXPECT_NE(poses.out.find("not pose files"), std::string::npos) << poses.out;
  EXPECT_EQ(run_command(kCli + " track " + d + "/detection --out " + d + "/c --compat ab3dmot-2020").status, 2);
  EXPECT_EQ(run_command(kCli + " track x.json --format nuscenes --dataroot " + d + " --out " + d +
                        "/c.json --compat ab3dmot-2022")
                .status,
            2);
}

TEST(Cli, TuneWritesAConfigThatTracks) {
  TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_EQ(run_command(kCli + " simulate --out " + d + " --sequences 2 --frames 60").status, 0);
  const auto r = run_command(kCli + " tune " + d + "/detection --gt " + d + "/label_02 --seqmap " + d +
                             "/seqmap.txt --classes Car -p min_hits=1,3 -p two_stage_score=-.inf,0.5 --folds 2 --out " +
                             d + "/best.yaml");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("Car out of fold"), std::string::npos) << r.out;
  EXPECT_EQ(run_command(kCli + " track " + d + "/detection --config " + d + "/best.yaml -q --out " + d + "/t").status,
            0);
  const auto bad = run_command(kCli + " tune " + d + "/detection --gt " + d + "/label_02 --seqmap " + d +
                               "/seqmap.txt -p min_hits=one --out " + d + "/b.yaml");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("min_hits must be an integer, got \"one\""), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir / "b.yaml"));
}

TEST(Cli, PaperPrintsTheTablesAndChecks) {
  MOT3D_REQUIRE_DATA(data);
  const auto r = run_command(kCli + " paper " + (data / "kitti").string() + " --check -j 2");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("Table IV: ablation"), std::string::npos) << r.out;
  TempDir dir;
  const auto bad = run_command(kCli + " paper " + dir.path().string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("seqmap_val.txt"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace mot3d
