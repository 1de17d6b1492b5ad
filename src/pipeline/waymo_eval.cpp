#include "mot3d/pipeline/waymo_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/waymo.hpp"
#include "mot3d/report/waymo_report.hpp"

namespace mot3d {

WaymoEvalRun run_waymo_evaluation(const WaymoEvalRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  if (r.threads < 1) throw std::invalid_argument(fmt::format("threads must be at least 1, got {}", r.threads));
  if ((r.detections || r.title) && !r.report) {
    throw std::invalid_argument(
        fmt::format("{} is for the report: give --report too", r.title ? "--title" : "--detections"));
  }
  std::vector<std::filesystem::path> inputs{r.ground_truth, r.results};
  if (r.detections) inputs.push_back(*r.detections);
  if (r.json) io::refuse_overwriting_inputs("--json", *r.json, inputs);
  if (r.report) io::refuse_overwriting_inputs("--report", *r.report, inputs);
  eval::WaymoEvalInput input;
  std::int64_t gt_boxes = 0;
  io::for_each_waymo_object(r.ground_truth, [&](io::WaymoObject&& o, std::size_t) {
    input.add_ground_truth(o);
    ++gt_boxes;
  });
  if (gt_boxes == 0) {
    throw std::invalid_argument(
        fmt::format("{}: no ground-truth box: there is nothing to evaluate against", r.ground_truth.string()));
  }
  std::int64_t pred_boxes = 0;
  io::for_each_waymo_object(r.results, [&](io::WaymoObject&& o, std::size_t) {
    input.add_prediction(o);
    ++pred_boxes;
  });
  WaymoEvalRun run;
  std::vector<eval::WaymoContext> contexts = std::move(input).finish();
  for (const eval::WaymoContext& c : contexts) {
    if (c.ground_truth_boxes == 0) run.prediction_only_contexts.push_back(c.name);
    run.frames += c.frames.size();
  }
  if (!run.prediction_only_contexts.empty() && !r.compat_waymo) {
    throw std::invalid_argument(
        fmt::format("{}: {} context(s) not in the ground truth {}, the first {} (results for another split or set? "
                    "--compat waymo scores their boxes as false positives, as the official tool does)",
                    r.results.string(), run.prediction_only_contexts.size(), r.ground_truth.string(),
                    run.prediction_only_contexts.front()));
  }
  run.contexts = contexts.size();
  run.ground_truth_boxes = gt_boxes;
  run.prediction_boxes = pred_boxes;
  eval::WaymoTrackingOptions options;
  options.threads = r.threads;
  run.breakdowns = eval::evaluate_waymo_tracking(contexts, options);
  if (r.identity || r.report) run.identity = eval::waymo_hota_idf1(contexts, run.breakdowns, options);
  std::vector<report::SequenceView> views;
  if (r.report) {
    views = report::waymo_views(contexts, run.breakdowns);
    if (r.detections) report::add_waymo_detections(views, contexts, *r.detections);  // read before any write
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.json) io::write_file_atomic(*r.json, waymo_eval_json(run));
  if (r.report) {
    const std::string title = r.title.value_or("mot3d evaluation: " + r.results.filename().string());
    const std::vector<std::string> pages = report::write_viewer_pages(views, *r.report, title);
    const std::string headline = fmt::format("{} contexts, {} frames, {} ground-truth and {} predicted boxes",
                                             run.contexts, run.frames, run.ground_truth_boxes, run.prediction_boxes);
    report::waymo_html_report(run.breakdowns, run.identity, headline, *r.report, title, pages);
  }
  return run;
}

std::string waymo_eval_table(const WaymoEvalRun& run) {
  std::string out = fmt::format(
      "mot3d eval --format waymo: {} contexts, {} frames, {} ground-truth and {} predicted boxes, {:.3f} s\n",
      run.contexts, run.frames, run.ground_truth_boxes, run.prediction_boxes, run.seconds);
  std::size_t width = 0;
  for (const eval::WaymoBreakdown& b : run.breakdowns) width = std::max(width, b.name.size());
  out += fmt::format("{:<{}}  {:>8} {:>8} {:>8} {:>8} {:>8} {:>6} {:>7} {:>7} {:>7} {:>6} {:>6}\n", "breakdown", width,
                     "MOTA", "MOTP", "Miss", "Mismatch", "FP", "cutoff", "gt", "matches", "misses", "fps", "mism");
  for (const eval::WaymoBreakdown& b : run.breakdowns) {
    if (b.cutoff < 0) {
      out += fmt::format("{:<{}}  {:>8} (no score cutoff with a MOTA above 0: the official tool prints 0s)\n", b.name,
                         width, "-");
      continue;
    }
    const eval::WaymoCounts& m = b.per_cutoff[static_cast<std::size_t>(b.cutoff)];
    out += fmt::format("{:<{}}  {:>8.4f} {:>8.4f} {:>8.4f} {:>8.4f} {:>8.4f} {:>6.2f} {:>7} {:>7} {:>7} {:>6} {:>6}\n",
                       b.name, width, b.mota, b.motp, b.miss, b.mismatch, b.fp, b.score_cutoff, m.num_objects_gt,
                       m.num_matches, m.num_misses, m.num_fps, m.num_mismatches);
  }
  if (!run.identity.empty()) {
    out += fmt::format("\n{:<16} {:>7} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}\n", "HOTA / IDF1 (3D)", "cutoff",
                       "HOTA", "DetA", "AssA", "LocA", "IDF1", "IDR", "IDP", "gt");
    const auto pct = [](double v) { return std::isfinite(v) ? fmt::format("{:.3f}", 100.0 * v) : std::string("n/a"); };
    for (const eval::WaymoIdentityFigures& f : run.identity) {
      const eval::HotaResult& h = f.hota;
      out +=
          fmt::format("{:<16} {:>7.2f} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8}\n", io::waymo_type_name(f.type),
                      f.score_cutoff, pct(eval::HotaResult::mean(h.HOTA)), pct(eval::HotaResult::mean(h.DetA)),
                      pct(eval::HotaResult::mean(h.AssA)), pct(eval::HotaResult::mean(h.LocA)), pct(f.identity.IDF1),
                      pct(f.identity.IDR), pct(f.identity.IDP), f.ground_truth_boxes);
    }
  }
  if (!run.prediction_only_contexts.empty()) {
    out += fmt::format("  {} context(s) only in the results, scored as false positives (--compat waymo)\n",
                       run.prediction_only_contexts.size());
  }
  return out;
}

std::string waymo_eval_json(const WaymoEvalRun& run) {
  nlohmann::ordered_json j;
  j["contexts"] = run.contexts;
  j["frames"] = run.frames;
  j["ground_truth_boxes"] = run.ground_truth_boxes;
  j["prediction_boxes"] = run.prediction_boxes;
  j["prediction_only_contexts"] = run.prediction_only_contexts;
  nlohmann::ordered_json lines = nlohmann::ordered_json::array();
  for (const eval::WaymoBreakdown& b : run.breakdowns) {
    nlohmann::ordered_json l;
    l["name"] = b.name;
    l["type"] = io::waymo_type_name(b.type);
    l["range"] = b.range < 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(b.range);
    l["level"] = b.level;
    l["mota"] = b.mota;
    l["motp"] = b.motp;
    l["miss"] = b.miss;
    l["mismatch"] = b.mismatch;
    l["fp"] = b.fp;
    if (b.cutoff < 0) {
      l["score_cutoff"] = nullptr;
      l["counts"] = nullptr;
    } else {
      const eval::WaymoCounts& m = b.per_cutoff[static_cast<std::size_t>(b.cutoff)];
      l["score_cutoff"] = b.score_cutoff;
      l["counts"] = {{"gt", m.num_objects_gt}, {"matches", m.num_matches},       {"misses", m.num_misses},
                     {"fps", m.num_fps},       {"mismatches", m.num_mismatches}, {"matching_cost", m.matching_cost}};
    }
    lines.push_back(std::move(l));
  }
  j["breakdowns"] = std::move(lines);
  if (!run.identity.empty()) {
    const auto num = [](double v) {
      return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
    };
    nlohmann::ordered_json types = nlohmann::ordered_json::array();
    for (const eval::WaymoIdentityFigures& f : run.identity) {
      const eval::HotaResult& h = f.hota;
      types.push_back({{"type", io::waymo_type_name(f.type)},
                       {"score_cutoff", f.score_cutoff},
                       {"ground_truth_boxes", f.ground_truth_boxes},
                       {"prediction_boxes", f.prediction_boxes},
                       {"HOTA", num(eval::HotaResult::mean(h.HOTA))},
                       {"DetA", num(eval::HotaResult::mean(h.DetA))},
                       {"AssA", num(eval::HotaResult::mean(h.AssA))},
                       {"LocA", num(eval::HotaResult::mean(h.LocA))},
                       {"IDF1", num(f.identity.IDF1)},
                       {"IDR", num(f.identity.IDR)},
                       {"IDP", num(f.identity.IDP)},
                       {"IDTP", f.identity.IDTP},
                       {"IDFN", f.identity.IDFN},
                       {"IDFP", f.identity.IDFP}});
    }
    j["hota_idf1"] = std::move(types);
  }
  return j.dump(2) + "\n";
}

}  // namespace mot3d
