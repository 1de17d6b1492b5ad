#include "mot3d/report/eval_report.hpp"

#include <array>
#include <cmath>
#include <iterator>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "html.hpp"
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
    if (!r.has_tracks) continue;  // AB3DMOT evaluates the classes it has results of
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

/// The figures of one line of the tables (text and HTML): a class, a sequence or the summary. Rates are
/// fractions, NaN where undefined.
struct TableRow {
  std::string name;
  double sAMOTA = 0, AMOTA = 0, AMOTP = 0, MOTA = 0, MOTP = 0;
  std::int64_t IDS = 0, FRAG = 0, FP = 0, FN = 0, TP = 0;
  double HOTA = 0, DetA = 0, AssA = 0, LocA = 0, IDF1 = 0, MOTA_all = 0;
};

TableRow make_row(std::string name, const ClassResult& k, const eval::FamilyScores& f) {
  using eval::HotaResult;
  const ClearMetrics& b = k.best;
  return {std::move(name),
          k.sAMOTA,
          k.AMOTA,
          k.AMOTP,
          b.MOTA,
          b.MOTP,
          b.IDS,
          b.FRAG,
          b.FP,
          b.FN,
          b.TP,
          HotaResult::mean(f.hota.HOTA),
          HotaResult::mean(f.hota.DetA),
          HotaResult::mean(f.hota.AssA),
          HotaResult::mean(f.hota.LocA),
          f.identity.IDF1,
          f.clear.MOTA};
}

/// Mean of the defined (finite) values; NaN when none is.
class Mean {
 public:
  void add(double v) {
    if (!std::isfinite(v)) return;
    sum_ += v;
    ++n_;
  }
  [[nodiscard]] double value() const { return n_ == 0 ? std::numeric_limits<double>::quiet_NaN() : sum_ / n_; }

 private:
  double sum_ = 0.0;
  int n_ = 0;
};

/// The summary over the classes that have ground truth (a class without any has no defined rate): each
/// rate the mean over those classes where it is defined, counts summed over them. `classes` gets their names.
TableRow summary_row(const std::vector<eval::ClassEvaluation>& results, std::vector<std::string>& classes) {
  TableRow s;
  s.name = "summary";
  std::array<Mean, 11> m;
  for (const eval::ClassEvaluation& e : results) {
    if (!e.kitti.has_ground_truth) continue;
    classes.push_back(e.kitti.cls.name);
    const TableRow r = make_row(e.kitti.cls.name, e.kitti, e.families.combined);
    const std::array<double, 11> rates{r.sAMOTA, r.AMOTA, r.AMOTP, r.MOTA, r.MOTP,    r.HOTA,
                                       r.DetA,   r.AssA,  r.LocA,  r.IDF1, r.MOTA_all};
    for (std::size_t i = 0; i < rates.size(); ++i) m[i].add(rates[i]);
    s.IDS += r.IDS;
    s.FRAG += r.FRAG;
    s.FP += r.FP;
    s.FN += r.FN;
    s.TP += r.TP;
  }
  s.sAMOTA = m[0].value();
  s.AMOTA = m[1].value();
  s.AMOTP = m[2].value();
  s.MOTA = m[3].value();
  s.MOTP = m[4].value();
  s.HOTA = m[5].value();
  s.DetA = m[6].value();
  s.AssA = m[7].value();
  s.LocA = m[8].value();
  s.IDF1 = m[9].value();
  s.MOTA_all = m[10].value();
  return s;
}

/// A percentage with two decimals right-aligned in `width`, or n/a when undefined.
std::string pct_cell(double v, int width) {
  return std::isfinite(v) ? fmt::format("{:{}.2f}", pct(v), width) : fmt::format("{:>{}}", "n/a", width);
}

