#pragma once
/// \file
/// One Waymo Open Dataset tracking evaluation as `mot3d eval --format waymo` and the Python module run it:
/// read the ground truth and the predictions (serialized `Objects`), check them, score them with the
/// official tool's rules (eval/waymo_tracking.hpp), and give its printout, a table and JSON.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mot3d/eval/waymo_tracking.hpp"

namespace mot3d {

struct WaymoEvalRequest {
  std::filesystem::path ground_truth;  ///< one serialized `Objects` (what `mot3d convert --format waymo` writes)
  std::filesystem::path results;       ///< the predictions: one serialized `Objects`, track IDs in `object.id`
  /// --compat waymo: score a context that only the results hold, as the official tool does (every box of
  /// it a false positive) instead of refusing the results.
  bool compat_waymo = false;
  std::optional<std::filesystem::path> json;  ///< every line's figures, cutoff and counts
  /// An HTML report into this folder: index.html with the lines, HOTA / IDF1 and plots against the score
  /// cutoff, and a frame viewer a context, `sequences/<context_name>.html` (report/waymo_report.hpp).
  std::optional<std::filesystem::path> report;
  std::optional<std::filesystem::path> detections;  ///< with report: a detections `Objects`, the viewer's layer
  std::optional<std::string> title;                 ///< with report: its title (default "mot3d evaluation: RESULTS")
  /// Also HOTA and IDF1 per type (eval::waymo_hota_idf1; the JSON has them whenever this is set, which
  /// `mot3d eval --table` and `--json` do).
  bool identity = false;
  int threads = 1;  ///< contexts side by side; the figures do not depend on it
};

struct WaymoEvalRun {
  std::vector<eval::WaymoBreakdown> breakdowns;      ///< the official 32 lines, in its order
  std::vector<eval::WaymoIdentityFigures> identity;  ///< with WaymoEvalRequest::identity
  std::size_t contexts = 0, frames = 0;
  std::int64_t ground_truth_boxes = 0, prediction_boxes = 0;
  std::vector<std::string> prediction_only_contexts;  ///< scored with --compat waymo (refused without)
  double seconds = 0.0;
};

/// Reads, checks, evaluates and writes the JSON and the report (each file atomically, after everything was
/// read). io::ParseError for a file that is not an `Objects` or a box that is not one; std::invalid_argument
/// for a context of the results missing from the ground truth (without compat_waymo), empty ground truth,
/// two ground-truth boxes of one type and ID in a frame, an output path that is an input, or detections or
/// a title without a report.
[[nodiscard]] WaymoEvalRun run_waymo_evaluation(const WaymoEvalRequest& request);

/// The run as a table: a headline, then a line a breakdown with MOTA, MOTP, Miss, Mismatch, FP, the chosen
/// score cutoff and the counts there; then HOTA, DetA, AssA, LocA, IDF1, IDR and IDP per type when computed.
[[nodiscard]] std::string waymo_eval_table(const WaymoEvalRun& run);

/// The run as JSON: {"breakdowns": [{name, type, range, level, mota, ..., score_cutoff, counts}], ...}.
[[nodiscard]] std::string waymo_eval_json(const WaymoEvalRun& run);

}  // namespace mot3d
