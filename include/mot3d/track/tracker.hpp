#pragma once
/// \file
/// Tracker: AB3DMOT's online 3D multi-object tracker (Weng et al., IROS 2020).

#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include <Eigen/Core>

#include "mot3d/geometry/box3d.hpp"
#include "mot3d/track/tracker_config.hpp"

namespace mot3d {

/// One 3D detection of one frame. Only `box` drives tracking; the rest is carried to the tracks it feeds.
struct Detection {
  Box3D box;                                      ///< KITTI camera frame; must be valid (finite, sizes >= 0)
  double score = 0.0;                             ///< detector confidence (any finite value)
  int class_id = 0;                               ///< the dataset's class id (see Dataset)
  std::array<double, 4> bbox_2d{-1, -1, -1, -1};  ///< image box x1, y1, x2, y2, pixels (-1 when unknown)
  double alpha = -10.0;                           ///< KITTI observation angle, radians (-10 when unknown)
  std::int64_t tag = -1;  ///< the caller's own value (an index, say), carried unchanged to the tracks it feeds
};

/// Life-cycle stage of a track in the current frame.
enum class TrackStatus {
  kTentative,  ///< fewer than min_hits matches so far
  kConfirmed,  ///< min_hits matches or more, matched in this frame
  kCoasting    ///< not matched in this frame (reported at its prediction while younger than max_age)
};

/// A track as the tracker reports it after a frame.
struct Track {
  std::int64_t id = 0;  ///< positive, unique within a Tracker's lifetime (and a run's, see first_id)
  Box3D box;            ///< state estimate: updated when matched, else predicted; yaw in [-pi, pi)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< (vx, vy, vz), metres per frame
  Detection detection;                                 ///< the detection most recently matched to it (birth included)
  int hits = 1;                                        ///< matched detections, birth included
  int time_since_update = 0;                           ///< frames since the last match (0 when matched in this frame)
  int age = 0;                                         ///< frames predicted since birth
  TrackStatus status = TrackStatus::kTentative;
};

/// The AB3DMOT tracker for one object class.
///
/// Each update(): every live track is predicted one frame (constant velocity); detections and predictions
/// are compared with the configured affinity (exact IoU only for pairs whose BEV footprints may overlap);
/// pairs are chosen (Hungarian or greedy) and those failing the threshold rejected; matched tracks are
/// updated by the Kalman filter after orientation correction; each unmatched detection starts a track;
/// tracks are reported when they have missed fewer than max_age frames in a row and have min_hits hits or
/// the tracker is still in its first min_hits frames; tracks that missed max_age frames are deleted.
/// With the defaults (preset kitti-2020) the output equals AB3DMOT's 2020 release track for track.
///
/// Once warm (buffers sized to the largest frame seen) update() allocates nothing.
class Tracker {
 public:
  /// Validates `config` (std::invalid_argument on failure). IDs are allocated from first_id (>= 1) upwards.
  explicit Tracker(const TrackerConfig& config = {}, std::int64_t first_id = 1);
  ~Tracker();
  Tracker(Tracker&&) noexcept;
  Tracker& operator=(Tracker&&) noexcept;
  Tracker(const Tracker&);
  Tracker& operator=(const Tracker&);

  /// Processes one frame. Call it for every frame, with an empty span when there are no detections.
  /// Returns the tracks reported in this frame, newest first (AB3DMOT's order); the view is valid until the
  /// next call of update() or reset(). Throws std::invalid_argument, before changing any state, when a
  /// detection's box or score is not finite or a size is negative.
  std::span<const Track> update(std::span<const Detection> detections);

  /// Forgets every track and the frame count; IDs restart at first_id.
  void reset(std::int64_t first_id = 1);

  /// All live tracks, reported or not, oldest first. Valid until the next update() or reset().
  [[nodiscard]] std::span<const Track> live_tracks() const noexcept;
  /// Kalman state (10 or 11 entries, see ConstantVelocityModel) of live track i.
  [[nodiscard]] Eigen::VectorXd state(std::size_t i) const;
  /// Kalman state covariance of live track i.
  [[nodiscard]] Eigen::MatrixXd covariance(std::size_t i) const;

  [[nodiscard]] std::int64_t next_id() const noexcept;
  [[nodiscard]] int frame_count() const noexcept;
  [[nodiscard]] const TrackerConfig& config() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mot3d
