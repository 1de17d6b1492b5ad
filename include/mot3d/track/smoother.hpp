#pragma once
/// \file
/// The offline mode (TrackerConfig::offline_smoothing): a fixed-interval Rauch-Tung-Striebel smoother over
/// a finished track's centres, under the tracker's constant-velocity model.

#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "mot3d/filter/motion_model.hpp"
#include "mot3d/geometry/rigid_transform.hpp"

namespace mot3d {

/// One frame of a track's life, birth first: the centre of the detection matched to it (none when it
/// coasted), the motion model's steps since the previous frame, and the ego's motion since then
/// (FrameContext::ego_motion), both unused on the birth frame.
struct SmootherFrame {
  std::optional<Eigen::Vector3d> measurement;
  double step = 1.0;
  std::optional<RigidTransform> ego_motion;
};

/// The smoothed centre of every frame of `frames` (same order), each in its own frame's coordinates: the
/// centre and velocity block of the tracker's filter (x, y, z and their velocities, which the constant-
/// velocity model keeps apart from the heading and the size) run forward as the tracker runs it (start at
/// the birth detection with P0, predict by F(step) and step Q, move by the ego's motion, update by each
/// matched centre with R), then the Rauch-Tung-Striebel pass backward, so each frame's estimate uses every
/// detection of the track, later ones included. The last frame's is the filter's. std::invalid_argument
/// when the birth frame has no measurement or a step is not positive and finite.
[[nodiscard]] std::vector<Eigen::Vector3d> smooth_centres(std::span<const SmootherFrame> frames,
                                                          const MotionNoise& noise);

}  // namespace mot3d
