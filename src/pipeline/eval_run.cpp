#include "mot3d/pipeline/eval_run.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/evaluate_folders.hpp"
#include "mot3d/report/eval_report.hpp"

namespace mot3d {
namespace {

std::vector<eval::EvalClass> checked_classes(const std::vector<std::string>& names) {
  if (names.empty()) throw std::invalid_argument("no class to evaluate");
  std::vector<eval::EvalClass> out;
  for (const std::string& n : names) {
    eval::EvalClass c = eval::eval_class(n);
    for (const eval::EvalClass& o : out) {
      if (o.name == c.name) throw std::invalid_argument(fmt::format("class \"{}\" given twice", n));
    }
    out.push_back(std::move(c));
  }
  return out;
}

eval::MatchMode parse_mode(const std::string& mode) {
  if (mode == "3d") return eval::MatchMode::kIou3d;
  if (mode == "2d") return eval::MatchMode::kIou2d;
  if (mode == "dist") return eval::MatchMode::kDistance;
  throw std::invalid_argument(fmt::format("unknown mode \"{}\" (3d, 2d, dist)", mode));
}

void refuse_for_nuscenes(bool given, const char* option) {
  if (given) {
    throw std::invalid_argument(
        fmt::format("the nuscenes protocol does not support {} (it writes the table and --json only)", option));
  }
}

/// No output (json, curves, plots, report, ab3dmot_report) may be one of the inputs.
void refuse_outputs_over_inputs(const EvalRequest& r) {
  std::vector<std::filesystem::path> inputs{r.gt_dir, r.results_dir, r.results_dir / "data"};
  for (const auto& p : {r.seqmap, r.detections}) {
    if (p) inputs.push_back(*p);
  }
  const std::pair<const char*, const std::optional<std::filesystem::path>*> outputs[] = {
      {"--json", &r.json},
      {"--curves", &r.curves},
      {"--plots", &r.plots},
      {"--report", &r.report},
      {"--ab3dmot-report", &r.ab3dmot_report}};
  for (const auto& [name, path] : outputs) {
    if (*path) io::refuse_overwriting_inputs(name, **path, inputs);
  }
}

}  // namespace

EvalPlan plan_evaluation(const EvalRequest& r) {
  refuse_outputs_over_inputs(r);
  EvalPlan plan;
  plan.protocol = r.protocol;
  plan.classes = checked_classes(r.classes);
  if (r.protocol == EvalProtocol::kNuscenes) {
    refuse_for_nuscenes(r.mode.has_value(), "--mode (it always matches by BEV centre distance; --threshold sets it)");
    refuse_for_nuscenes(r.compat.has_value(), "--compat");
    refuse_for_nuscenes(r.per_sequence, "--per-sequence");
    refuse_for_nuscenes(r.curves.has_value(), "--curves");
    refuse_for_nuscenes(r.plots.has_value(), "--plots");
    refuse_for_nuscenes(r.report.has_value(), "--report");
    refuse_for_nuscenes(r.detections.has_value(), "--detections");
    refuse_for_nuscenes(r.title.has_value(), "--title");
    refuse_for_nuscenes(r.ab3dmot_report.has_value(), "--ab3dmot-report");
    if (r.threshold) {
      if (!std::isfinite(*r.threshold) || !(*r.threshold > 0.0)) {
        throw std::invalid_argument(
            fmt::format("the nuscenes distance threshold must be a positive number of metres, got {}", *r.threshold));
      }
      plan.nuscenes.distance_threshold_m = *r.threshold;
    }
    return plan;
  }
  if (r.detections && !r.report)
    throw std::invalid_argument("--detections is a layer of the report's viewer: give --report too");
  if (std::error_code ec; r.detections && !std::filesystem::is_directory(*r.detections, ec)) {
    throw std::invalid_argument(
        fmt::format("--detections {} is not a folder of AB3DMOT detection files <seq>.txt", r.detections->string()));
  }
  if (r.title && !r.report) throw std::invalid_argument("--title names the report: give --report too");
  plan.kitti.mode = parse_mode(r.mode.value_or("3d"));
  plan.kitti.threshold = r.threshold.value_or(eval::default_threshold(plan.kitti.mode));
  if (r.compat) {
    if (*r.compat != "ab3dmot-2020")
      throw std::invalid_argument(fmt::format("unknown compatibility mode \"{}\" (ab3dmot-2020)", *r.compat));
    plan.kitti.compat = eval::Compat::kAb3dmot2020;
  }
  eval::validate(plan.kitti);
  return plan;
}

EvalRun run_evaluation(const EvalRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  EvalRun run;
  run.plan = plan_evaluation(request);
  std::optional<std::vector<io::SeqmapEntry>> seqmap;
  if (request.seqmap) seqmap = io::read_seqmap(request.seqmap->string());
  const std::vector<eval::EvalSequence> seqs = read_eval_folders(request.gt_dir, request.results_dir, seqmap);
  run.sequences = seqs.size();
  const bool per_sequence = request.per_sequence || request.report.has_value();
  for (const eval::EvalClass& c : run.plan.classes) {
    if (run.plan.protocol == EvalProtocol::kNuscenes) {
      run.nuscenes.push_back(eval::evaluate_nuscenes(seqs, c, run.plan.nuscenes));
    } else {
      run.kitti.push_back(eval::evaluate_all(seqs, c, run.plan.kitti, per_sequence));
    }
  }
  if (request.report && run.plan.protocol == EvalProtocol::kKitti) {
    // The viewer pages: every error of the table, located by the same counting code.
    std::vector<eval::LocatedErrors> errors;
    for (const eval::EvalClass& c : run.plan.classes) errors.push_back(eval::locate_errors(seqs, c, run.plan.kitti));
    run.views = report::build_views(seqs, run.plan.classes, errors);
    if (request.detections) report::add_detections(run.views, *request.detections, run.plan.classes);
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

std::string eval_json(const EvalRun& run, bool per_sequence) {
  if (run.plan.protocol == EvalProtocol::kNuscenes) return report::nuscenes_json(run.nuscenes, run.plan.nuscenes);
  return report::to_json(run.kitti, run.plan.kitti, per_sequence);
}

std::string eval_table(const EvalRun& run, bool per_sequence) {
  if (run.plan.protocol == EvalProtocol::kNuscenes) return report::nuscenes_table(run.nuscenes);
  return report::summary_table(run.kitti, per_sequence);
}

void write_eval_outputs(const EvalRequest& r, const EvalRun& run) {
  if (r.json) io::write_file_atomic(*r.json, eval_json(run, r.per_sequence));
  if (run.plan.protocol == EvalProtocol::kNuscenes) return;  // plan_evaluation refused the other outputs
  if (r.curves) io::write_file_atomic(*r.curves, report::curves_csv(run.kitti));
  if (r.plots) report::plot_curves(run.kitti, *r.plots);
  if (r.report) {
    const std::string title = r.title ? *r.title : "mot3d evaluation: " + r.results_dir.string();
    const std::vector<std::string> pages = report::write_viewer_pages(run.views, *r.report, title);
    report::html_report(run.kitti, run.plan.kitti, *r.report, title, pages);
  }
  if (r.ab3dmot_report) {
    std::vector<eval::ClassResult> classes;
    for (const auto& e : run.kitti) classes.push_back(e.kitti);
    io::write_file_atomic(*r.ab3dmot_report, report::ab3dmot_report(classes, run.plan.kitti.mode, run.sequences));
  }
}

}  // namespace mot3d
