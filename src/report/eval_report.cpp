#include "mot3d/report/eval_report.hpp"

#include <cmath>
#include <iterator>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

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

std::string summary_table(const std::vector<ClassResult>& results) {
  fmt::memory_buffer out;
  auto o = std::back_inserter(out);
  fmt::format_to(o, "{:<11} {:>7} {:>7} {:>7} {:>7} {:>7} {:>5} {:>5} {:>6} {:>6} {:>6} {:>7} {:>7}\n", "class",
                 "sAMOTA", "AMOTA", "AMOTP", "MOTA", "MOTP", "IDS", "FRAG", "FP", "FN", "TP", "recall", "prec");
  double s = 0, a = 0, p = 0, mota = 0, motp = 0;
  std::int64_t ids = 0, frag = 0, fp = 0, fn = 0, tp = 0;
  int n = 0;
  for (const ClassResult& r : results) {
    if (!r.evaluated) {
      fmt::format_to(o, "{:<11} (no tracks of this class in the results: not evaluated)\n", r.cls.name);
      continue;
    }
    const ClearMetrics& b = r.best;
    fmt::format_to(o, "{:<11} {:7.4f} {:7.4f} {:7.4f} {:7.4f} {:7.4f} {:5d} {:5d} {:6d} {:6d} {:6d} {:7.4f} {:7.4f}\n",
                   r.cls.name, r.sAMOTA, r.AMOTA, r.AMOTP, b.MOTA, b.MOTP, b.IDS, b.FRAG, b.FP, b.FN, b.TP, b.recall,
                   b.precision);
    s += r.sAMOTA;
    a += r.AMOTA;
    p += r.AMOTP;
    mota += b.MOTA;
    motp += b.MOTP;
    ids += b.IDS;
    frag += b.FRAG;
    fp += b.FP;
    fn += b.FN;
    tp += b.TP;
    ++n;
  }
  if (n > 1) {
    fmt::format_to(o, "{:<11} {:7.4f} {:7.4f} {:7.4f} {:7.4f} {:7.4f} {:5d} {:5d} {:6d} {:6d} {:6d}\n", "summary",
                   s / n, a / n, p / n, mota / n, motp / n, ids, frag, fp, fn, tp);
  }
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

const char* mode_name(eval::MatchMode m) {
  return m == eval::MatchMode::kIou3d ? "3d" : m == eval::MatchMode::kIou2d ? "2d" : "dist";
}

}  // namespace

std::string to_json(const std::vector<ClassResult>& results, const eval::EvalOptions& options) {
  nlohmann::json classes = nlohmann::json::object();
  double s = 0, a = 0, p = 0, mota = 0, motp = 0;
  std::int64_t ids = 0, frag = 0, fp = 0, fn = 0;
  int n = 0;
  for (const ClassResult& r : results) {
    if (!r.evaluated) {
      classes[r.cls.name] = {{"evaluated", false}};
      continue;
    }
    nlohmann::json c = metrics_json(r.best);
    c["evaluated"] = true;
    c["best_threshold"] = number(r.best.threshold);
    c["sAMOTA"] = number(r.sAMOTA);
    c["AMOTA"] = number(r.AMOTA);
    c["AMOTP"] = number(r.AMOTP);
    nlohmann::json curve = nlohmann::json::array();
    for (const ClearMetrics& m : r.curve) curve.push_back(metrics_json(m));
    c["curve"] = std::move(curve);
    classes[r.cls.name] = std::move(c);
    s += r.sAMOTA;
    a += r.AMOTA;
    p += r.AMOTP;
    mota += r.best.MOTA;
    motp += r.best.MOTP;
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
                    {"IDS", ids},
                    {"FRAG", frag},
                    {"FP", fp},
                    {"FN", fn}};
  }
  return j.dump(2) + "\n";
}

std::string curves_csv(const std::vector<ClassResult>& results) {
  fmt::memory_buffer out;
  auto o = std::back_inserter(out);
  fmt::format_to(o, "class,threshold,recall,MOTA,sMOTA,MOTP,FP,FN,IDS,precision,F1\n");
  for (const ClassResult& r : results) {
    for (const ClearMetrics& m : r.curve) {
      fmt::format_to(o, "{},{},{},{},{},{},{},{},{},{},{}\n", r.cls.name, m.threshold, m.recall_point, m.MOTA, m.sMOTA,
                     m.MOTP, m.FP, m.FN, m.IDS, m.precision, m.F1);
    }
  }
  return fmt::to_string(out);
}

std::vector<std::filesystem::path> plot_curves(const std::vector<ClassResult>& results,
                                               const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> written;
  struct Series {
    const char* name;
    double ClearMetrics::*field;
    bool unit;
  };
  const std::vector<Series> series{{"MOTA", &ClearMetrics::MOTA, true}, {"sMOTA", &ClearMetrics::sMOTA, true}};
  for (const ClassResult& r : results) {
    if (!r.evaluated || r.curve.empty()) continue;
    std::vector<double> recall;
    for (const ClearMetrics& m : r.curve) recall.push_back(m.recall_point);
    const auto draw = [&](const std::string& metric, const std::vector<double>& ys, bool unit) {
      LinePlot plot;
      plot.title = fmt::format("{} - recall ({})", metric, r.cls.name);
      plot.x_label = "Recall";
      plot.y_label = metric;
      plot.x = recall;
      plot.y = ys;
      plot.unit_y = unit;
      const auto path = dir / fmt::format("{}_{}.png", r.cls.name, metric);
      write_png(plot, path);
      written.push_back(path);
    };
    for (const Series& s : series) {
      std::vector<double> ys;
      for (const ClearMetrics& m : r.curve) ys.push_back(std::isfinite(m.*s.field) ? m.*s.field : 0.0);
      draw(s.name, ys, s.unit);
    }
    std::vector<double> fp, fn;
    for (const ClearMetrics& m : r.curve) {
      fp.push_back(static_cast<double>(m.FP));
      fn.push_back(static_cast<double>(m.FN));
    }
    draw("FP", fp, false);
    draw("FN", fn, false);
  }
  return written;
}

}  // namespace mot3d::report
