#pragma once
/// \file
/// Reads a KITTI ground-truth folder and a results folder into evaluation sequences.

#include <filesystem>
#include <optional>
#include <vector>

#include "mot3d/eval/kitti_eval.hpp"
#include "mot3d/io/seqmap.hpp"

namespace mot3d {

/// Loads `<gt_dir>/<seq>.txt` and `<results_dir>/<seq>.txt` (or `<results_dir>/data/<seq>.txt` when that
/// folder exists, which is what `mot3d track --out` writes) for every sequence of the seqmap. Without a
/// seqmap every ground-truth file is a sequence, its frames 0 .. the last frame seen. A missing
/// ground-truth file is an error; a missing results file means no tracks for that sequence (the
/// reference's leniency), but when no sequence has a results file the folder is taken for a wrong one
/// and that is an error. Throws io::ParseError naming file and line for malformed rows.
[[nodiscard]] std::vector<eval::EvalSequence> read_eval_folders(
    const std::filesystem::path& gt_dir,
    const std::filesystem::path& results_dir,
    const std::optional<std::vector<io::SeqmapEntry>>& seqmap);

}  // namespace mot3d
