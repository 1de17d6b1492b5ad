#include "mot3d/report/eval_report.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace mot3d::report {
namespace {

eval::ClassResult sample() {
  eval::ClassResult r;
  r.cls = eval::kitti_eval_class("car");
  r.evaluated = true;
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

TEST(EvalReport, JsonHasEveryFigureAndNullForNonFinite) {
  auto r = sample();
  r.best.MOTA = -std::numeric_limits<double>::infinity();
  const auto j = nlohmann::json::parse(to_json({r}, eval::EvalOptions{}));
  const auto& car = j["classes"]["car"];
  for (const char* key : {"sAMOTA", "AMOTA", "AMOTP", "MOTA", "MOTP", "MODA", "IDS", "FRAG", "FP", "FN", "TP", "MT",
                          "PT", "ML", "precision", "recall", "F1", "num_gt"}) {
    EXPECT_TRUE(car.contains(key)) << key;
  }
  EXPECT_TRUE(car["MOTA"].is_null());
  EXPECT_EQ(car["curve"].size(), 3u);
  EXPECT_EQ(j["mode"], "3d");
}

TEST(EvalReport, CurvesCsvAndPlots) {
  const std::string csv = curves_csv({sample()});
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "class,threshold,recall,MOTA,sMOTA,MOTP,FP,FN,IDS,precision,F1");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
  testing::TempDir dir;
  const auto files = plot_curves({sample()}, dir.path());
  ASSERT_EQ(files.size(), 4u);
  for (const auto& f : files) {
    const std::string png = testing::read_text(f);
    ASSERT_GT(png.size(), 1000u) << f;
    EXPECT_EQ(png.substr(1, 3), "PNG") << f;
  }
}

TEST(EvalReport, SummaryAveragesRatesAndSumsCounts) {
  auto a = sample();
  auto b = sample();
  b.cls = eval::kitti_eval_class("cyclist");
  b.sAMOTA = 0.5;
  const std::string t = summary_table({a, b});
  EXPECT_NE(t.find("summary"), std::string::npos);
  EXPECT_NE(t.find(fmt::format("{:7.4f}", (a.sAMOTA + 0.5) / 2)), std::string::npos);
  EXPECT_NE(t.find("    18 "), std::string::npos);  // FP 9 + 9
}

}  // namespace
}  // namespace mot3d::report