void table_line(fmt::memory_buffer& out, const TableRow& r) {
  fmt::format_to(std::back_inserter(out), "{:<11} {} {} {} {} {} {:5d} {:5d} {:6d} {:6d} {:6d} {} {} {} {} {}\n",
                 r.name, pct_cell(r.sAMOTA, 7), pct_cell(r.AMOTA, 7), pct_cell(r.AMOTP, 7), pct_cell(r.MOTA, 7),
                 pct_cell(r.MOTP, 7), r.IDS, r.FRAG, r.FP, r.FN, r.TP, pct_cell(r.HOTA, 7), pct_cell(r.DetA, 7),
                 pct_cell(r.AssA, 7), pct_cell(r.LocA, 7), pct_cell(r.IDF1, 7));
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
  for (const eval::ClassEvaluation& e : results)
    table_line(out, make_row(e.kitti.cls.name, e.kitti, e.families.combined));
  std::vector<std::string> averaged;
  const TableRow summary = summary_row(results, averaged);
  if (results.size() > 1) table_line(out, summary);
  if (per_sequence) {
    for (const eval::ClassEvaluation& e : results) {
      if (e.kitti_per_sequence.size() != e.families.per_sequence.size()) continue;
      fmt::format_to(o, "\n{} per sequence\n{}", e.kitti.cls.name, kHeader);
      for (std::size_t k = 0; k < e.kitti_per_sequence.size(); ++k) {
        table_line(out,
                   make_row(e.families.per_sequence[k].sequence, e.kitti_per_sequence[k], e.families.per_sequence[k]));
      }
    }
  }
  if (results.size() > 1) {
    fmt::format_to(o, "(summary: rates averaged over {}, counts summed over them{})\n",
                   averaged.empty() ? "no class (none has ground truth)" : fmt::format("{}", fmt::join(averaged, ", ")),
                   averaged.size() < results.size() ? "; classes without ground truth are left out" : "");
  }
  fmt::format_to(o,
                 "(percentages; n/a: undefined for the data; sAMOTA AMOTA AMOTP MOTA MOTP IDS FRAG FP FN TP: "
                 "AB3DMOT's KITTI 3D MOT rules; HOTA DetA AssA LocA IDF1: TrackEval's)\n");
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
  c["has_ground_truth"] = r.has_ground_truth;
  c["has_tracks"] = r.has_tracks;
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
  for (const eval::ClassEvaluation& e : results) {
    nlohmann::json c = class_json(e.kitti, e.families.combined, true);
    if (per_sequence) {
      nlohmann::json seqs = nlohmann::json::object();
      for (std::size_t k = 0; k < e.families.per_sequence.size() && k < e.kitti_per_sequence.size(); ++k) {
        seqs[e.families.per_sequence[k].sequence] =
            class_json(e.kitti_per_sequence[k], e.families.per_sequence[k], false);
      }
      c["sequences"] = std::move(seqs);
    }
    classes[e.kitti.cls.name] = std::move(c);
  }
  std::vector<std::string> averaged;
  const TableRow s = summary_row(results, averaged);
  nlohmann::json j;
  j["mode"] = mode_name(options.mode);
  j["threshold"] = options.threshold;
  j["compat"] = options.compat == eval::Compat::kAb3dmot2020 ? nlohmann::json("ab3dmot-2020") : nlohmann::json(nullptr);
  j["classes"] = std::move(classes);
  j["null"] =
      "a figure the data leaves undefined (no ground truth, no true positive, no track): n/a in the tables, "
      "left out of every average";
  j["summary"] = {{"classes", averaged},
                  {"sAMOTA", number(s.sAMOTA)},
                  {"AMOTA", number(s.AMOTA)},
                  {"AMOTP", number(s.AMOTP)},
                  {"MOTA", number(s.MOTA)},
                  {"MOTP", number(s.MOTP)},
                  {"HOTA", number(s.HOTA)},
                  {"DetA", number(s.DetA)},
                  {"AssA", number(s.AssA)},
                  {"LocA", number(s.LocA)},
                  {"IDF1", number(s.IDF1)},
                  {"IDS", s.IDS},
                  {"FRAG", s.FRAG},
                  {"FP", s.FP},
                  {"FN", s.FN},
                  {"TP", s.TP}};
  return j.dump(2) + "\n";
}

