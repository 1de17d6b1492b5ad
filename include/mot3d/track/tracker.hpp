#pragma once
/// \file
/// Tracker: AB3DMOT's online 3D multi-object tracker (Weng et al., IROS 2020).

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>

#include "mot3d/geometry/box3d.hpp"
#include "mot3d/geometry/rigid_transform.hpp"
#include "mot3d/track/tracker_config.hpp"

namespace mot3d {

/// One 3D detection of one frame. Only `box` drives tracking; the rest is carried to the tracks it feeds.
struct Detection {
  Box3D box;           ///< KITTI camera frame; every field finite, l, w, h > 0 (see detection_error)
  double score = 0.0;  ///< detector confidence (any finite value)
  int class_id = 0;    ///< the dataset's class id (see Dataset)
  std::array<double, 4> bbox_2d{-1, -1, -1, -1};  ///< image box x1, y1, x2, y2, pixels (-1 when unknown)
  double alpha = -10.0;                           ///< KITTI observation angle, radians (-10 when unknown)
  std::int64_t tag = -1;  ///< the caller's own value (an index, say), carried unchanged to the tracks it feeds
  /// The detector's velocity over the ground, (vx, vz) in the box's frame (KITTI camera: x right, z
  /// forward), metres per second; nullopt when the detector gives none. Used with
  /// TrackerConfig::detection_velocity.
  std::optional<Eigen::Vector2d> velocity;
};

/// What a frame brings besides its detections. Both are optional; without them a frame is one step of the
/// motion model and the sensor is taken not to move.
struct FrameContext {
  /// The frame's time, seconds (any origin, increasing from frame to frame). With
  /// TrackerConfig::time_aware the prediction spans (timestamp - previous timestamp) / frame_period steps.
  std::optional<double> timestamp;
  /// The ego's motion since the previous frame: current_from_previous, taking points in the previous
  /// frame's sensor coordinates to this frame's (inverse(world_from_current) * world_from_previous). Each
  /// track's prediction is moved by it before association: centre, heading, velocity and covariance.
  /// Its rotation must be orthonormal to kRigidTolerance; the tracker uses the nearest rotation to it.
  std::optional<RigidTransform> ego_motion;
  /// AB3DMOT 2022's ego compensation (`mot3d track --compat ab3dmot-2022`), exclusive with ego_motion: each
  /// track's predicted centre is moved by this map and nothing else is (heading, velocity and covariance
  /// stay as predicted), as the release does. Its map need not be rigid; the release's is not
  /// (io::read_ab3dmot_2022_centre_motion). Every entry must be finite.
  std::optional<AffineTransform> centre_motion;
};

/// What makes `d` unusable by the tracker, or an empty string when it is fine: the rule of Tracker::update
/// and of the detection readers alike (every box field and the score finite, l, w and h positive), e.g.
/// "l must be positive, got 0". A velocity, when given, must be finite.
[[nodiscard]] std::string detection_error(const Detection& d);

/// The largest track ID a Tracker allocates (IDs never wrap around).
inline constexpr std::int64_t kMaxTrackId = std::numeric_limits<std::int64_t>::max() - 1;

/// Life-cycle stage of a track in the current frame.
enum class TrackStatus {
  kTentative,  ///< fewer than min_hits matches so far
  kConfirmed,  ///< min_hits matches or more, matched in this frame
  kCoasting    ///< not matched in this frame (reported at its prediction while younger than max_age)
};

/// A track as the tracker reports it after a frame.
struct Track {
  std::int64_t id = 0;  ///< positive, unique within a Tracker's lifetime (and a run's, see first_id)
  /// State estimate: updated when matched, else predicted. Yaw in [-pi, pi) from the first predict on; a
  /// track's first frame keeps the detection's yaw as AB3DMOT does when it lies within one turn of the
  /// range (|yaw| < 3 pi: KITTI has detections of 3.1517), and wraps it by whole turns when further out.
  Box3D box;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< (vx, vy, vz), metres per frame
  Detection detection;                                 ///< the detection most recently matched to it (birth included)
  int hits = 1;                                        ///< matched detections, birth included
  int time_since_update = 0;                           ///< frames since the last match (0 when matched in this frame)
  int age = 0;                                         ///< frames predicted since birth
  /// The track's confidence: its last matched detection's score, less TrackerConfig::score_decay for each
  /// frame it has coasted since (so, with no decay, detection.score). Written as the track's score.
  double score = 0.0;
  TrackStatus status = TrackStatus::kTentative;
};

/// The AB3DMOT tracker for one object class.
///
/// Each update(): every live track is predicted one frame (constant velocity); detections and predictions
/// are compared with the configured affinity; pairs are chosen (Hungarian or greedy) and those failing the
/// threshold rejected; matched tracks are
/// updated by the Kalman filter after orientation correction; each unmatched detection starts a track;
/// tracks are reported when they have missed fewer than max_age frames in a row and have min_hits hits or
/// the tracker is still in its first min_hits frames; tracks that missed max_age frames are deleted.
/// With the defaults (preset kitti-2020) the output equals AB3DMOT's 2020 release track for track.
///
/// Association (TrackerConfig::association): by default only the pairs a BEV grid over the tracks puts
/// near each detection are scored, and of those only the ones that pass a gate no pair able to match
/// fails; the assignment is then solved on those pairs (Hungarian on a signed metric also scores the far
/// pairs its search cannot rule out by distance), with the full-matrix result exactly, ties included.
/// Per frame the cost grows with the detections, tracks and candidate pairs, not their product.
///
/// Once warm (buffers sized to the largest frame seen: detections, tracks and candidate pairs) update()
/// allocates nothing.
///
/// A moved-from Tracker is empty: valid() is false, it has no tracks, frame_count() and next_id() are 0,
/// config() is the default, and update(), reset(), state() and covariance() throw std::logic_error until
/// a Tracker is assigned to it. A Tracker is not thread-safe: use one per thread, or lock around it.
class Tracker {
 public:
  /// Validates `config` (std::invalid_argument on failure). IDs are allocated from first_id upwards;
  /// first_id must be in 1..kMaxTrackId (std::invalid_argument otherwise).
  explicit Tracker(const TrackerConfig& config = {}, std::int64_t first_id = 1);
  ~Tracker();
  Tracker(Tracker&&) noexcept;
  Tracker& operator=(Tracker&&) noexcept;
  Tracker(const Tracker&);
  Tracker& operator=(const Tracker&);

