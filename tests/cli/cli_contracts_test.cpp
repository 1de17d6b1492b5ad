// The CLI's contracts from a demanding user's point of view: every preset's demo runs end to end, every
// class a preset writes is evaluable, refused combinations are refused, undefined figures say n/a, and
// mistakes (unknown subcommands, repeated inputs, output errors) are reported rather than ignored.

#include <set>
#include <sstream>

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

TEST(CliContracts, EveryPresetsDemoRunsEndToEnd) {
  for (const char* preset : {"kitti-2020", "kitti-paper", "kitti-2022", "nuscenes-2022"}) {
    TempDir dir;
    const auto r =
        run_command(kCli + " demo --preset " + preset + " --out " + dir.path().string() + " --sequences 1 --frames 40");
    ASSERT_EQ(r.status, 0) << preset << "\n" << r.out;
    EXPECT_NE(r.out.find("summary"), std::string::npos) << r.out;
    EXPECT_TRUE(fs::exists(dir / "report/index.html")) << "the demo says it writes report/";
    EXPECT_NE(r.out.find("/report/index.html"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("/plots"), std::string::npos) << "it writes no plots/ folder: " << r.out;
  }
  TempDir dir;
  const auto n =
      run_command(kCli + " demo --preset nuscenes-2022 --out " + dir.path().string() + " --sequences 1 --frames 40");
  // nuScenes names the KITTI cyclist class Bicycle: the generated labels and the tracks agree, and it is scored.
  EXPECT_NE(n.out.find("\nbicycle "), std::string::npos) << n.out;
  EXPECT_NE(read_text(dir / "label_02/0000.txt").find(" Bicycle "), std::string::npos);
  EXPECT_EQ(run_command(kCli + " demo --sequences 0 --out " + (dir / "z").string()).status, 2);
}

TEST(CliContracts, EveryClassAPresetTracksIsEvaluableWithBothProtocols) {
  TempDir dir;
  ASSERT_EQ(run_command(kCli + " demo --preset nuscenes-2022 --out " + dir.path().string() +
                        " --sequences 1 --frames 30 -j 1")
                .status,
            0);
  const std::string gt = " --gt " + (dir / "label_02").string() + " --results " + (dir / "tracks").string();
  for (const char* protocol : {"kitti", "nuscenes"}) {
    const auto r = run_command(kCli + " eval" + gt + " --protocol " + protocol +
                               " --classes car,pedestrian,bicycle,motorcycle,bus,trailer,truck");
    EXPECT_EQ(r.status, 0) << protocol << "\n" << r.out;
  }
  // Unknown type words are one error in both protocols, with file and line.
  write_text(dir / "tracks/data/0000.txt", "0 1 Boat 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0 0.9\n");
  for (const char* protocol : {"kitti", "nuscenes"}) {
    const auto r = run_command(kCli + " eval" + gt + " --protocol " + protocol + " --classes car");
    EXPECT_EQ(r.status, 2) << protocol;
    EXPECT_NE(r.out.find("0000.txt:1:3: unknown object type \"Boat\" in tracking results"), std::string::npos) << r.out;
  }
}

TEST(CliContracts, NuscenesProtocolRefusesWhatItCannotDo) {
  TempDir dir;
  write_text(dir / "gt/0000.txt", "0 0 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0\n");
  write_text(dir / "res/0000.txt", "0 1 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0 0.9\n");
  const std::string base =
      kCli + " eval --protocol nuscenes --gt " + (dir / "gt").string() + " --results " + (dir / "res").string();
  for (const std::string& option :
       {" --report " + (dir / "r").string(), " --plots " + (dir / "p").string(),
        " --curves " + (dir / "c.csv").string(), std::string(" --per-sequence"), std::string(" --compat ab3dmot-2020"),
        std::string(" --mode 2d"), std::string(" --verbose"), " --ab3dmot-report " + (dir / "a.txt").string()}) {
    const auto r = run_command(base + option);
    EXPECT_EQ(r.status, 2) << option << "\n" << r.out;
    EXPECT_NE(r.out.find("the nuscenes protocol does not support"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(dir / "r"));
  EXPECT_FALSE(fs::exists(dir / "c.csv"));
  EXPECT_EQ(run_command(base + " --json " + (dir / "n.json").string()).status, 0);
}

TEST(CliContracts, TheReportIsTitledByTheResultsAsGivenOrByTitle) {
  TempDir dir;
  write_text(dir / "gt/0000.txt", "0 0 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0\n");
  write_text(dir / "res/0000.txt", "0 1 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0 0.9\n");
  const std::string in_dir = "cd " + dir.path().string() + " && " + kCli + " eval --gt gt --results res --classes car";
  ASSERT_EQ(run_command(in_dir + " --report r").status, 0);
  EXPECT_NE(read_text(dir / "r/index.html").find("<title>mot3d evaluation: res</title>"), std::string::npos)
      << "the results folder as the user typed it, not made absolute";
  EXPECT_NE(read_text(dir / "r/sequences/0000.html").find("<h1>mot3d evaluation: res: sequence 0000</h1>"),
            std::string::npos);
  ASSERT_EQ(run_command(in_dir + " --report t --title 'Run 7 & co'").status, 0);
  EXPECT_NE(read_text(dir / "t/index.html").find("<title>Run 7 &amp; co</title>"), std::string::npos);
  const auto no_report = run_command(in_dir + " --title x");
  EXPECT_EQ(no_report.status, 2);
  EXPECT_NE(no_report.out.find("--title names the report: give --report too"), std::string::npos) << no_report.out;
  // The demo's report names the demo, not the folder it was written to.
  ASSERT_EQ(run_command(kCli + " demo --out " + (dir / "demo").string() + " --sequences 1 --frames 20").status, 0);
  const std::string page = read_text(dir / "demo/report/index.html");
  EXPECT_NE(page.find("<title>mot3d demo: 1 synthetic sequence (seed 2020), tracked with kitti-2022</title>"),
            std::string::npos);
  EXPECT_EQ(page.find(dir.path().string()), std::string::npos);
}

TEST(CliContracts, ClassesWithoutMatchesCountEveryMissAndUndefinedFiguresSayNA) {
  TempDir dir;
  // Car: tracked; Pedestrian: ground truth, no tracks; Cyclist: neither.
  write_text(dir / "gt/0000.txt",
             "0 0 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0\n"
             "0 1 Pedestrian 0 0 0 300 100 330 200 1.7 0.6 0.8 5 1.6 12 0\n"
             "1 1 Pedestrian 0 0 0 300 100 330 200 1.7 0.6 0.8 5 1.6 12 0\n");
  write_text(dir / "res/0000.txt", "0 7 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0 0.9\n");
  const std::string base = kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "res").string();
  const auto k = run_command(base + " --json " + (dir / "k.json").string() + " --per-sequence");
  ASSERT_EQ(k.status, 0) << k.out;
  EXPECT_EQ(k.out.find("inf"), std::string::npos) << "no -inf in the table: " << k.out;
  EXPECT_NE(k.out.find("cyclist         n/a     n/a     n/a     n/a     n/a"), std::string::npos) << k.out;
  const auto j = nlohmann::json::parse(read_text(dir / "k.json"));
  EXPECT_EQ(j["classes"]["pedestrian"]["FN"], 2);
  EXPECT_EQ(j["classes"]["pedestrian"]["sAMOTA"].get<double>(), 0.0);
  EXPECT_TRUE(j["classes"]["cyclist"]["MOTA"].is_null());
  EXPECT_TRUE(j["classes"]["cyclist"]["LocA"].is_null()) << "no true positive: LocA is undefined, not 1";
  EXPECT_EQ(j["summary"]["classes"], nlohmann::json({"car", "pedestrian"}));
  EXPECT_EQ(j["summary"]["FN"], 2);
  EXPECT_DOUBLE_EQ(j["summary"]["MOTA"].get<double>(), 0.5) << "mean of car 1 and pedestrian 0; cyclist left out";
  // The nuScenes protocol counts the pedestrians it never matched as misses.
  const auto n =
      run_command(base + " --protocol nuscenes --classes car,pedestrian --json " + (dir / "n.json").string());
  ASSERT_EQ(n.status, 0) << n.out;
  const auto nj = nlohmann::json::parse(read_text(dir / "n.json"));
  EXPECT_EQ(nj["classes"]["pedestrian"]["FN"], 2);
  EXPECT_EQ(nj["classes"]["pedestrian"]["matches"], 0);
}

TEST(CliContracts, MistakesAreReportedNotIgnored) {
  TempDir dir;
  write_text(dir / "dets/0000.txt", "0,2,100,100,200,200,0.9,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n");
  auto r = run_command(kCli + " foo");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("unknown subcommand \"foo\""), std::string::npos) << r.out;
  EXPECT_EQ(run_command(kCli + " presets >/dev/full").status, 1) << "a failed write to stdout is a failure";
  r = run_command(kCli + " track " + (dir / "dets").string() + " " + (dir / "dets").string() + " --out " +
                  (dir / "out").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("detection folder given twice"), std::string::npos) << r.out;
  write_text(dir / "gt/0000.txt", "0 0 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0\n");
  const std::string eval = kCli + " eval --gt " + (dir / "gt").string() + " --results ";
  r = run_command(eval + (dir / "gt").string() + " --classes car,Car");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("class \"Car\" given twice"), std::string::npos) << r.out;
  write_text(dir / "wrong/README.md", "not results\n");
  r = run_command(eval + (dir / "wrong").string());
  EXPECT_EQ(r.status, 2) << "a folder with no results file of any sequence is a wrong folder";
  EXPECT_NE(r.out.find("no results file for any of the 1 sequences"), std::string::npos) << r.out;
  for (const char* t : {"-1", "0", "nan", "1.5", "inf"}) {
    r = run_command(eval + (dir / "gt").string() + " --threshold " + t);
    EXPECT_EQ(r.status, 2) << t << ": " << r.out;
    EXPECT_NE(r.out.find("threshold"), std::string::npos) << r.out;
  }
  r = run_command(eval + (dir / "gt").string() + " -q");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "") << "-q prints nothing";
  r = run_command(eval + (dir / "gt").string() + " --json /proc/mot3d.json");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("/proc/mot3d.json: cannot write: "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(".tmp"), std::string::npos) << r.out;
  // A frame outside the seqmap is reported with its line.
  write_text(dir / "seqmap.txt", "0000 empty 000000 000001\n");
  write_text(dir / "dets2/0000.txt",
             "0,2,100,100,200,200,0.9,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n"
             "5,2,100,100,200,200,0.9,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n");
  r = run_command(kCli + " track " + (dir / "dets2").string() + " --seqmap " + (dir / "seqmap.txt").string() +
                  " --out " + (dir / "o2").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("0000.txt:2:1: frame 5 is outside the seqmap's range"), std::string::npos) << r.out;
}

