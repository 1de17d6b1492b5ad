// The evaluation against AB3DMOT's own printouts, and end to end from detections to the published figures.

#include <gtest/gtest.h>

#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/evaluate_folders.hpp"
#include "mot3d/pipeline/track_sequences.hpp"
#include "mot3d/report/eval_report.hpp"
#include "test_support.hpp"

namespace mot3d {
namespace {

namespace fs = std::filesystem;

std::vector<eval::ClassResult> evaluate(const fs::path& data,
                                        const fs::path& results,
                                        eval::EvalOptions o,
                                        const std::vector<std::string>& classes,
                                        std::size_t* n_seq = nullptr) {
  const auto seqmap = io::read_seqmap((data / "kitti/seqmap_val.txt").string());
  const auto seqs = read_eval_folders(data / "kitti/label_02", results, seqmap);
  if (n_seq != nullptr) *n_seq = seqs.size();
  std::vector<eval::ClassResult> out;
  for (const auto& c : classes) out.push_back(eval::evaluate_class(seqs, eval::kitti_eval_class(c), o));
  return out;
}

TEST(ReferenceEval, CompatPrintoutEqualsAB3DMOTs3dAnd2d) {
  MOT3D_REQUIRE_DATA(data);
  const fs::path ref = data / "reference/ab3dmot_2020_car_val";
  for (const auto& [mode, file] : {std::pair{eval::MatchMode::kIou3d, "eval_3d_iou0.25.txt"},
                                   std::pair{eval::MatchMode::kIou2d, "eval_2d_iou0.5.txt"}}) {
    eval::EvalOptions o;
    o.mode = mode;
    o.threshold = eval::default_threshold(mode);
    o.compat = eval::Compat::kAb3dmot2020;
    std::size_t n = 0;
    const auto results = evaluate(data, ref, o, {"car", "pedestrian", "cyclist"}, &n);
    EXPECT_EQ(report::ab3dmot_report(results, mode, n), testing::read_text(ref / file)) << file;
  }
}

TEST(ReferenceEval, TrackThenEvaluateGivesThePublishedFigures) {
  MOT3D_REQUIRE_DATA(data);
  const Preset& preset = *find_preset("kitti-2020");
  const auto dets = read_detection_folders(
      {data / "kitti/detection/pointrcnn_Car_val", data / "kitti/detection/pointrcnn_Pedestrian_val",
       data / "kitti/detection/pointrcnn_Cyclist_val"},
      kitti_dataset(), std::nullopt);
  TrackRunOptions options;
  options.classes = preset.classes;
  options.threads = 2;
  testing::TempDir dir;
  write_kitti_results(track_sequences(dets, options), options.classes, dir.path());
  eval::EvalOptions o;
  o.compat = eval::Compat::kAb3dmot2020;
  const auto r = evaluate(data, dir.path(), o, {"car", "pedestrian", "cyclist"});
  const auto pct = [](double v) { return std::round(v * 10000.0) / 100.0; };
  // Car: the paper's headline.
  EXPECT_EQ(pct(r[0].sAMOTA), 93.28);
  EXPECT_EQ(pct(r[0].AMOTA), 45.43);
  EXPECT_EQ(pct(r[0].AMOTP), 77.41);
  EXPECT_EQ(pct(r[0].best.MOTA), 86.24);
  EXPECT_EQ(pct(r[0].best.MOTP), 78.43);
  EXPECT_EQ(r[0].best.IDS, 0);
  EXPECT_EQ(r[0].best.FRAG, 15);
  EXPECT_EQ(r[0].best.FP, 365);
  EXPECT_EQ(r[0].best.FN, 788);
  // Pedestrian.
  EXPECT_EQ(pct(r[1].sAMOTA), 74.39);
  EXPECT_EQ(pct(r[1].AMOTA), 29.77);
  EXPECT_EQ(pct(r[1].AMOTP), 53.90);
  EXPECT_EQ(pct(r[1].best.MOTA), 69.50);
  // Cyclist.
  EXPECT_EQ(pct(r[2].sAMOTA), 72.94);
  EXPECT_EQ(pct(r[2].AMOTA), 37.95);
  EXPECT_EQ(pct(r[2].AMOTP), 63.03);

  // The default mode differs only where the drift bites: Car and Pedestrian MOTA/MOTP stay, Cyclist's
  // sAMOTA recovers to about 87.3.
  const auto d = evaluate(data, dir.path(), eval::EvalOptions{}, {"car", "pedestrian", "cyclist"});
  EXPECT_NEAR(d[2].sAMOTA, 0.873, 0.001);
  EXPECT_EQ(pct(d[1].best.MOTA), 69.50);
  for (const double t : {0.5, 0.7}) {
    eval::EvalOptions ot;
    ot.threshold = t;
    const auto rt = evaluate(data, dir.path(), ot, {"car"});
    EXPECT_TRUE(rt[0].evaluated);
    EXPECT_LT(rt[0].sAMOTA, d[0].sAMOTA) << "a stricter IoU threshold cannot score higher";
  }
}

}  // namespace
}  // namespace mot3d
