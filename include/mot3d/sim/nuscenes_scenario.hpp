#pragma once
/// \file
/// The synthetic scenario as a nuScenes dataset root: the official layout and tables (v1.0-trainval, the
/// val split's scene names), a moving ego, and a detection submission, so nuScenes tracking and the
/// devkit-style evaluation run without a download.

#include <filesystem>
#include <vector>

#include "mot3d/sim/scenario.hpp"

namespace mot3d::sim {

struct NuscenesScenarioOptions {
  double ego_speed_mps = 1.5;      ///< the ego drives along the road, so objects leave the class ranges
  double sample_interval_s = 0.5;  ///< key frames at 2 Hz, one a simulated frame
};

/// Writes `dir/v1.0-trainval/*.json` (the 13 tables the devkit's loader reads; scene k is the val split's
/// k-th scene name, so at most 150 sequences), `dir/maps/` (the placeholder mask the loader wants) and
/// `dir/results_det.json` (the detections as a submission over the val split), each file atomically.
///
/// The simulator's road frame is the global frame (x_global = 1000 + z, y_global = 1000 - x, centres on
/// the ground), so objects keep their own motion. The ego drives along the road at `ego_speed_mps`; each
/// sample has one key-frame LIDAR_TOP sample_data with its pose. Cars (vans too) are vehicle.car,
/// pedestrians human.pedestrian.adult, cyclists vehicle.bicycle. A box's lidar points fall with its
/// distance from the ego and are 0 when it is mostly out of view (truncation 2) or beyond 55 m: the
/// devkit drops those, and fills the gaps they leave inside a track.
/// std::invalid_argument for more than 150 sequences.
void write_nuscenes_scenario(const std::vector<SimulatedSequence>& sequences,
                             const std::filesystem::path& dir,
                             const NuscenesScenarioOptions& options = {});

}  // namespace mot3d::sim
