// The report of `mot3d eval --format waymo --report`: its page, plots and a viewer a context carrying every
// error the LEVEL_2 lines count, the detections layer, and its bad requests.

#include "mot3d/report/waymo_report.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mot3d/io/waymo.hpp"
#include "mot3d/pipeline/waymo_eval.hpp"
#include "test_support.hpp"

namespace mot3d::report {
namespace {

namespace fs = std::filesystem;
using testing::read_text;
using testing::TempDir;

nlohmann::json page_data(const std::string& page) {
  const std::string open = "<script id=\"viewer-data\" type=\"application/json\">";
  const std::size_t at = page.find(open);
  EXPECT_NE(at, std::string::npos);
  const std::size_t begin = at + open.size();
  return nlohmann::json::parse(page.substr(begin, page.find("</script>", begin) - begin));
}

TEST(WaymoReport, ThePageTheViewersAndTheirErrorsAreTheLines) {
  MOT3D_REQUIRE_DATA(data);
  const fs::path dir = data / "reference" / "waymo_synth";
  TempDir out;
  WaymoEvalRequest r;
  r.ground_truth = dir / "gt.bin";
  r.results = dir / "pred.bin";
  r.report = out / "report";
  r.detections = dir / "pred.bin";  // any Objects file makes a layer
  r.title = "synth & <test>";
  const WaymoEvalRun run = run_waymo_evaluation(r);
  ASSERT_EQ(run.identity.size(), 4u);  // a report shows HOTA and IDF1

  const std::string index = read_text(out / "report" / "index.html");
  EXPECT_NE(index.find("<h1>synth &amp; &lt;test&gt;</h1>"), std::string::npos);
  for (const eval::WaymoBreakdown& b : run.breakdowns) EXPECT_NE(index.find(b.name), std::string::npos) << b.name;
  EXPECT_NE(index.find("HOTA and IDF1"), std::string::npos);
  for (const char* type : {"TYPE_VEHICLE", "TYPE_PEDESTRIAN", "TYPE_SIGN", "TYPE_CYCLIST"}) {
    for (const char* plot : {"_mota.png", "_errors.png"}) {
      const fs::path png = out / "report" / (std::string(type) + plot);
      EXPECT_GT(fs::file_size(png), 1000u) << png;
      EXPECT_NE(index.find(std::string(type) + plot), std::string::npos);
    }
  }

  // A viewer a context; their errors, by kind, add up to the four LEVEL_2 lines' counts at their cutoffs.
  std::int64_t misses = 0, fps = 0, mismatches = 0;
  for (const eval::WaymoBreakdown& b : run.breakdowns) {
    if (b.range >= 0 || b.level != 2) continue;
    const eval::WaymoCounts& m = b.per_cutoff[static_cast<std::size_t>(b.cutoff)];
    misses += m.num_misses;
    fps += m.num_fps;
    mismatches += m.num_mismatches;
  }
  std::int64_t seen[4] = {0, 0, 0, 0}, detections = 0;
  std::size_t pages = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(out / "report" / "sequences")) {
    ++pages;
    EXPECT_NE(index.find("sequences/" + e.path().filename().string()), std::string::npos);
    const nlohmann::json j = page_data(read_text(e.path()));
    EXPECT_EQ(j["sequence"], e.path().stem().string());
    EXPECT_TRUE(j["has_detections"].get<bool>());
    for (const auto& f : j["frames"]) {
      for (const auto& x : f["e"]) ++seen[x[0].get<int>()];
      detections += static_cast<std::int64_t>(f["d"].size());
    }
  }
  EXPECT_EQ(pages, run.contexts);
  EXPECT_EQ(seen[static_cast<int>(eval::ErrorKind::kMiss)], misses);
  EXPECT_EQ(seen[static_cast<int>(eval::ErrorKind::kFalsePositive)], fps);
  EXPECT_EQ(seen[static_cast<int>(eval::ErrorKind::kIdSwitch)], mismatches);
  EXPECT_EQ(seen[static_cast<int>(eval::ErrorKind::kFragmentation)], 0);
  EXPECT_GT(mismatches, 0);
  // Every box of a known type is on the layer (pred.bin's are all at the contexts' frames).
  std::int64_t known = 0;
  io::for_each_waymo_object(
      dir / "pred.bin", [&](io::WaymoObject&& o, std::size_t) { known += o.type != io::WaymoType::kUnknown ? 1 : 0; });
  EXPECT_LT(known, run.prediction_boxes);  // the set has TYPE_UNKNOWN boxes, not drawn
  EXPECT_EQ(detections, known);
}

TEST(WaymoReport, TheViewerDrawsForwardUpAndUsesDecimalTrackIds) {
  eval::WaymoEvalInput input;
  io::WaymoObject o;
  o.context_name = "c";
  o.timestamp_micros = 5;
  o.center_x = 20.0;  // ahead
  o.center_y = 3.0;   // to the left
  o.length = 4.0;
  o.width = 2.0;
  o.height = 1.5;
  o.heading = 0.0;
  o.type = io::WaymoType::kVehicle;
  o.id = "g";
  input.add_ground_truth(o);
  o.id = "41";
  input.add_prediction(o);
  const std::vector<eval::WaymoContext> contexts = std::move(input).finish();
  const std::vector<eval::WaymoBreakdown> lines = eval::evaluate_waymo_tracking(contexts);
  const std::vector<SequenceView> views = waymo_views(contexts, lines);
  ASSERT_EQ(views.size(), 1u);
  ASSERT_EQ(views[0].frames.size(), 1u);
  const ViewerBox& t = views[0].frames[0].tracks.at(0);
  EXPECT_EQ(t.id, 41);
  EXPECT_DOUBLE_EQ(t.x, -3.0);  // left of the ego: negative x, the viewer's right being +x
  EXPECT_DOUBLE_EQ(t.z, 20.0);  // ahead: up
  // Heading 0 points forward: the footprint's length runs along the viewer's z, (cos yaw, -sin yaw) = (0, 1).
  EXPECT_NEAR(std::cos(t.yaw), 0.0, 1e-12);
  EXPECT_NEAR(-std::sin(t.yaw), 1.0, 1e-12);
  EXPECT_TRUE(views[0].frames[0].errors.empty());  // a perfect match
  EXPECT_NE(viewer_page(views[0], "t", "i").find("vehicle frame (forward up"), std::string::npos);
}

TEST(WaymoReport, DetectionsOrATitleNeedAReportAndNoOutputIsAnInput) {
  MOT3D_REQUIRE_DATA(data);
  const fs::path dir = data / "reference" / "waymo_synth";
  WaymoEvalRequest r;
  r.ground_truth = dir / "gt.bin";
  r.results = dir / "pred.bin";
  r.detections = dir / "pred.bin";
  EXPECT_THROW((void)run_waymo_evaluation(r), std::invalid_argument);
  r.detections.reset();
  r.title = "t";
  EXPECT_THROW((void)run_waymo_evaluation(r), std::invalid_argument);
  r.title.reset();
  r.report = dir / "gt.bin";
  EXPECT_THROW((void)run_waymo_evaluation(r), std::invalid_argument);
}

}  // namespace
}  // namespace mot3d::report
