#pragma once
/// \file
/// Synthetic Waymo Open Dataset contexts: the ground truth, a simulated tracker's output and the ego poses,
/// in the dataset's formats, so that the Waymo metrics can be tested and timed without a download.

#include <cstdint>
#include <filesystem>

namespace mot3d::sim {

/// What to generate. Units: metres, seconds, radians; frames at 10 Hz.
struct WaymoScenarioOptions {
  std::uint64_t seed = 1;
  int contexts = 4;
  int frames = 40;
  /// Objects per context, placed around the ego's route (vehicles partly parked; signs stand still).
  int vehicles = 20, pedestrians = 8, cyclists = 3, signs = 4;
  double ego_speed_mps = 8.0;
  double ego_yaw_rate = 0.05;  ///< positive to the left
  double max_range_m = 75.0;   ///< objects farther from the ego are not labelled
  /// The simulated tracker: the probability of missing a labelled object (growing with range), the mean
  /// number of false positives a frame (single-frame clutter, a share of it inside no-label zones), the
  /// probability a frame that a track takes a new ID, and that a box is output twice under its track ID.
  double miss_rate = 0.1;
  double false_positives_per_frame = 3.0;
  double nlz_rate = 0.3;
  double id_switch_rate = 0.01;
  double duplicate_rate = 0.005;
  /// The probability that a box is output a second time nearby under another track ID (two tracks on one
  /// object: the matcher must choose).
  double ghost_rate = 0.02;
  double type_confusion_rate = 0.02;  ///< pedestrian <-> cyclist
  /// Probability that a label is LEVEL_2 (beyond 50 m it is at least one half).
  double level2_rate = 0.15;
};

struct WaymoScenarioSummary {
  std::size_t contexts = 0, frames = 0, ground_truth_boxes = 0, prediction_boxes = 0;
};

/// Writes `dir/gt.bin` (the labels, one serialized `Objects`), `dir/pred.bin` (the simulated tracker's
/// boxes with scores and track IDs), `dir/detections.bin` (the same boxes without IDs, as a detector's
/// output for `mot3d track --format waymo`) and `dir/poses/<context>.txt` (the format of `mot3d convert --format waymo
/// --poses`), each file atomically. Boxes are in each frame's vehicle frame, as the dataset's labels are. Deterministic
/// for a seed.
WaymoScenarioSummary write_waymo_scenario(const WaymoScenarioOptions& options, const std::filesystem::path& dir);

}  // namespace mot3d::sim