std::string curves_csv(const std::vector<eval::ClassEvaluation>& results) {
  fmt::memory_buffer out;
  auto o = std::back_inserter(out);
  fmt::format_to(o, "class,curve,x,metric,value\n");
  for (const eval::ClassEvaluation& e : results) {
    if (!e.kitti.has_ground_truth) continue;  // no curve: nothing to recall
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
    if (!r.has_ground_truth) continue;  // no curve: nothing to recall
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

using detail::escape;
using detail::page_start;

std::string html_pct(double v) { return std::isfinite(v) ? fmt::format("{:.2f}", pct(v)) : "n/a"; }

void html_row(fmt::memory_buffer& out, const TableRow& r) {
  fmt::format_to(std::back_inserter(out),
                 "<tr><th>{}</th><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                 "<td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                 "</tr>\n",
                 escape(r.name), html_pct(r.sAMOTA), html_pct(r.AMOTA), html_pct(r.AMOTP), html_pct(r.MOTA),
                 html_pct(r.MOTP), r.IDS, r.FRAG, r.FP, r.FN, r.TP, html_pct(r.HOTA), html_pct(r.DetA),
                 html_pct(r.AssA), html_pct(r.LocA), html_pct(r.IDF1), html_pct(r.MOTA_all));
}

const char* kTableHead =
    "<tr><th></th><th>sAMOTA</th><th>AMOTA</th><th>AMOTP</th><th>MOTA</th><th>MOTP</th><th>IDS</th><th>FRAG</th>"
    "<th>FP</th><th>FN</th><th>TP</th><th>HOTA</th><th>DetA</th><th>AssA</th><th>LocA</th><th>IDF1</th>"
    "<th>MOTA<sub>all</sub></th></tr>\n";

}  // namespace

void html_report(const std::vector<eval::ClassEvaluation>& results,
                 const eval::EvalOptions& options,
                 const std::filesystem::path& dir,
                 const std::string& title,
                 const std::vector<std::string>& viewer_pages) {
  const std::vector<std::filesystem::path> plots = plot_curves(results, dir);
  fmt::memory_buffer out;
  auto o = std::back_inserter(out);
  const char* mode = options.mode == eval::MatchMode::kIou3d   ? "3D IoU"
                     : options.mode == eval::MatchMode::kIou2d ? "2D image IoU"
                                                               : "BEV centre distance (m)";
  fmt::format_to(o, "{}", page_start(title));
  fmt::format_to(
      o,
      R"(<p class="note">Matching: {1}, threshold {2}{3}. Percentages. sAMOTA, AMOTA, AMOTP, MOTA, MOTP, IDS, FRAG, FP, FN,
TP follow AB3DMOT's KITTI 3D MOT rules (MOTA and its counts at the best-MOTA score threshold); HOTA, DetA, AssA,
LocA, IDF1 and MOTA<sub>all</sub> (every box, no score threshold) follow TrackEval.</p>
<h2>Summary</h2>
<table>
)",
      escape(title), mode, options.threshold,
      options.compat == eval::Compat::kAb3dmot2020 ? ", compat ab3dmot-2020" : "");
  fmt::format_to(o, "{}", kTableHead);
  for (const eval::ClassEvaluation& e : results)
    html_row(out, make_row(e.kitti.cls.name, e.kitti, e.families.combined));
  std::vector<std::string> averaged;
  const TableRow summary = summary_row(results, averaged);
  if (results.size() > 1) html_row(out, summary);
  fmt::format_to(o, "</table>\n");
  if (results.size() > 1) {
    fmt::format_to(
        o, "<p class=\"note\">Summary: rates averaged over {}, counts summed over them.</p>\n",
        averaged.empty() ? "no class (none has ground truth)" : escape(fmt::format("{}", fmt::join(averaged, ", "))));
  }
  fmt::format_to(o, "<p class=\"note\">n/a: undefined for the data (no ground truth, or no true positive).</p>\n");
  if (!viewer_pages.empty()) {
    fmt::format_to(
        o,
        "<h2>Frames</h2>\n<p>Step through each sequence in bird's-eye view, with every false positive, "
        "miss, ID switch and fragmentation the table counts marked on its frame:</p>\n<p class=\"viewers\">");
    for (const std::string& p : viewer_pages) {
      const std::string name = std::filesystem::path(p).stem().string();
      fmt::format_to(o, "<a href=\"{}\">{}</a> ", escape(p), escape(name));
    }
    fmt::format_to(o, "</p>\n");
  }
  for (const eval::ClassEvaluation& e : results) {
    fmt::format_to(o, "<h2>{}</h2>\n<table>\n{}", escape(e.kitti.cls.name), kTableHead);
    for (std::size_t k = 0; k < e.families.per_sequence.size() && k < e.kitti_per_sequence.size(); ++k) {
      html_row(out, make_row(e.families.per_sequence[k].sequence, e.kitti_per_sequence[k], e.families.per_sequence[k]));
    }
    html_row(out, make_row("all", e.kitti, e.families.combined));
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
    if (!r.has_ground_truth) {
      fmt::format_to(o, "{:<11} (no ground truth of this class: every figure n/a)\n", r.cls.name);
      continue;
    }
    const eval::NuscenesPoint& b = r.best;
    const auto metres = [](double v) {
      return std::isfinite(v) ? fmt::format("{:9.3f}", v) : fmt::format("{:>9}", "n/a");
    };
    fmt::format_to(o, "{:<11} {} {} {} {} {} {} {:5d} {:6d} {:6d}\n", r.cls.name, pct_cell(r.AMOTA, 7),
                   metres(r.AMOTP_m), pct_cell(b.MOTA, 7), pct_cell(b.MOTAR, 7), metres(b.MOTP_m),
                   pct_cell(b.recall, 7), b.switches, b.FP, b.FN);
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
    if (!r.has_ground_truth) {
      classes[r.cls.name] = {{"has_ground_truth", false}};
      continue;
    }
    nlohmann::json c = point(r.best);
    c["has_ground_truth"] = true;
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
