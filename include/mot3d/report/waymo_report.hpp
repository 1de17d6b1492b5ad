#pragma once
/// \file
/// The report of a Waymo evaluation (`mot3d eval --format waymo --report DIR`): an HTML page with the 32
/// official lines, each line's chosen cutoff and counts, HOTA / IDF1 per type and each type's MOTA
/// against the score cutoff, and the frame viewer (report/viewer.hpp) a context with every miss, false
/// positive and mismatch the types' LEVEL_2 lines count marked on its frame.

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "mot3d/eval/waymo_tracking.hpp"
#include "mot3d/report/viewer.hpp"

namespace mot3d::report {

/// One view a context: its predictions ("tracks") and ground truth of the four types in every frame
/// (frame k is the context's k-th timestamp), and the errors of eval::locate_waymo_errors. Boxes are
/// drawn in each frame's vehicle frame, forward up and left to the left.
[[nodiscard]] std::vector<SequenceView> waymo_views(std::span<const eval::WaymoContext> contexts,
                                                    std::span<const eval::WaymoBreakdown> breakdowns);

/// Adds the boxes of a detections `Objects` file as the views' detections layer, each at its context's
/// frame of the same timestamp (a box at another time or in another context is not drawn).
/// io::ParseError for a bad file.
void add_waymo_detections(std::vector<SequenceView>& views,
                          std::span<const eval::WaymoContext> contexts,
                          const std::filesystem::path& detections);

/// Writes `dir/index.html` and its plots (`dir/<TYPE>_mota.png`, `dir/<TYPE>_errors.png`): the headline,
/// the lines, the identity figures (when computed) and links to `viewer_pages`.
void waymo_html_report(std::span<const eval::WaymoBreakdown> breakdowns,
                       std::span<const eval::WaymoIdentityFigures> identity,
                       const std::string& headline,
                       const std::filesystem::path& dir,
                       const std::string& title,
                       const std::vector<std::string>& viewer_pages);

}  // namespace mot3d::report
