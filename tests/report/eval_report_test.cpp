#include "mot3d/report/eval_report.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace mot3d::report {
namespace {

eval::ClassResult sample() {
  eval::ClassResult r;
  r.cls = eval::eval_class("car");
  r.has_ground_truth = r.has_tracks = true;
  for (int k = 1; k <= 3; ++k) {
    eval::ClearMetrics m;
    m.threshold = k == 2 ? 10.0 : 10.0 - k;
    m.recall_point = 0.025 * k;
    m.MOTA = 0.1 * k;
    m.sMOTA = 1.0;
    m.MOTP = 0.8;
    m.TP = 100 * k;
    m.FP = 3 * k;
    m.FN = 700 - 100 * k;
    r.curve.push_back(m);
  }
  r.best = r.curve.back();
  r.sAMOTA = 3.0 / 40;
  r.AMOTA = 0.6 / 40;
  r.AMOTP = 2.4 / 40;
  return r;
}

TEST(EvalReport, Ab3dmotLayoutCentresLikePython) {
  const std::string text = ab3dmot_class_report(sample());
  // "evaluation with confidence threshold 9.000000, recall 0.025000" is 62 characters: 9 '=' each side;
  // 63 (a threshold of 10 or more) puts the odd one on the right, as Python's str.center does.
  EXPECT_EQ(text.substr(0, 81), "=========evaluation with confidence threshold 9.000000, recall 0.025000=========\n");
  EXPECT_NE(text.find("\n========evaluation with confidence threshold 10.000000, recall 0.050000=========\n"),
            std::string::npos);
  EXPECT_NE(text.find("1.0000 0.1000 0.8000 0.0000 0.0000     0     0 0.0000 0.0000 0.0000 0.0000   100     3   600\n"),
            std::string::npos);
  EXPECT_NE(text.find("True Positives                                                               300\n"),
            std::string::npos);
  EXPECT_NE(text.find(" sAMOTA  AMOTA  AMOTP \n0.0750 0.0150 0.0600\n"), std::string::npos);
}

/// A real evaluation of a small hand-made scene: two cars, one tracked throughout, one from frame 50 on.
eval::ClassEvaluation small_evaluation() {
  eval::EvalSequence s;
  s.name = "0000";
  s.n_frames = 101;
  for (int f = 0; f < 100; ++f) {
    for (int id = 0; id < 2; ++id) {
      io::KittiObject o;
      o.frame = f;
      o.track_id = id;
      o.type = "Car";
      o.box = Box3D{id * 8.0, 1.6, 10.0 + 0.1 * f, 0.0, 4.0, 1.8, 1.5};
      o.bbox_2d = {100.0 + 300 * id, 100.0, 200.0 + 300 * id, 200.0};
      s.ground_truth.push_back(o);
      if (id == 0 || f >= 50) {
        o.track_id = 10 + id;
        o.score = id == 0 ? 0.9 : 0.6;
        s.tracks.push_back(o);
      }
    }
  }
  return eval::evaluate_all({s}, eval::eval_class("car"), eval::EvalOptions{}, true);
}

TEST(EvalReport, JsonHasEveryFigureAndNullForNonFinite) {
  auto e = small_evaluation();
  e.kitti.best.MOTA = -std::numeric_limits<double>::infinity();
  const auto j = nlohmann::json::parse(to_json({e}, eval::EvalOptions{}, true));
  const auto& car = j["classes"]["car"];
  for (const char* key :
       {"sAMOTA",  "AMOTA",   "AMOTP",       "MOTA",      "MOTP",   "MODA", "IDS",    "FRAG", "FP",   "FN",   "TP",
        "MT",      "PT",      "ML",          "precision", "recall", "F1",   "num_gt", "HOTA", "DetA", "AssA", "LocA",
        "HOTA(0)", "LocA(0)", "HOTALocA(0)", "IDF1",      "IDR",    "IDP",  "IDTP",   "IDFN", "IDFP"}) {
    EXPECT_TRUE(car.contains(key)) << key;
  }
  EXPECT_TRUE(car["MOTA"].is_null());
  EXPECT_FALSE(car["curve"].empty());
  EXPECT_EQ(car["hota_alpha"]["HOTA"].size(), 19u);
  EXPECT_TRUE(car["sequences"].contains("0000"));
  EXPECT_EQ(j["mode"], "3d");
  ASSERT_TRUE(j.contains("null"));  // the JSON says how an undefined figure is written
  EXPECT_NE(j["null"].get<std::string>().find("undefined"), std::string::npos);
  // Perfect boxes: DetRe is the fraction of GT boxes tracked (150 of 200) and LocA 1; AssA averages over the
  // TPs |TPA| / (|TPA| + |FNA| + |FPA|): 1 for the 100 TPs of the first car, 50 / 100 for the 50 of the second.
  EXPECT_NEAR(car["DetRe"].get<double>(), 0.75, 1e-12);
  EXPECT_NEAR(car["LocA"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(car["AssA"].get<double>(), (100.0 + 50 * 0.5) / 150.0, 1e-12);
  EXPECT_NEAR(car["IDF1"].get<double>(), 150.0 / 175.0, 1e-12);
}

TEST(EvalReport, CurvesCsvPlotsAndHtml) {
  const auto e = small_evaluation();
  const std::string csv = curves_csv({e});
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "class,curve,x,metric,value");
  EXPECT_NE(csv.find("car,hota_alpha,0.5,HOTA,"), std::string::npos);
  EXPECT_NE(csv.find("car,recall,0.025,MOTA,"), std::string::npos);
  testing::TempDir dir;
  const auto files = plot_curves({e}, dir.path());
  ASSERT_EQ(files.size(), 8u);
  for (const auto& f : files) {
    const std::string png = testing::read_text(f);
    ASSERT_GT(png.size(), 1000u) << f;
    EXPECT_EQ(png.substr(1, 3), "PNG") << f;
  }
  html_report({e}, eval::EvalOptions{}, dir / "report", "test <report>");
  const std::string html = testing::read_text(dir / "report/index.html");
  EXPECT_NE(html.find("<title>test &lt;report&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<img src=\"car_HOTA_alpha.png\""), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "report/car_DetA_AssA.png"));
}

TEST(EvalReport, SummaryAveragesRatesAndSumsCounts) {
  auto a = small_evaluation();
  auto b = small_evaluation();
  b.kitti.cls = eval::eval_class("cyclist");
  const std::string t = summary_table({a, b}, true);
  EXPECT_NE(t.find("summary"), std::string::npos);
  EXPECT_NE(t.find("car per sequence"), std::string::npos);
  EXPECT_NE(t.find(fmt::format("{:7.2f}", 100 * a.kitti.sAMOTA)), std::string::npos);
}

}  // namespace
}  // namespace mot3d::report
