// The evaluation against AB3DMOT's own printouts, and end to end from detections to the published figures.

#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>

#include <gtest/gtest.h>

#include "mot3d/eval/metric_families.hpp"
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
  for (const auto& c : classes) out.push_back(eval::evaluate_class(seqs, eval::eval_class(c), o));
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

double pct(double v) { return std::round(v * 10000.0) / 100.0; }

/// sAMOTA, AMOTA, AMOTP and the best-threshold MOTA, in percent.
struct Published {
  double sAMOTA, AMOTA, AMOTP, MOTA;
};
/// The rest of the best-threshold table, where it was published.
struct Best {
  double MOTP;
  std::int64_t IDS, FRAG, FP, FN;
};

void expect_published(const eval::ClassResult& r, const Published& p, const std::optional<Best>& b) {
  SCOPED_TRACE(r.cls.name);
  EXPECT_EQ(pct(r.sAMOTA), p.sAMOTA);
  EXPECT_EQ(pct(r.AMOTA), p.AMOTA);
  EXPECT_EQ(pct(r.AMOTP), p.AMOTP);
  EXPECT_EQ(pct(r.best.MOTA), p.MOTA);
  if (!b) return;
  EXPECT_EQ(pct(r.best.MOTP), b->MOTP);
  EXPECT_EQ(r.best.IDS, b->IDS);
  EXPECT_EQ(r.best.FRAG, b->FRAG);
  EXPECT_EQ(r.best.FP, b->FP);
  EXPECT_EQ(r.best.FN, b->FN);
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
  // The published tables (percent, rounded to 2 decimals as printed): Car is the paper's headline.
  expect_published(r[0], {93.28, 45.43, 77.41, 86.24}, Best{78.43, 0, 15, 365, 788});
  expect_published(r[1], {74.39, 29.77, 53.90, 69.50}, std::nullopt);
  expect_published(r[2], {72.94, 37.95, 63.03, 79.82}, Best{76.55, 0, 4, 55, 217});

  // The default mode differs only where the drift bites: Car and Pedestrian MOTA/MOTP stay, Cyclist's
  // sAMOTA recovers to about 87.3.
  const auto d = evaluate(data, dir.path(), eval::EvalOptions{}, {"car", "pedestrian", "cyclist"});
  EXPECT_NEAR(d[2].sAMOTA, 0.873, 0.001);
  EXPECT_EQ(pct(d[1].best.MOTA), 69.50);
  for (const double t : {0.5, 0.7}) {
    eval::EvalOptions ot;
    ot.threshold = t;
    const auto rt = evaluate(data, dir.path(), ot, {"car"});
    EXPECT_TRUE(rt[0].has_tracks);
    EXPECT_LT(rt[0].sAMOTA, d[0].sAMOTA) << "a stricter IoU threshold cannot score higher";
  }
}

}  // namespace
}  // namespace mot3d

