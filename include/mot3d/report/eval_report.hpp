#pragma once
/// \file
/// Reports of an evaluation: AB3DMOT's text layout, a compact table, JSON, CSV curves and PNG plots.

#include <filesystem>
#include <string>
#include <vector>

#include "mot3d/eval/kitti_eval.hpp"

namespace mot3d::report {

/// The text AB3DMOT's evaluate_kitti3dmot.py prints for one class, from the first recall point's block to
/// the sAMOTA block, byte for byte (same widths, centring and precision).
[[nodiscard]] std::string ab3dmot_class_report(const eval::ClassResult& r);

/// AB3DMOT's whole printout for the classes evaluated (header lines, class blocks, closing line).
[[nodiscard]] std::string ab3dmot_report(const std::vector<eval::ClassResult>& results,
                                         eval::MatchMode mode,
                                         std::size_t sequences);

/// A compact table: one line per class (sAMOTA AMOTA AMOTP and the best-MOTA figures), then the summary
/// over classes (sAMOTA, AMOTA, AMOTP, MOTA, MOTP averaged; IDS, FRAG, FP, FN summed).
[[nodiscard]] std::string summary_table(const std::vector<eval::ClassResult>& results);

/// Every figure per class under the names printed (fractions), each recall point's figures under "curve",
/// and the summary over classes. Non-finite values (MOTA of a class without GT) are null.
[[nodiscard]] std::string to_json(const std::vector<eval::ClassResult>& results, const eval::EvalOptions& options);

/// CSV: class, threshold, recall, MOTA, sMOTA, MOTP, FP, FN, IDS, precision, F1 for every recall point.
[[nodiscard]] std::string curves_csv(const std::vector<eval::ClassResult>& results);

/// Draws MOTA, sMOTA, FP and FN against recall (the paper's Fig. 3) for every class, as PNG files
/// `<dir>/<class>_<metric>.png`. Returns the files written.
std::vector<std::filesystem::path> plot_curves(const std::vector<eval::ClassResult>& results,
                                               const std::filesystem::path& dir);

}  // namespace mot3d::report
