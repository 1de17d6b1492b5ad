#pragma once
/// \file
/// One nuScenes tracking evaluation as `mot3d eval --format nuscenes` and the Python module run it: read
/// the dataset root and the tracking submission, check the submission covers the split as the devkit
/// does, evaluate with the devkit's rules, write its two JSON files.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mot3d/eval/nuscenes_devkit.hpp"

namespace mot3d {

struct NuscenesEvalRequest {
  std::filesystem::path dataroot;
  std::string version = "v1.0-trainval";
  std::string split = "val";
  std::filesystem::path results;  ///< a tracking submission
  bool compat_devkit = false;     ///< --compat nuscenes-devkit: keep the devkit's interpolation defect
  /// The tracking classes to evaluate (eval::NuscenesDevkitOptions::classes); empty: all seven.
  std::vector<std::string> classes;
  /// Writes out/metrics_summary.json and out/metrics_details.json (the devkit's files) and
  /// out/metrics_hota_idf1.json (HOTA and IDF1, which the devkit does not give).
  std::optional<std::filesystem::path> out;
  /// Worker threads (>= 1): with two or more the submission is read beside the dataset's tables and the
  /// classes are evaluated side by side. The figures, the files and the error reported do not depend on it.
  int threads = 1;
};

struct NuscenesEvalRun {
  eval::NuscenesTrackingResult result;
  std::size_t scenes = 0;
  std::size_t samples = 0;
  double seconds = 0.0;  ///< reading, checking and evaluating, wall time (the summary's eval_time)
};

/// Reads, checks (every input before anything is written), evaluates and writes. std::invalid_argument
/// when the split's samples hold no annotation (a test split: the devkit refuses it too).
[[nodiscard]] NuscenesEvalRun run_nuscenes_evaluation(const NuscenesEvalRequest& request);

/// The run as `mot3d eval --format nuscenes` prints it: a headline, the devkit's figures per class and
/// averaged, then HOTA and IDF1 per class (n/a where a figure is undefined).
[[nodiscard]] std::string nuscenes_eval_table(const NuscenesEvalRequest& request, const NuscenesEvalRun& run);

}  // namespace mot3d