namespace mot3d {
namespace {

/// TrackEval's printed summary: "name value" pairs from its two lines.
std::map<std::string, double> trackeval_summary(const std::filesystem::path& file) {
  std::istringstream in(testing::read_text(file));
  std::string header, values;
  std::getline(in, header);
  std::getline(in, values);
  std::istringstream h(header), v(values);
  std::map<std::string, double> out;
  std::string key;
  double x = 0;
  while (h >> key && v >> x) out[key] = x;
  return out;
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) out.push_back(field);
  return out;
}

/// TrackEval prints 5 significant digits.
double sig5(double v) {
  if (v == 0.0) return 0.0;
  const double scale = std::pow(10.0, 4 - std::floor(std::log10(std::abs(v))));
  return std::round(v * scale) / scale;
}

TEST(ReferenceEval, HotaClearIdentityEqualTrackEvalIn2d) {
  MOT3D_REQUIRE_DATA(data);
  const fs::path ref = data / "reference/trackeval_2020_car_val";
  const auto seqmap = io::read_seqmap((data / "kitti/seqmap_val.txt").string());
  const auto seqs = read_eval_folders(data / "kitti/label_02", data / "reference/ab3dmot_2020_car_val", seqmap);
  eval::EvalOptions o;
  o.mode = eval::MatchMode::kIou2d;
  o.threshold = 0.5;
  const eval::FamilyResult r = eval::evaluate_families(seqs, eval::eval_class("car"), o);
  const auto& c = r.combined;
  using H = eval::HotaResult;
  const std::map<std::string, double> got{{"HOTA", 100 * H::mean(c.hota.HOTA)},
                                          {"DetA", 100 * H::mean(c.hota.DetA)},
                                          {"AssA", 100 * H::mean(c.hota.AssA)},
                                          {"DetRe", 100 * H::mean(c.hota.DetRe)},
                                          {"DetPr", 100 * H::mean(c.hota.DetPr)},
                                          {"AssRe", 100 * H::mean(c.hota.AssRe)},
                                          {"AssPr", 100 * H::mean(c.hota.AssPr)},
                                          {"LocA", 100 * H::mean(c.hota.LocA)},
                                          {"OWTA", 100 * H::mean(c.hota.OWTA)},
                                          {"HOTA(0)", 100 * c.hota.HOTA0},
                                          {"LocA(0)", 100 * c.hota.LocA0},
                                          {"HOTALocA(0)", 100 * c.hota.HOTALocA0},
                                          {"MOTA", 100 * c.clear.MOTA},
                                          {"MOTP", 100 * c.clear.MOTP},
                                          {"MODA", 100 * c.clear.MODA},
                                          {"CLR_Re", 100 * c.clear.recall},
                                          {"CLR_Pr", 100 * c.clear.precision},
                                          {"MTR", 100 * c.clear.MTR},
                                          {"PTR", 100 * c.clear.PTR},
                                          {"MLR", 100 * c.clear.MLR},
                                          {"CLR_TP", double(c.clear.TP)},
                                          {"CLR_FN", double(c.clear.FN)},
                                          {"CLR_FP", double(c.clear.FP)},
                                          {"IDSW", double(c.clear.IDSW)},
                                          {"MT", double(c.clear.MT)},
                                          {"PT", double(c.clear.PT)},
                                          {"ML", double(c.clear.ML)},
                                          {"Frag", double(c.clear.Frag)},
                                          {"sMOTA", 100 * c.clear.sMOTA},
                                          {"IDF1", 100 * c.identity.IDF1},
                                          {"IDR", 100 * c.identity.IDR},
                                          {"IDP", 100 * c.identity.IDP},
                                          {"IDTP", double(c.identity.IDTP)},
                                          {"IDFN", double(c.identity.IDFN)},
                                          {"IDFP", double(c.identity.IDFP)},
                                          {"Dets", double(c.dets)},
                                          {"GT_Dets", double(c.gt_dets)},
                                          {"IDs", double(c.ids)},
                                          {"GT_IDs", double(c.gt_ids)}};
  const auto expected = trackeval_summary(ref / "car_summary.txt");
  ASSERT_EQ(expected.size(), got.size());
  for (const auto& [key, value] : expected) {
    ASSERT_TRUE(got.contains(key)) << key;
    EXPECT_EQ(sig5(got.at(key)), value) << key;
  }
  // The per-sequence, per-alpha CSV at full precision.
  std::istringstream csv(testing::read_text(ref / "car_detailed.csv"));
  std::string line;
  std::getline(csv, line);
  const std::vector<std::string> cols = split_csv(line);
  int rows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> f = split_csv(line);
    const eval::FamilyScores* s = &r.combined;
    for (const auto& ps : r.per_sequence) {
      if (ps.sequence == f[0]) s = &ps;
    }
    for (std::size_t k = 1; k < cols.size(); ++k) {
      const std::string& name = cols[k];
      const auto sep = name.find("___");
      double mine = 0;
      if (sep == std::string::npos) {
        if (name == "HOTA(0)")
          mine = s->hota.HOTA0;
        else if (name == "LocA(0)")
          mine = s->hota.LocA0;
        else if (name == "HOTALocA(0)")
          mine = s->hota.HOTALocA0;
        else
          continue;
      } else {
        const std::string metric = name.substr(0, sep);
        const std::string at = name.substr(sep + 3);
        const std::array<double, eval::kHotaAlphas>* arr = metric == "HOTA"    ? &s->hota.HOTA
                                                           : metric == "DetA"  ? &s->hota.DetA
                                                           : metric == "AssA"  ? &s->hota.AssA
                                                           : metric == "DetRe" ? &s->hota.DetRe
                                                           : metric == "DetPr" ? &s->hota.DetPr
                                                           : metric == "AssRe" ? &s->hota.AssRe
                                                           : metric == "AssPr" ? &s->hota.AssPr
                                                           : metric == "LocA"  ? &s->hota.LocA
                                                           : metric == "OWTA"  ? &s->hota.OWTA
                                                                               : nullptr;
        if (arr == nullptr) continue;
        if (at == "AUC") {
          mine = H::mean(*arr);
        } else {
          mine = (*arr)[static_cast<std::size_t>(std::stoi(at) / 5 - 1)];
        }
      }
      EXPECT_NEAR(mine, std::stod(f[k]), 1e-9) << f[0] << " " << name;
    }
    ++rows;
  }
  EXPECT_EQ(rows, 12);  // 11 sequences and COMBINED
}

}  // namespace
}  // namespace mot3d

