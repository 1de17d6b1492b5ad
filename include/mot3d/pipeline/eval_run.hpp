#pragma once
/// \file
/// One evaluation run: read the ground-truth and results folders, evaluate every requested class with the
/// chosen protocol, write the requested outputs. `mot3d eval`, `mot3d demo` and the Python module's
/// evaluate() all go through here, so every option is checked by one rule.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mot3d/eval/evaluation.hpp"
#include "mot3d/eval/nuscenes_protocol.hpp"
#include "mot3d/report/viewer.hpp"

namespace mot3d {

enum class EvalProtocol {
  kKitti,    ///< AB3DMOT's KITTI 3D MOT rules (sAMOTA, AMOTA, AMOTP, CLEAR) with HOTA and Identity
  kNuscenes  ///< nuScenes-style AMOTA / AMOTP (BEV centre distance, MOTAR over the recall grid)
};

/// What to evaluate and what to write. Every field mirrors a `mot3d eval` flag (and a Python keyword).
struct EvalRequest {
  std::filesystem::path gt_dir;       ///< KITTI tracking labels <seq>.txt
  std::filesystem::path results_dir;  ///< results <seq>.txt, or what `mot3d track --out` wrote (its data/)
  std::optional<std::filesystem::path> seqmap;
  std::vector<std::string> classes{"car", "pedestrian", "cyclist"};  ///< eval::eval_class names, no repeats
  EvalProtocol protocol = EvalProtocol::kKitti;
  std::optional<std::string> mode;    ///< kitti: "3d" (default), "2d" or "dist"; nuscenes: not allowed
  std::optional<double> threshold;    ///< the mode's default when unset; see eval::validate
  std::optional<std::string> compat;  ///< kitti: "ab3dmot-2020"; nuscenes: not allowed
  bool per_sequence = false;          ///< kitti only
  // Outputs (written only when set). The nuScenes protocol writes json only and refuses the others.
  std::optional<std::filesystem::path> json, curves, plots, report, ab3dmot_report;
  /// AB3DMOT detection files <seq>.txt: a layer of the report's frame viewer (needs report; not evaluated).
  std::optional<std::filesystem::path> detections;
  /// The report's title; unset: "mot3d evaluation: " and results_dir as given (never made absolute).
  std::optional<std::string> title;
};

/// The checked settings of a request.
struct EvalPlan {
  EvalProtocol protocol = EvalProtocol::kKitti;
  std::vector<eval::EvalClass> classes;
  eval::EvalOptions kitti;         ///< the KITTI protocol's options
  eval::NuscenesOptions nuscenes;  ///< the nuScenes protocol's options
};

/// Checks a request before any file is read. Throws std::invalid_argument naming what is wrong: an
/// unknown or repeated class (case-insensitive), no class, an unknown mode or compat, a threshold that
/// the mode cannot use (not finite, not positive, above 1 for IoU), or an option the protocol does not
/// support (nuScenes: mode, compat, per_sequence, curves, plots, report, ab3dmot_report, detections, title; a
/// title or detections without a report), or an
/// output that is one of the inputs (io::refuse_overwriting_inputs).
[[nodiscard]] EvalPlan plan_evaluation(const EvalRequest& request);

/// The figures of a run: `kitti` or `nuscenes` is filled, by the protocol.
struct EvalRun {
  EvalPlan plan;
  std::size_t sequences = 0;
  double seconds = 0.0;  ///< reading and evaluating, wall time
  std::vector<eval::ClassEvaluation> kitti;
  std::vector<eval::NuscenesResult> nuscenes;
  std::vector<report::SequenceView> views;  ///< with a report (kitti): each sequence's frames and located errors
};

/// Plans (see plan_evaluation), reads the folders (pipeline/evaluate_folders.hpp: io::ParseError for bad
/// files, and when no results file matches any sequence) and evaluates every class. Writes nothing.
[[nodiscard]] EvalRun run_evaluation(const EvalRequest& request);

/// The run's figures as JSON: report::to_json (kitti) or report::nuscenes_json (nuscenes).
[[nodiscard]] std::string eval_json(const EvalRun& run, bool per_sequence);

/// The text table of the run: report::summary_table or report::nuscenes_table.
[[nodiscard]] std::string eval_table(const EvalRun& run, bool per_sequence);

/// Writes the request's outputs (json, curves, plots, report, ab3dmot_report), each file atomically.
void write_eval_outputs(const EvalRequest& request, const EvalRun& run);

}  // namespace mot3d
