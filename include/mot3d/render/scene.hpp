#pragma once
/// \file
/// What one frame's picture shows: tracks, detections and ground truth, and the tracks' recent paths.

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mot3d/geometry/box3d.hpp"

namespace mot3d::render {

/// A box to draw, with its identity (a track ID, a ground-truth ID, or -1) and a label ("12 Car").
struct SceneBox {
  Box3D box;
  std::int64_t id = -1;
  std::string label;
};

/// An error the evaluation counted in this frame (see eval::locate_errors): a false positive marks a
/// track's box; a miss, an ID switch and a fragmentation mark the ground-truth box.
enum class ErrorMark { kFalsePositive, kMiss, kIdSwitch, kFragmentation };
struct SceneError {
  ErrorMark kind = ErrorMark::kMiss;
  Box3D box;
  std::int64_t id = -1;
};

/// One frame: the boxes of each layer (KITTI rectified camera frame).
struct FrameScene {
  int frame = 0;
  std::vector<SceneBox> tracks;
  std::vector<SceneBox> detections;
  std::vector<SceneBox> ground_truth;
  std::vector<SceneError> errors;
};

/// Which layers a picture shows.
struct Layers {
  bool tracks = true;
  bool detections = true;
  bool ground_truth = true;
  bool trails = true;
  bool errors = true;
};

/// The colour and short name of each error mark: false positive red "FP", miss orange "FN", ID switch
/// magenta "IDS", fragmentation blue "FRAG".
[[nodiscard]] unsigned error_colour(ErrorMark kind) noexcept;
[[nodiscard]] const char* error_name(ErrorMark kind) noexcept;

/// Each track's centre (x, z) in the last `length` frames it was reported, oldest first: the trails of the
/// bird's-eye view. A track not reported for `length` frames is forgotten.
class Trails {
 public:
  explicit Trails(int length = 20) : length_(length) {}

  /// Adds the frame's tracks (frames in increasing order).
  void add(const FrameScene& scene);
  [[nodiscard]] const std::map<std::int64_t, std::deque<Eigen::Vector2d>>& paths() const noexcept { return paths_; }

 private:
  int length_;
  std::map<std::int64_t, std::deque<Eigen::Vector2d>> paths_;
  std::map<std::int64_t, int> last_seen_;
};

/// The colour of an ID, as 0xRRGGBB: hues spread by the golden angle, so IDs close in number look apart,
/// the same for an ID in every frame and every run.
[[nodiscard]] unsigned colour_of(std::int64_t id) noexcept;

}  // namespace mot3d::render