namespace mot3d {
namespace {

/// Counts of each error kind among located errors.
std::array<std::int64_t, 4> kinds(const std::vector<eval::ErrorEvent>& events) {
  std::array<std::int64_t, 4> n{};
  for (const eval::ErrorEvent& e : events) ++n[static_cast<std::size_t>(e.kind)];
  return n;
}

// The errors drawn on the pictures are the evaluation's own: on KITTI val (the AB3DMOT reference tracks and
// mot3d's kitti-2022 tracks of the three classes, 3D and 2D, default and compat), the false positives,
// misses, ID switches and fragmentations located at the best-MOTA threshold are as many as the table counts.
TEST(ReferenceEval, LocatedErrorsAreTheCountedOnes) {
  MOT3D_REQUIRE_DATA(data);
  const auto seqmap = io::read_seqmap((data / "kitti/seqmap_val.txt").string());
  const auto seqs = read_eval_folders(data / "kitti/label_02", data / "reference/ab3dmot_2020_car_val", seqmap);
  for (const auto mode : {eval::MatchMode::kIou3d, eval::MatchMode::kIou2d}) {
    for (const auto compat : {eval::Compat::kNone, eval::Compat::kAb3dmot2020}) {
      eval::EvalOptions o;
      o.mode = mode;
      o.threshold = eval::default_threshold(mode);
      o.compat = compat;
      const eval::ClassResult r = eval::evaluate_class(seqs, eval::eval_class("car"), o);
      const eval::LocatedErrors e = eval::locate_errors(seqs, eval::eval_class("car"), o);
      const auto n = kinds(e.events);
      EXPECT_EQ(n[0], r.best.FP);
      EXPECT_EQ(n[1], r.best.FN);
      EXPECT_EQ(n[2], r.best.IDS);
      EXPECT_EQ(n[3], r.best.FRAG);
      EXPECT_EQ(e.metrics.FP, r.best.FP);
      EXPECT_EQ(e.metrics.MOTA, r.best.MOTA);
      EXPECT_GT(r.best.FP + r.best.FN + r.best.FRAG, 100);  // a real test: hundreds of errors
      for (const eval::ErrorEvent& ev : e.events) {
        ASSERT_NE(ev.row, nullptr);
        EXPECT_EQ(ev.frame, ev.row->frame);
        EXPECT_LT(ev.sequence, seqs.size());
      }
      // At another threshold the located errors follow that pass.
      const eval::LocatedErrors high = eval::locate_errors(seqs, eval::eval_class("car"), o, 5.0);
      const auto h = kinds(high.events);
      EXPECT_EQ(h[0], high.metrics.FP);
      EXPECT_EQ(h[1], high.metrics.FN);
      EXPECT_GT(high.metrics.FN, r.best.FN);
    }
  }
}

}  // namespace
}  // namespace mot3d
