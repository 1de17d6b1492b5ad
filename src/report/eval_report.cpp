#include "mot3d/report/eval_report.hpp"

#include <cmath>
#include <iterator>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mot3d/eval/hota.hpp"
#include "mot3d/io/atomic_file.hpp"
#include "plot.hpp"

namespace mot3d::report {
namespace {

using eval::ClassResult;
using eval::ClearMetrics;

/// Python's str.center(width, fill).
std::string centred(const std::string& s, std::size_t width, char fill) {
  if (s.size() >= width) return s;
  const std::size_t marg = width - s.size();
  const std::size_t left = marg / 2 + (marg & width & 1);
  return std::string(left, fill) + s + std::string(marg - left, fill);
}

void entry(fmt::memory_buffer& out, const std::string& key, double v) {
  fmt::format_to(std::back_inserter(out), "{:<70}{:10.4f}\n", key, v);
}
void entry(fmt::memory_buffer& out, const std::string& key, std::int64_t v) {
  fmt::format_to(std::back_inserter(out), "{:<70}{:10d}\n", key, v);
}

const std::string kRule(80, '=');

}  // namespace

std::string ab3dmot_class_report(const ClassResult& r) {
  fmt::memory_buffer out;
  auto o = std::back_inserter(out);
  for (const ClearMetrics& m : r.curve) {
    fmt::format_to(
        o, "{}\n",
        centred(fmt::format("evaluation with confidence threshold {:f}, recall {:f}", m.threshold, m.recall_point), 80,
                '='));
    fmt::format_to(o, " sMOTA   MOTA   MOTP    MT     ML     IDS  FRAG    F1   Prec  Recall  FAR     TP    FP    FN\n");
    fmt::format_to(o, "{:.4f} {:.4f} {:.4f} {:.4f} {:.4f} {:5d} {:5d} {:.4f} {:.4f} {:.4f} {:.4f} {:5d} {:5d} {:5d}\n",
                   m.sMOTA, m.MOTA, m.MOTP, m.MT, m.ML, m.IDS, m.FRAG, m.F1, m.precision, m.recall, m.FAR, m.TP, m.FP,
                   m.FN);
    fmt::format_to(o, "{}\n", kRule);
  }
  const ClearMetrics& b = r.best;
  fmt::format_to(o, "{}\n", centred("evaluation: best results with single threshold", 80, '='));
  entry(out, "Multiple Object Tracking Accuracy (MOTA)", b.MOTA);
  entry(out, "Multiple Object Tracking Precision (MOTP)", b.MOTP);
  entry(out, "Multiple Object Tracking Accuracy (MOTAL)", b.MOTAL);
  entry(out, "Multiple Object Detection Accuracy (MODA)", b.MODA);
  entry(out, "Multiple Object Detection Precision (MODP)", b.MODP);
  fmt::format_to(o, "\n");
  entry(out, "Recall", b.recall);
  entry(out, "Precision", b.precision);
  entry(out, "F1", b.F1);
  entry(out, "False Alarm Rate", b.FAR);
  fmt::format_to(o, "\n");
  entry(out, "Mostly Tracked", b.MT);
  entry(out, "Partly Tracked", b.PT);
  entry(out, "Mostly Lost", b.ML);
  fmt::format_to(o, "\n");
  entry(out, "True Positives", b.TP);
  entry(out, "Ignored True Positives", b.ITP);
  entry(out, "False Positives", b.FP);
  entry(out, "False Negatives", b.FN);
  entry(out, "Ignored False Negatives", b.IFN);
  entry(out, "ID-switches", b.IDS);
  entry(out, "Fragmentations", b.FRAG);
  fmt::format_to(o, "\n");
  entry(out, "Ground Truth Objects (Total)", b.gt_objects);
  entry(out, "Ignored Ground Truth Objects", b.ignored_gt);
  entry(out, "Ground Truth Trajectories", b.gt_trajectories);
  fmt::format_to(o, "\n");
  entry(out, "Tracker Objects (Total)", b.tracker_objects);
  entry(out, "Ignored Tracker Objects", b.ignored_tracker);
  entry(out, "Tracker Trajectories", b.tracker_trajectories);
  fmt::format_to(o, "{}\n", kRule);
  fmt::format_to(o, "{}\n", centred("evaluation: average over recall", 80, '='));
  fmt::format_to(o, " sAMOTA  AMOTA  AMOTP \n{:.4f} {:.4f} {:.4f}\n{}\n", r.sAMOTA, r.AMOTA, r.AMOTP, kRule);
  return fmt::to_string(out);
}

std::string ab3dmot_report(const std::vector<ClassResult>& results, eval::MatchMode mode, std::size_t sequences) {
  std::string out =
      fmt::format("Processing Result for KITTI {} MOT Benchmark\n", mode == eval::MatchMode::kIou2d ? "2D" : "3D");
  for (const ClassResult& r : results) {
    if (!r.evaluated) continue;
    std::string upper = r.cls.name;
    for (char& c : upper) c = static_cast<char>(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
    out += fmt::format(
        "Loading Results - Success\nEvaluate Object Class: {}\nLoading Groundtruth - Success\n"
        "Loaded {} Sequences.\nStart Evaluation...\n",
        upper, sequences);
    out += ab3dmot_class_report(r);
  }
  out += "Thank you for participating in our benchmark!\n";
  return out;
}

namespace {

double pct(double v) { return 100.0 * v; }

struct Row {
  std::string name;
  const ClassResult* kitti;
  const eval::FamilyScores* fam;
};

void table_line(fmt::memory_buffer& out, const Row& r) {
  auto o = std::back_inserter(out);
  const ClearMetrics& b = r.kitti->best;
  const eval::HotaResult& h = r.fam->hota;
  fmt::format_to(o,
                 "{:<11} {:7.2f} {:7.2f} {:7.2f} {:7.2f} {:7.2f} {:5d} {:5d} {:6d} {:6d} {:6d} {:7.2f} {:7.2f} {:7.2f} "
                 "{:7.2f} {:7.2f}\n",
                 r.name, pct(r.kitti->sAMOTA), pct(r.kitti->AMOTA), pct(r.kitti->AMOTP), pct(b.MOTA), pct(b.MOTP),
                 b.IDS, b.FRAG, b.FP, b.FN, b.TP, pct(eval::HotaResult::mean(h.HOTA)),
                 pct(eval::HotaResult::mean(h.DetA)), pct(eval::HotaResult::mean(h.AssA)),
                 pct(eval::HotaResult::mean(h.LocA)), pct(r.fam->identity.IDF1));
}

const std::string kHeader =
    fmt::format("{:<11} {:>7} {:>7} {:>7} {:>7} {:>7} {:>5} {:>5} {:>6} {:>6} {:>6} {:>7} {:>7} {:>7} {:>7} {:>7}\n",
                "",
                "sAMOTA",
                "AMOTA",
                "AMOTP",
                "MOTA",
                "MOTP",
                "IDS",
                "FRAG",
                "FP",
                "FN",
                "TP",
                "HOTA",
                "DetA",
                "AssA",
                "LocA",
                "IDF1");

}  // namespace

std::string summary_table(const std::vector<eval::ClassEvaluation>& results, bool per_sequence) {
  fmt::memory_buffer out;
  auto o = std::back_inserter(out);
  fmt::format_to(o, "{}", kHeader);
  double s = 0, a = 0, p = 0, mota = 0, motp = 0, hota = 0, deta = 0, assa = 0, loca = 0, idf1 = 0;
  std::int64_t ids = 0, frag = 0, fp = 0, fn = 0, tp = 0;
  int n = 0;
  for (const eval::ClassEvaluation& e : results) {
    if (!e.kitti.evaluated) {
      fmt::format_to(o, "{:<11} (no tracks of this class in the results: not evaluated)\n", e.kitti.cls.name);
      continue;
    }
    table_line(out, {e.kitti.cls.name, &e.kitti, &e.families.combined});
    const ClearMetrics& b = e.kitti.best;
    const eval::HotaResult& h = e.families.combined.hota;
    s += e.kitti.sAMOTA;
    a += e.kitti.AMOTA;
    p += e.kitti.AMOTP;
    mota += b.MOTA;
    motp += b.MOTP;
    hota += eval::HotaResult::mean(h.HOTA);
    deta += eval::HotaResult::mean(h.DetA);
    assa += eval::HotaResult::mean(h.AssA);
    loca += eval::HotaResult::mean(h.LocA);
    idf1 += e.families.combined.identity.IDF1;
    ids += b.IDS;
    frag += b.FRAG;
    fp += b.FP;
    fn += b.FN;
    tp += b.TP;
    ++n;
  }
  if (n > 1) {
    fmt::format_to(o,
                   "{:<11} {:7.2f} {:7.2f} {:7.2f} {:7.2f} {:7.2f} {:5d} {:5d} {:6d} {:6d} {:6d} {:7.2f} {:7.2f} "
                   "{:7.2f} {:7.2f} {:7.2f}\n",
                   "summary", pct(s / n), pct(a / n), pct(p / n), pct(mota / n), pct(motp / n), ids, frag, fp, fn, tp,
                   pct(hota / n), pct(deta / n), pct(assa / n), pct(loca / n), pct(idf1 / n));
  }
  if (per_sequence) {
    for (const eval::ClassEvaluation& e : results) {
      if (!e.kitti.evaluated || e.kitti_per_sequence.size() != e.families.per_sequence.size()) continue;
      fmt::format_to(o, "\n{} per sequence\n{}", e.kitti.cls.name, kHeader);
      for (std::size_t k = 0; k < e.kitti_per_sequence.size(); ++k) {
        if (!e.kitti_per_sequence[k].evaluated) {
          fmt::format_to(o, "{:<11} (no tracks)\n", e.families.per_sequence[k].sequence);
          continue;
        }
        table_line(out, {e.families.per_sequence[k].sequence, &e.kitti_per_sequence[k], &e.families.per_sequence[k]});
      }
    }
  }
  fmt::format_to(o,
                 "(percentages; sAMOTA AMOTA AMOTP MOTA MOTP IDS FRAG FP FN TP: AB3DMOT's KITTI 3D MOT rules; "
                 "HOTA DetA AssA LocA IDF1: TrackEval's)\n");
  return fmt::to_string(out);
}

namespace {

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json metrics_json(const ClearMetrics& m) {
  return {{"threshold", number(m.threshold)},
          {"recall_point", number(m.recall_point)},
          {"MOTA", number(m.MOTA)},
          {"MOTP", number(m.MOTP)},
          {"MODA", number(m.MODA)},
          {"MODP", number(m.MODP)},
          {"MOTAL", number(m.MOTAL)},
          {"sMOTA", number(m.sMOTA)},
          {"recall", number(m.recall)},
          {"precision", number(m.precision)},
          {"F1", number(m.F1)},
          {"FAR", number(m.FAR)},
          {"MT", number(m.MT)},
          {"PT", number(m.PT)},
          {"ML", number(m.ML)},
          {"TP", m.TP},
          {"ITP", m.ITP},
          {"FP", m.FP},
          {"FN", m.FN},
          {"IFN", m.IFN},
          {"IDS", m.IDS},
          {"FRAG", m.FRAG},
          {"num_gt", m.num_gt},
          {"gt_objects", m.gt_objects},
          {"ignored_gt", m.ignored_gt},
          {"gt_trajectories", m.gt_trajectories},
          {"tracker_objects", m.tracker_objects},
          {"ignored_tracker", m.ignored_tracker},
          {"tracker_trajectories", m.tracker_trajectories},
          {"frames", m.frames}};
}

void add_families(nlohmann::json& j, const eval::FamilyScores& f) {
  using eval::HotaResult;
  const HotaResult& h = f.hota;
  j["HOTA"] = number(HotaResult::mean(h.HOTA));
  j["DetA"] = number(HotaResult::mean(h.DetA));
  j["AssA"] = number(HotaResult::mean(h.AssA));
  j["DetRe"] = number(HotaResult::mean(h.DetRe));
  j["DetPr"] = number(HotaResult::mean(h.DetPr));
  j["AssRe"] = number(HotaResult::mean(h.AssRe));
  j["AssPr"] = number(HotaResult::mean(h.AssPr));
  j["LocA"] = number(HotaResult::mean(h.LocA));
  j["OWTA"] = number(HotaResult::mean(h.OWTA));
  j["HOTA(0)"] = number(h.HOTA0);
  j["LocA(0)"] = number(h.LocA0);
  j["HOTALocA(0)"] = number(h.HOTALocA0);
  nlohmann::json alpha = nlohmann::json::object();
  std::vector<double> alphas;
  for (int a = 0; a < eval::kHotaAlphas; ++a) alphas.push_back(eval::hota_alpha(a));
  alpha["alpha"] = alphas;
  for (const auto& [name, arr] : {std::pair{"HOTA", &h.HOTA},
                                  {"DetA", &h.DetA},
                                  {"AssA", &h.AssA},
                                  {"DetRe", &h.DetRe},
                                  {"DetPr", &h.DetPr},
                                  {"AssRe", &h.AssRe},
                                  {"AssPr", &h.AssPr},
                                  {"LocA", &h.LocA}}) {
    alpha[name] = std::vector<double>(arr->begin(), arr->end());
  }
  j["hota_alpha"] = std::move(alpha);
  const eval::IdentityResult& id = f.identity;
  j["IDF1"] = number(id.IDF1);
  j["IDR"] = number(id.IDR);
  j["IDP"] = number(id.IDP);
  j["IDTP"] = id.IDTP;
  j["IDFN"] = id.IDFN;
  j["IDFP"] = id.IDFP;
  const eval::ClearMotResult& c = f.clear;
  j["clear_all_boxes"] = {{"MOTA", number(c.MOTA)},
                          {"MOTP", number(c.MOTP)},
                          {"MODA", number(c.MODA)},
                          {"sMOTA", number(c.sMOTA)},
                          {"recall", number(c.recall)},
                          {"precision", number(c.precision)},
                          {"F1", number(c.F1)},
                          {"MTR", number(c.MTR)},
                          {"PTR", number(c.PTR)},
                          {"MLR", number(c.MLR)},
                          {"TP", c.TP},
                          {"FN", c.FN},
                          {"FP", c.FP},
                          {"IDSW", c.IDSW},
                          {"MT", c.MT},
                          {"PT", c.PT},
                          {"ML", c.ML},
                          {"Frag", c.Frag}};
  j["Dets"] = f.dets;
  j["GT_Dets"] = f.gt_dets;
  j["IDs"] = f.ids;
  j["GT_IDs"] = f.gt_ids;
}

nlohmann::json class_json(const ClassResult& r, const eval::FamilyScores& f, bool with_curve) {
  nlohmann::json c = metrics_json(r.best);
  c["evaluated"] = r.evaluated;
  c["best_threshold"] = number(r.best.threshold);
  c["sAMOTA"] = number(r.sAMOTA);
  c["AMOTA"] = number(r.AMOTA);
  c["AMOTP"] = number(r.AMOTP);
  if (with_curve) {
    nlohmann::json curve = nlohmann::json::array();
    for (const ClearMetrics& m : r.curve) curve.push_back(metrics_json(m));
    c["curve"] = std::move(curve);
  }
  add_families(c, f);
  return c;
}

const char* mode_name(eval::MatchMode m) {
  return m == eval::MatchMode::kIou3d ? "3d" : m == eval::MatchMode::kIou2d ? "2d" : "dist";
}

}  // namespace

std::string to_json(const std::vector<eval::ClassEvaluation>& results,
                    const eval::EvalOptions& options,
                    bool per_sequence) {
  nlohmann::json classes = nlohmann::json::object();
  double s = 0, a = 0, p = 0, mota = 0, motp = 0, hota = 0, idf1 = 0;
  std::int64_t ids = 0, frag = 0, fp = 0, fn = 0;
  int n = 0;
  for (const eval::ClassEvaluation& e : results) {
    const ClassResult& r = e.kitti;
    if (!r.evaluated) {
      classes[r.cls.name] = {{"evaluated", false}};
      continue;
    }
    nlohmann::json c = class_json(r, e.families.combined, true);
    if (per_sequence) {
      nlohmann::json seqs = nlohmann::json::object();
      for (std::size_t k = 0; k < e.families.per_sequence.size(); ++k) {
        const auto& f = e.families.per_sequence[k];
        if (k < e.kitti_per_sequence.size() && e.kitti_per_sequence[k].evaluated) {
          seqs[f.sequence] = class_json(e.kitti_per_sequence[k], f, false);
        } else {
          nlohmann::json only;
          only["evaluated"] = false;
          add_families(only, f);
          seqs[f.sequence] = std::move(only);
        }
      }
      c["sequences"] = std::move(seqs);
    }
    classes[r.cls.name] = std::move(c);
    s += r.sAMOTA;
    a += r.AMOTA;
    p += r.AMOTP;
    mota += r.best.MOTA;
    motp += r.best.MOTP;
    hota += eval::HotaResult::mean(e.families.combined.hota.HOTA);
    idf1 += e.families.combined.identity.IDF1;
    ids += r.best.IDS;
    frag += r.best.FRAG;
    fp += r.best.FP;
    fn += r.best.FN;
    ++n;
  }
  nlohmann::json j;
  j["mode"] = mode_name(options.mode);
  j["threshold"] = options.threshold;
  j["compat"] = options.compat == eval::Compat::kAb3dmot2020 ? nlohmann::json("ab3dmot-2020") : nlohmann::json(nullptr);
  j["classes"] = std::move(classes);
  if (n > 0) {
    j["summary"] = {{"sAMOTA", number(s / n)},
                    {"AMOTA", number(a / n)},
                    {"AMOTP", number(p / n)},
                    {"MOTA", number(mota / n)},
                    {"MOTP", number(motp / n)},
                    {"HOTA", number(hota / n)},
                    {"IDF1", number(idf1 / n)},
                    {"IDS", ids},
                    {"FRAG", frag},
                    {"FP", fp},
                    {"FN", fn}};
  }
  return j.dump(2) + "\n";
}

std::string curves_csv(const std::vector<eval::ClassEvaluation>& results) {
  fmt::memory_buffer out;
  auto o = std::back_inserter(out);
  fmt::format_to(o, "class,curve,x,metric,value\n");
  for (const eval::ClassEvaluation& e : results) {
    if (!e.kitti.evaluated) continue;
    const std::string& c = e.kitti.cls.name;
    for (const ClearMetrics& m : e.kitti.curve) {
      for (const auto& [name, v] : {std::pair{"threshold", m.threshold},
                                    {"MOTA", m.MOTA},
                                    {"sMOTA", m.sMOTA},
                                    {"MOTP", m.MOTP},
                                    {"FP", static_cast<double>(m.FP)},
                                    {"FN", static_cast<double>(m.FN)},
                                    {"IDS", static_cast<double>(m.IDS)},
                                    {"precision", m.precision},
                                    {"F1", m.F1}}) {
        fmt::format_to(o, "{},recall,{},{},{}\n", c, m.recall_point, name, v);
      }
    }
    const eval::HotaResult& h = e.families.combined.hota;
    for (int a = 0; a < eval::kHotaAlphas; ++a) {
      for (const auto& [name, arr] : {std::pair{"HOTA", &h.HOTA},
                                      {"DetA", &h.DetA},
                                      {"AssA", &h.AssA},
                                      {"DetRe", &h.DetRe},
                                      {"DetPr", &h.DetPr},
                                      {"AssRe", &h.AssRe},
                                      {"AssPr", &h.AssPr},
                                      {"LocA", &h.LocA}}) {
        fmt::format_to(o, "{},hota_alpha,{},{},{}\n", c, eval::hota_alpha(a), name,
                       (*arr)[static_cast<std::size_t>(a)]);
      }
    }
  }
  return fmt::to_string(out);
}

std::vector<std::filesystem::path> plot_curves(const std::vector<eval::ClassEvaluation>& results,
                                               const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> written;
  for (const eval::ClassEvaluation& e : results) {
    const ClassResult& r = e.kitti;
    if (!r.evaluated) continue;
    const auto save = [&](const std::string& name, Plot plot) {
      const auto path = dir / fmt::format("{}_{}.png", r.cls.name, name);
      write_png(plot, path);
      written.push_back(path);
    };
    std::vector<double> recall;
    for (const ClearMetrics& m : r.curve) recall.push_back(m.recall_point);
    const auto recall_plot = [&](const std::string& metric, auto get, bool unit, bool mark) {
      Series s{metric, recall, {}, false, unit, mark, {}};
      for (const ClearMetrics& m : r.curve) {
        const double v = get(m);
        s.y.push_back(std::isfinite(v) ? std::max(0.0, v) : 0.0);
      }
      save(metric, Plot{fmt::format("{} - recall ({})", metric, r.cls.name), "Recall", metric, {s}, unit, {}});
    };
    recall_plot(
        "MOTA", [](const ClearMetrics& m) { return m.MOTA; }, true, true);
    recall_plot(
        "sMOTA", [](const ClearMetrics& m) { return m.sMOTA; }, true, false);
    recall_plot(
        "FP", [](const ClearMetrics& m) { return static_cast<double>(m.FP); }, false, false);
    recall_plot(
        "FN", [](const ClearMetrics& m) { return static_cast<double>(m.FN); }, false, false);
    recall_plot(
        "precision", [](const ClearMetrics& m) { return m.precision; }, true, false);
    recall_plot(
        "F1", [](const ClearMetrics& m) { return m.F1; }, true, true);
    const eval::HotaResult& h = e.families.combined.hota;
    std::vector<double> alpha;
    for (int a = 0; a < eval::kHotaAlphas; ++a) alpha.push_back(eval::hota_alpha(a));
    Plot ha{fmt::format("HOTA - alpha ({})", r.cls.name), "alpha (localisation threshold)", "score", {}, true, {}};
    for (const auto& [name, arr] :
         {std::pair{"HOTA", &h.HOTA}, {"DetA", &h.DetA}, {"AssA", &h.AssA}, {"LocA", &h.LocA}}) {
      ha.series.push_back(Series{name, alpha, std::vector<double>(arr->begin(), arr->end()), false, false, false, {}});
    }
    save("HOTA_alpha", ha);
    Plot plane{fmt::format("DetA - AssA ({}), one point a sequence", r.cls.name),
               "DetA",
               "AssA",
               {},
               true,
               {0.3, 0.5, 0.7, 0.9}};
    Series seqs{"sequences", {}, {}, true, false, false, {}};
    for (const auto& f : e.families.per_sequence) {
      if (f.dets == 0 && f.gt_dets == 0) continue;
      seqs.x.push_back(eval::HotaResult::mean(f.hota.DetA));
      seqs.y.push_back(eval::HotaResult::mean(f.hota.AssA));
      seqs.labels.push_back(f.sequence);
    }
    Series all{"combined", {eval::HotaResult::mean(h.DetA)}, {eval::HotaResult::mean(h.AssA)}, true, false, false,
               {"all"}};
    plane.series = {seqs, all};
    save("DetA_AssA", plane);
  }
  return written;
}

namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void html_row(fmt::memory_buffer& out, const std::string& name, const ClassResult& k, const eval::FamilyScores& f) {
  using eval::HotaResult;
  const ClearMetrics& b = k.best;
  fmt::format_to(
      std::back_inserter(out),
      "<tr><th>{}</th><td>{:.2f}</td><td>{:.2f}</td><td>{:.2f}</td><td>{:.2f}</td><td>{:.2f}</td><td>{}</td>"
      "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.2f}</td><td>{:.2f}</td><td>{:.2f}</td><td>{:.2f}</td>"
      "<td>{:.2f}</td><td>{:.2f}</td></tr>\n",
      escape(name), pct(k.sAMOTA), pct(k.AMOTA), pct(k.AMOTP), pct(b.MOTA), pct(b.MOTP), b.IDS, b.FRAG, b.FP, b.FN,
      b.TP, pct(HotaResult::mean(f.hota.HOTA)), pct(HotaResult::mean(f.hota.DetA)), pct(HotaResult::mean(f.hota.AssA)),
      pct(HotaResult::mean(f.hota.LocA)), pct(f.identity.IDF1), pct(f.clear.MOTA));
}

const char* kTableHead =
    "<tr><th></th><th>sAMOTA</th><th>AMOTA</th><th>AMOTP</th><th>MOTA</th><th>MOTP</th><th>IDS</th><th>FRAG</th>"
    "<th>FP</th><th>FN</th><th>TP</th><th>HOTA</th><th>DetA</th><th>AssA</th><th>LocA</th><th>IDF1</th>"
    "<th>MOTA<sub>all</sub></th></tr>\n";

}  // namespace

void html_report(const std::vector<eval::ClassEvaluation>& results,
                 const eval::EvalOptions& options,
                 const std::filesystem::path& dir,
                 const std::string& title) {
  const std::vector<std::filesystem::path> plots = plot_curves(results, dir);
  fmt::memory_buffer out;
  auto o = std::back_inserter(out);
  const char* mode = options.mode == eval::MatchMode::kIou3d   ? "3D IoU"
                     : options.mode == eval::MatchMode::kIou2d ? "2D image IoU"
                                                               : "BEV centre distance (m)";
  fmt::format_to(o, R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{0}</title>
<style>
body {{ font-family: sans-serif; margin: 2em auto; max-width: 1500px; color: #222; }}
h1 {{ font-size: 1.6em; }} h2 {{ margin-top: 1.6em; border-bottom: 1px solid #ccc; }}
table {{ border-collapse: collapse; margin: 0.6em 0; font-size: 0.92em; }}
th, td {{ border: 1px solid #ccc; padding: 3px 8px; text-align: right; }}
tr:first-child th {{ background: #eef2f8; }} th:first-child {{ text-align: left; }}
.plots {{ display: flex; flex-wrap: wrap; gap: 8px; }} .plots img {{ width: 480px; border: 1px solid #ddd; }}
.note {{ color: #555; font-size: 0.9em; }}
</style></head><body>
<h1>{0}</h1>
<p class="note">Matching: {1}, threshold {2}{3}. Percentages. sAMOTA, AMOTA, AMOTP, MOTA, MOTP, IDS, FRAG, FP, FN,
TP follow AB3DMOT's KITTI 3D MOT rules (MOTA and its counts at the best-MOTA score threshold); HOTA, DetA, AssA,
LocA, IDF1 and MOTA<sub>all</sub> (every box, no score threshold) follow TrackEval.</p>
<h2>Summary</h2>
<table>
)",
                 escape(title), mode, options.threshold,
                 options.compat == eval::Compat::kAb3dmot2020 ? ", compat ab3dmot-2020" : "");
  fmt::format_to(o, "{}", kTableHead);
  for (const eval::ClassEvaluation& e : results) {
    if (e.kitti.evaluated) html_row(out, e.kitti.cls.name, e.kitti, e.families.combined);
  }
  fmt::format_to(o, "</table>\n");
  for (const eval::ClassEvaluation& e : results) {
    if (!e.kitti.evaluated) {
      fmt::format_to(o, "<h2>{}</h2><p>No tracks of this class in the results: not evaluated.</p>\n",
                     escape(e.kitti.cls.name));
      continue;
    }
    fmt::format_to(o, "<h2>{}</h2>\n<table>\n{}", escape(e.kitti.cls.name), kTableHead);
    for (std::size_t k = 0; k < e.families.per_sequence.size(); ++k) {
      const auto& f = e.families.per_sequence[k];
      if (k < e.kitti_per_sequence.size() && e.kitti_per_sequence[k].evaluated) {
        html_row(out, f.sequence, e.kitti_per_sequence[k], f);
      } else if (k < e.kitti_per_sequence.size()) {
        fmt::format_to(o, "<tr><th>{}</th><td colspan=\"16\" style=\"text-align:left\">no tracks</td></tr>\n",
                       escape(f.sequence));
      }
    }
    html_row(out, "all", e.kitti, e.families.combined);
    fmt::format_to(o, "</table>\n<div class=\"plots\">\n");
    for (const auto& p : plots) {
      const std::string file = p.filename().string();
      if (file.rfind(e.kitti.cls.name + "_", 0) == 0) {
        fmt::format_to(o, "<img src=\"{0}\" alt=\"{0}\">\n", escape(file));
      }
    }
    fmt::format_to(o, "</div>\n");
  }
  fmt::format_to(o, "<p class=\"note\">Made by mot3d eval.</p>\n</body></html>\n");
  io::write_file_atomic(dir / "index.html", fmt::to_string(out));
}

std::string nuscenes_table(const std::vector<eval::NuscenesResult>& results) {
  fmt::memory_buffer out;
  auto o = std::back_inserter(out);
  fmt::format_to(o, "{:<11} {:>7} {:>9} {:>7} {:>7} {:>9} {:>7} {:>5} {:>6} {:>6}\n", "", "AMOTA", "AMOTP(m)", "MOTA",
                 "MOTAR", "MOTP(m)", "recall", "IDS", "FP", "FN");
  for (const eval::NuscenesResult& r : results) {
    if (!r.evaluated) {
      fmt::format_to(o, "{:<11} (no ground truth of this class: not evaluated)\n", r.cls.name);
      continue;
    }
    const eval::NuscenesPoint& b = r.best;
    fmt::format_to(o, "{:<11} {:7.2f} {:9.3f} {:7.2f} {:7.2f} {:9.3f} {:7.2f} {:5d} {:6d} {:6d}\n", r.cls.name,
                   pct(r.AMOTA), r.AMOTP_m, pct(b.MOTA), pct(std::isfinite(b.MOTAR) ? b.MOTAR : 0.0), b.MOTP_m,
                   pct(b.recall), b.switches, b.FP, b.FN);
  }
  fmt::format_to(o,
                 "(nuScenes protocol: BEV centre distance matching; AMOTA averages MOTAR over the recall grid "
                 "0.1 .. 1; AMOTP in metres, lower is better)\n");
  return fmt::to_string(out);
}

std::string nuscenes_json(const std::vector<eval::NuscenesResult>& results, const eval::NuscenesOptions& options) {
  const auto point = [](const eval::NuscenesPoint& p) {
    return nlohmann::json{{"recall_target", number(p.recall_target)},
                          {"threshold", number(p.threshold)},
                          {"reached", p.reached},
                          {"MOTAR", number(p.MOTAR)},
                          {"MOTA", number(p.MOTA)},
                          {"MOTP", number(p.MOTP_m)},
                          {"recall", number(p.recall)},
                          {"matches", p.matches},
                          {"switches", p.switches},
                          {"FP", p.FP},
                          {"FN", p.FN}};
  };
  nlohmann::json classes = nlohmann::json::object();
  for (const eval::NuscenesResult& r : results) {
    if (!r.evaluated) {
      classes[r.cls.name] = {{"evaluated", false}};
      continue;
    }
    nlohmann::json c = point(r.best);
    c["evaluated"] = true;
    c["AMOTA"] = number(r.AMOTA);
    c["AMOTP"] = number(r.AMOTP_m);
    nlohmann::json curve = nlohmann::json::array();
    for (const auto& p : r.points) curve.push_back(point(p));
    c["curve"] = std::move(curve);
    classes[r.cls.name] = std::move(c);
  }
  nlohmann::json j;
  j["protocol"] = "nuscenes";
  j["distance_threshold_m"] = options.distance_threshold_m;
  j["classes"] = std::move(classes);
  return j.dump(2) + "\n";
}

}  // namespace mot3d::report