TEST(CliContracts, SimulateCountsCrossingPairsAsPedestrians) {
  TempDir dir;
  ASSERT_EQ(run_command(kCli + " simulate --out " + dir.path().string() + " --sequences 1 --pedestrians 0").status, 0);
  EXPECT_EQ(read_text(dir / "label_02/0000.txt").find("Pedestrian"), std::string::npos);
  ASSERT_EQ(run_command(kCli + " simulate --out " + (dir / "b").string() +
                        " --sequences 1 --pedestrians 4 --crossing-pairs 2 --cars 0 --cyclists 0")
                .status,
            0);
  std::set<std::string> ids;
  const std::string labels = read_text(dir / "b/label_02/0000.txt");
  std::istringstream in(labels);
  for (std::string line; std::getline(in, line);) {
    std::istringstream f(line);
    std::string frame, id, type;
    f >> frame >> id >> type;
    if (type == "Pedestrian") ids.insert(id);
  }
  EXPECT_EQ(ids.size(), 4u) << "four pedestrians, two of them crossing pairs";
}

TEST(CliContracts, PresetsPrintsTheResolvedSettingsOfAConfig) {
  TempDir dir;
  write_text(dir / "c.yaml", "preset: kitti-2022\ndefault: {metric: iou_3d}\nclasses:\n  Car: {threshold: 0.5}\n");
  const auto r = run_command(kCli + " presets --config " + (dir / "c.yaml").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("Car         iou_3d         0.5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("measurement_variance"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(not usable: threshold for iou_3d must be in (0, 1], got -0.4)"), std::string::npos) << r.out;
  // Tracking only Car works; Pedestrian stops the run at the config line that broke it.
  write_text(dir / "dets/0000.txt", "0,2,100,100,200,200,0.9,1.5,1.8,4.0,0,1.6,10,0.1,0.1\n");
  const std::string track =
      kCli + " track " + (dir / "dets").string() + " --config " + (dir / "c.yaml").string() + " --out ";
  EXPECT_EQ(run_command(track + (dir / "o").string() + " --classes Car").status, 0);
  const auto bad = run_command(track + (dir / "o2").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("c.yaml:2:10: class Pedestrian: threshold for iou_3d"), std::string::npos) << bad.out;
}

