// The frame viewer's data and page (the page itself is tested in a browser: tests/browser/viewer_test.mjs).

#include "mot3d/report/viewer.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/evaluate_folders.hpp"
#include "test_support.hpp"

namespace mot3d::report {
namespace {

TEST(Viewer, EveryLocatedErrorLandsOnItsFrameAndThePageCarriesThem) {
  MOT3D_REQUIRE_DATA(data);
  const auto seqmap = io::read_seqmap((data / "kitti/seqmap_val.txt").string());
  const auto seqs = read_eval_folders(data / "kitti/label_02", data / "reference/ab3dmot_2020_car_val", seqmap);
  const std::vector<eval::EvalClass> classes = {eval::eval_class("car")};
  const eval::LocatedErrors errors = eval::locate_errors(seqs, classes[0], eval::EvalOptions{});
  const std::vector<SequenceView> views = build_views(seqs, classes, {errors});
  ASSERT_EQ(views.size(), seqs.size());
  std::size_t placed = 0;
  for (std::size_t s = 0; s < views.size(); ++s) {
    EXPECT_EQ(views[s].name, seqs[s].name);
    EXPECT_EQ(views[s].frames.size(), static_cast<std::size_t>(seqs[s].n_frames - 1));  // the seqmap's range
    for (const ViewerFrame& f : views[s].frames) placed += f.errors.size();
  }
  EXPECT_EQ(placed, errors.events.size());  // every error on a frame, none lost at the range's ends
  // The page: the data as JSON inside its script element, nothing left of the template's placeholders.
  const std::string page = viewer_page(views[0], "a <title> & more", "../index.html");
  EXPECT_EQ(page.find('@'), std::string::npos);
  EXPECT_NE(page.find("a &lt;title&gt; &amp; more"), std::string::npos);
  const std::string open = "<script id=\"viewer-data\" type=\"application/json\">";
  const std::size_t a = page.find(open) + open.size(), b = page.find("</script>", a);
  const nlohmann::json j = nlohmann::json::parse(page.substr(a, b - a));
  EXPECT_EQ(j["sequence"], views[0].name);
  EXPECT_EQ(j["frames"].size(), views[0].frames.size());
  std::size_t in_page = 0;
  for (const auto& f : j["frames"]) in_page += f["e"].size();
  std::size_t in_view = 0;
  for (const ViewerFrame& f : views[0].frames) in_view += f.errors.size();
  EXPECT_EQ(in_page, in_view);
  EXPECT_GT(in_view, 0u);
}

TEST(Viewer, DataCannotCloseItsScriptElement) {
  SequenceView v;
  v.name = "</script><script>alert(1)</script>";
  v.frames.resize(1);
  const std::string page = viewer_page(v, "t", "i");
  EXPECT_EQ(page.find("</script><script>alert"), std::string::npos);
}

// Review 3, item 20: a title holding a placeholder's text (a results path with @DATA@ in it) is text, not a
// place to put the data: each placeholder of the template is filled once, where the template has it.
TEST(Viewer, ATitleHoldingAPlaceholderStaysText) {
  SequenceView v;
  v.name = "0000";
  v.frames.resize(1);
  const std::string page = viewer_page(v, "results/@DATA@/@INDEX@", "../index.html");
  EXPECT_NE(page.find("results/@DATA@/@INDEX@"), std::string::npos);
  EXPECT_NE(page.find("\"sequence\":\"0000\""), std::string::npos) << "the data is in the page";
  EXPECT_NE(page.find("../index.html"), std::string::npos);
}

}  // namespace
}  // namespace mot3d::report
