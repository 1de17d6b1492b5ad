#pragma once
/// \file
/// Reports of an evaluation: AB3DMOT's text layout, a compact table, JSON, CSV curves and PNG plots.

#include <filesystem>
#include <string>
#include <vector>

#include "mot3d/eval/evaluation.hpp"
#include "mot3d/eval/nuscenes_protocol.hpp"

namespace mot3d::report {

/// The text AB3DMOT's evaluate_kitti3dmot.py prints for one class, from the first recall point's block to
/// the sAMOTA block, byte for byte (same widths, centring and precision).
[[nodiscard]] std::string ab3dmot_class_report(const eval::ClassResult& r);

/// AB3DMOT's whole printout for the classes evaluated (header lines, class blocks, closing line).
[[nodiscard]] std::string ab3dmot_report(const std::vector<eval::ClassResult>& results,
                                         eval::MatchMode mode,
                                         std::size_t sequences);

/// A compact table: one line per class (sAMOTA AMOTA AMOTP and the best-MOTA figures, HOTA, DetA, AssA,
/// LocA, IDF1), then the summary over the classes that have ground truth (each rate averaged over those
/// classes where it is defined, counts summed over them; a note names them); with `per_sequence` a second
/// table per class and sequence. Undefined figures print as n/a.
[[nodiscard]] std::string summary_table(const std::vector<eval::ClassEvaluation>& results, bool per_sequence = false);

/// Every figure per class under its conventional name (fractions): the KITTI / AB3DMOT ones as printed
/// (sAMOTA, AMOTA, AMOTP, MOTA, MOTP, MODA, IDS, FRAG, FP, FN, TP, MT, PT, ML, precision, recall, F1,
/// num_gt, ...) with each recall point under "curve"; HOTA, DetA, AssA, DetRe, DetPr, AssRe, AssPr, LocA,
/// OWTA, HOTA(0), LocA(0), HOTALocA(0) (means over alpha; per alpha under "hota_alpha"); IDF1, IDR, IDP,
/// IDTP, IDFN, IDFP; TrackEval's all-box CLEAR under "clear_all_boxes"; with `per_sequence` the same per
/// sequence under "sequences"; `has_ground_truth` and `has_tracks` per class and sequence. "summary" holds
/// the averaged rates and summed counts and, under "classes", the classes they cover (those with ground
/// truth). An undefined figure (no ground truth, no true positive: see eval::ClearMetrics) is null.
[[nodiscard]] std::string to_json(const std::vector<eval::ClassEvaluation>& results,
                                  const eval::EvalOptions& options,
                                  bool per_sequence = false);

/// Long-format CSV `class,curve,x,metric,value`: curve "recall" (x the nominal recall; MOTA, sMOTA, MOTP,
/// FP, FN, IDS, precision, F1, threshold) and curve "hota_alpha" (x = alpha; HOTA, DetA, AssA, DetRe, DetPr,
/// AssRe, AssPr, LocA).
[[nodiscard]] std::string curves_csv(const std::vector<eval::ClassEvaluation>& results);

/// Draws, for every class, MOTA, sMOTA, FP, FN, precision and F1 against recall (the paper's Fig. 3),
/// HOTA / DetA / AssA against alpha, and the DetA-AssA plane (one point a sequence), as PNG files
/// `<dir>/<class>_<name>.png`. Returns the files written.
std::vector<std::filesystem::path> plot_curves(const std::vector<eval::ClassEvaluation>& results,
                                               const std::filesystem::path& dir);

/// A self-contained HTML page `<dir>/index.html` (no JavaScript, readable offline) with the summary
/// table, per-class and per-sequence tables and every plot of plot_curves (written into `dir`).
void html_report(const std::vector<eval::ClassEvaluation>& results,
                 const eval::EvalOptions& options,
                 const std::filesystem::path& dir,
                 const std::string& title,
                 const std::vector<std::string>& viewer_pages = {});

/// The nuScenes-style figures: a line per class (AMOTA, AMOTP in metres, and MOTA, MOTAR, MOTP, recall,
/// IDS, FP, FN at the best-MOTA point).
[[nodiscard]] std::string nuscenes_table(const std::vector<eval::NuscenesResult>& results);

/// The nuScenes-style figures as JSON: per class AMOTA, AMOTP (metres), the best point and every point
/// under "curve" (recall_target, threshold, reached, MOTAR, MOTA, MOTP, recall, matches, switches, FP, FN).
[[nodiscard]] std::string nuscenes_json(const std::vector<eval::NuscenesResult>& results,
                                        const eval::NuscenesOptions& options);

}  // namespace mot3d::report
