// Whole-process speed work (issue 29) through the CLI: the options it adds do what they say and change no
// figure, and the errors a run reports do not depend on them.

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

nlohmann::json without_eval_time(const fs::path& summary) {
  nlohmann::json j = nlohmann::json::parse(read_text(summary));
  j.erase("eval_time");
  return j;
}

TEST(CliSpeed, NuscenesEvaluationOnSeveralThreadsWritesTheSameFiles) {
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

TEST(CliSpeed, AnErrorIsTheSameWhateverTheThreads) {
  MOT3D_REQUIRE_DATA(data);
  TempDir dir;
  const fs::path synth = data / "reference/nuscenes_devkit_synth";
  fs::create_directories(dir / "root");
  fs::copy(synth / "v1.0-trainval", dir / "root/v1.0-trainval");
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

TEST(CliSpeed, ThreadsAreRefusedWhereTheyWouldBeIgnored) {
  TempDir dir;
  write_text(dir / "gt/0000.txt", "0 0 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0\n");
  write_text(dir / "res/0000.txt", "0 1 Car 0 0 0 100 100 200 200 1.5 1.8 4 0 1.6 10 0 0.9\n");
  const auto r =
      run_command(kCli + " eval --gt " + (dir / "gt").string() + " --results " + (dir / "res").string() + " -j 2");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--threads is for --format nuscenes"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace mot3d