  /// Processes one frame. Call it for every frame, with an empty span when there are no detections.
  /// Returns the tracks reported in this frame, newest first (AB3DMOT's order); the view is valid until the
  /// next call of update() or reset(). Throws, before changing any state, std::invalid_argument when a
  /// detection is unusable (detection_error names the field), std::overflow_error when the detections
  /// could need IDs beyond kMaxTrackId.
  std::span<const Track> update(std::span<const Detection> detections);
  /// The same with the frame's time and the ego's motion (see FrameContext). Also std::invalid_argument,
  /// before changing any state, for a non-finite timestamp or one not after the previous frame's (with
  /// time_aware), an ego motion that is not a finite rigid transform to kRigidTolerance, a centre motion
  /// with a non-finite entry, and both an ego motion and a centre motion.
  std::span<const Track> update(std::span<const Detection> detections, const FrameContext& context);

  /// Forgets every track and the frame count; IDs restart at first_id (checked as in the constructor).
  void reset(std::int64_t first_id = 1);

  /// False only for a moved-from Tracker.
  [[nodiscard]] bool valid() const noexcept;

  /// All live tracks, reported or not, oldest first. Valid until the next update() or reset().
  [[nodiscard]] std::span<const Track> live_tracks() const noexcept;
  /// Kalman state (10 or 11 entries, see ConstantVelocityModel) of live track i (std::out_of_range for i
  /// past live_tracks()).
  [[nodiscard]] Eigen::VectorXd state(std::size_t i) const;
  /// Kalman state covariance of live track i (std::out_of_range for i past live_tracks()).
  [[nodiscard]] Eigen::MatrixXd covariance(std::size_t i) const;

  [[nodiscard]] std::int64_t next_id() const noexcept;
  [[nodiscard]] int frame_count() const noexcept;
  [[nodiscard]] const TrackerConfig& config() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mot3d