// The nuScenes evaluation's --threads (issue 29): the same files and the same errors for any count.
nlohmann::json without_eval_time(const fs::path& summary) {
  nlohmann::json j = nlohmann::json::parse(read_text(summary));
  j.erase("eval_time");
  return j;
}

TEST(CliContracts, NuscenesEvaluationOnSeveralThreadsWritesTheSameFiles) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  const fs::path root = data / "reference/nuscenes_devkit_synth";
  const std::string base = kCli + " eval --format nuscenes --dataroot " + root.string() + " --results " +
                           (root / "results_trk.json").string() + " -q --out ";
  for (const char* compat : {"", " --compat nuscenes-devkit"}) {
    ASSERT_EQ(run_command(base + (dir / "one").string() + compat).status, 0);
    for (const char* threads : {"2", "7"}) {
      const fs::path out = dir / (std::string("j") + threads);
      const auto r = run_command(base + out.string() + compat + " -j " + threads);
      ASSERT_EQ(r.status, 0) << r.out;
      EXPECT_EQ(read_text(out / "metrics_details.json"), read_text(dir / "one/metrics_details.json")) << compat;
      EXPECT_EQ(read_text(out / "metrics_hota_idf1.json"), read_text(dir / "one/metrics_hota_idf1.json")) << compat;
      EXPECT_EQ(without_eval_time(out / "metrics_summary.json"), without_eval_time(dir / "one/metrics_summary.json"));
    }
  }
}

TEST(CliContracts, AnErrorIsTheSameWhateverTheThreads) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  (void)testing::copy_synthetic_nuscenes_tables(data, dir / "root");
  write_text(dir / "bad.json", "{\"meta\": {}, \"results\": {\"x\": [}");
  const std::string bad_submission = kCli + " eval --format nuscenes --dataroot " + (dir / "root").string() +
                                     " --results " + (dir / "bad.json").string();
  const auto one = run_command(bad_submission);
  const auto two = run_command(bad_submission + " -j 2");
  EXPECT_EQ(one.status, 2);
  EXPECT_EQ(two.status, 2);
  EXPECT_EQ(two.out, one.out) << "the submission's error, with or without a second thread";
  // A bad table and a bad submission: the table's error first, as a one-thread run reads them.
  write_text(dir / "root/v1.0-trainval/scene.json", "[{\"token\": 1}]");
  const auto both_one = run_command(bad_submission);
  const auto both_two = run_command(bad_submission + " -j 2");
  EXPECT_EQ(both_two.status, 2);
  EXPECT_NE(both_two.out.find("scene.json"), std::string::npos) << both_two.out;
  EXPECT_EQ(both_two.out, both_one.out);
}

TEST(CliContracts, ThreadsAreRefusedWhereTheyWouldBeIgnored) {
  TempDir dir;
  write_text(dir / "gt/0000.txt", "0 0 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0\n");
  write_text(dir / "res/0000.txt", "0 1 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0 0.9\n");
  const auto r =
      run_command(kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "res").string() + " -j 2");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--threads is for --format nuscenes"), std::string::npos) << r.out;
}

// cairo and libpng (and the 17 libraries cairo brings) are loaded when the first picture is drawn, not at
// start: a command that draws nothing never maps them, one that draws does. The dynamic loader's own log
// (LD_DEBUG=libs, on standard error) names every library it initialises.
TEST(CliContracts, OnlyACommandThatDrawsLoadsTheGraphicsLibraries) {
  const auto loads_cairo = [](const testing::CommandResult& r) {
    return r.out.find("calling init: ") != std::string::npos && r.out.find("libcairo.so") != std::string::npos;
  };
  const auto presets = run_command("LD_DEBUG=libs " + kCli + " presets");
  ASSERT_EQ(presets.status, 0) << presets.out;
  ASSERT_NE(presets.out.find("calling init: "), std::string::npos) << "no loader log: " << presets.out;
  EXPECT_FALSE(loads_cairo(presets)) << presets.out;
  TempDir dir;
  const auto demo =
      run_command("LD_DEBUG=libs " + kCli + " demo --out " + dir.path().string() + " --sequences 1 --frames 20");
  ASSERT_EQ(demo.status, 0) << demo.out;
  EXPECT_TRUE(loads_cairo(demo)) << "the demo's report draws its plots";
}

}  // namespace
}  // namespace mot3d
