#pragma once
/// \file
/// TrackerConfig: every setting of the AB3DMOT tracker, with defaults and units.

#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "mot3d/filter/motion_model.hpp"

namespace mot3d {

/// How a detection and a predicted track are compared. IoU-like metrics are similarities (higher is
/// better, a match needs affinity >= threshold); distance metrics are costs (a match needs
/// distance <= threshold).
enum class AffinityMetric {
  kIou3d,        ///< 3D IoU, unitless in [0, 1]
  kGiou3d,       ///< generalised 3D IoU (AB3DMOT 2022), unitless in [-1, 1]
  kIouBev,       ///< bird's-eye-view IoU, unitless in [0, 1]
  kGiouBev,      ///< bird's-eye-view GIoU, unitless in [-1, 1]
  kDist3d,       ///< distance between geometric centres, metres
  kDistBev,      ///< distance between centres in the x-z plane, metres
  kMahalanobis,  ///< Mahalanobis distance of the detection under the track's innovation covariance, unitless
  /// MCTrack's Ro-GDIoU in the ground plane (ro_gdiou_bev, TrackerConfig::ro_gdiou_area_weight and
  /// ro_gdiou_centre_weight), unitless in (-(the weights' sum), 1]. Always scores the full matrix: the
  /// sparse candidate pairs have no bound for it (TrackerConfig::association is ignored).
  kRoGdiouBev
};

/// How pairs are chosen from the affinity matrix.
enum class MatchAlgorithm {
  kHungarian,  ///< optimal assignment (maximum total affinity), then pairs failing the threshold dropped
  kGreedy      ///< best pair first, then pairs failing the threshold dropped
};

/// How the tracker finds the pairs it scores. Both give the same tracks, bit for bit; they differ in cost.
enum class Association {
  /// Candidate pairs from a BEV grid over the tracks, cut by a gate that no pair able to match fails, and
  /// the assignment solved on those pairs: cost grows with the detections, tracks and candidate pairs.
  /// Hungarian matching on a signed metric (GIoU, distances, Mahalanobis) depends on pairs that cannot
  /// match as well; its search scores those only where a bound from the centre distance cannot rule them
  /// out (GatedAssignmentSolver; see docs/speed-and-scale.md, Scale).
  kSparse,
  /// Every detection scored against every track and the assignment solved on the full matrix, as AB3DMOT
  /// does: cost grows with their product. Kept as the reference the sparse path is tested against.
  kDense
};

/// How a track moves from one step to the next.
enum class MotionModel {
  /// Constant velocity (AB3DMOT): position += velocity, a linear Kalman filter.
  kConstantVelocity,
  /// Constant turn rate and velocity (CTRV), for vehicles: the state's 8th to 10th entries are the speed
  /// along the heading, the vertical velocity and the yaw rate, each per step; the box moves along an arc
  /// of its heading, predicted by an extended Kalman filter (the model's Jacobian for the covariance).
  kConstantTurnRate,
  /// Constant acceleration (MCTrack's CA): a 13-D state with the accelerations (ax, ay, az) after the
  /// velocities, position += v + a / 2 and v += a each step (MotionNoise's acceleration variances).
  kConstantAcceleration,
  /// Constant turn rate and acceleration (CTRA), for vehicles: CTRV's state with an 11th entry, the
  /// acceleration along the heading per step^2 (MotionNoise's acceleration variances); the box moves along
  /// the arc of its heading at a speed changing linearly, an extended Kalman filter.
  kConstantTurnRateAcceleration,
  /// The kinematic bicycle (Poly-MOT's model for vehicles): the 10th entry is a front steering angle
  /// instead of a turn rate, and the 11th the acceleration along the heading. The box's centre sits
  /// midway along a wheelbase of 0.8 of its length: it moves at the slip angle atan(tan(steering) / 2) off
  /// its heading and turns at speed * sin(slip) / (wheelbase / 2), so a standing vehicle does not turn.
  kBicycle
};

/// True for the motion models whose state holds the speed along the heading (CTRV, CTRA, bicycle) rather
/// than a Cartesian velocity.
[[nodiscard]] constexpr bool moves_along_heading(MotionModel m) noexcept {
  return m == MotionModel::kConstantTurnRate || m == MotionModel::kConstantTurnRateAcceleration ||
         m == MotionModel::kBicycle;
}

/// True for the metrics that are distances (lower is better).
[[nodiscard]] constexpr bool is_distance(AffinityMetric m) noexcept {
  return m == AffinityMetric::kDist3d || m == AffinityMetric::kDistBev || m == AffinityMetric::kMahalanobis;
}

/// The range TrackerConfig::frame_period must lie in, seconds: a microsecond to a day.
inline constexpr double kMinFramePeriod = 1e-6;
inline constexpr double kMaxFramePeriod = 86400.0;

/// The longest TrackerConfig::size_window and heading_window.
inline constexpr int kMaxSizeWindow = 9;

/// Settings of one tracker (one object class). Defaults are AB3DMOT's 2020 release for KITTI.
struct TrackerConfig {
  AffinityMetric metric = AffinityMetric::kIou3d;
  /// Similarity metrics: the minimum affinity of a match (unitless). Distance metrics: the maximum
  /// distance of a match (metres; unitless for Mahalanobis).
  double threshold = 0.01;
  MatchAlgorithm algorithm = MatchAlgorithm::kHungarian;
  int min_hits = 3;  ///< frames: matched detections (birth included) before a track is reported
  int max_age = 2;   ///< frames: a track that has missed this many frames in a row is deleted
  /// Flip the track's yaw by pi before an update when it disagrees with the detection by more than 90
  /// degrees (AB3DMOT's orientation correction). Yaws are unwrapped by 2 pi as well (yaw_unwrap).
  bool orientation_correction = true;
  /// Before an update, turn the track's yaw by 2 pi when it and the detection's are 270 degrees or more
  /// apart, so the filter never averages across the wrap (AB3DMOT always does). false together with
  /// orientation_correction false removes both steps: the paper's ablation row "remove orientation
  /// correction" (Table IV (d), sAMOTA 92.87 on KITTI val Car) is that, not the flip alone (93.06).
  bool yaw_unwrap = true;
  /// Use the 11-D state with a yaw rate instead of AB3DMOT's 10-D state.
  bool angular_velocity = false;
  /// The motion model; ctrv, ctra and bicycle need angular_velocity and detection_velocity off (their state has
  /// the yaw rate already, and a detector's Cartesian velocity is not one of its linear measurements).
  MotionModel motion_model = MotionModel::kConstantVelocity;
  MotionNoise noise{};
  /// A matter of speed only: both give the same tracks.
  Association association = Association::kSparse;

  // ---- Beyond AB3DMOT. Each is off by default, and with all of them off the tracks are AB3DMOT's. ----

  /// Seconds a step of the motion model stands for (KITTI: 0.1, its 10 Hz; nuScenes key frames: 0.5). It
  /// turns a detector's velocity (metres per second) and a frame's time (FrameContext::timestamp) into steps.
  double frame_period = 0.1;
  /// Predict each frame by its real time step, (timestamp - previous timestamp) / frame_period steps, when
  /// FrameContext::timestamp is given (nuScenes' key frames are 0.45-0.55 s apart); else one step a frame.
  bool time_aware = false;
  /// Fuse the detector's velocity (Detection::velocity, when a detection has one): a track starts with it,
  /// and each update fuses it as a measurement of the ground-plane velocity after the box's.
  bool detection_velocity = false;
  /// Variance of a detector's velocity, (metres per step)^2: the measurement noise of the velocity update
  /// and the initial velocity variance of a track born with one.
  double velocity_variance = 1.0;
  /// Detections scoring below this are dropped before anything else (-inf: none).
  double score_floor = -std::numeric_limits<double>::infinity();
  /// Non-maximum suppression of the input: of two detections whose BEV IoU exceeds this, the lower-scoring
  /// one is dropped (ties: the later one). 1 (the default) keeps every detection; else in (0, 1).
  double nms_threshold = 1.0;
  /// Aligned overlap (Fast-Poly's A-gIoU with giou_3d): the overlap metrics (iou_3d, giou_3d, iou_bev,
  /// giou_bev) compare a detection and a track with both headings set to 0, each footprint axis-aligned
  /// about its centre (length along x, width along z), so heading noise does not move the overlap.
  bool aligned_overlap = false;
  /// Weights of ro_gdiou_bev's enclosing-area term and its centre-distance term (MCTrack: 1 and 1), >= 0.
  double ro_gdiou_area_weight = 1.0;
  double ro_gdiou_centre_weight = 1.0;
  /// Scale-NMS (Poly-MOT, Fast-Poly): the suppression compares footprints with their length and width
  /// multiplied by this (> 0), so that near-duplicate small boxes, whose footprints barely touch, overlap.
  /// 1 (the default) compares the boxes as they are. Only with nms_threshold < 1.
  double nms_scale = 1.0;
  /// MCTrack's BackPredict cost, the weight w in [0, 1] of its "Fusion" state: a pair's affinity is
  /// (1 - w) times the metric of the detection and the predicted track plus w times the metric of the two
  /// one step back, the detection moved back by its own velocity (Detection::velocity, when it has one;
  /// else where it is) and the track where its filter was before this frame's prediction (its centre less
  /// its velocity times the step). 0 (the default): the predicted track alone. Not with mahalanobis; the
  /// association is dense.
  double back_predict = 0.0;
  /// Decoupled size smoothing: a track reports as its size the median of its last size_window matched
  /// detections' sizes (each of l, w, h apart), while its filter estimates the box as before (1, the
  /// default: the filter's size). 1..kMaxSizeWindow.
  int size_window = 1;
  /// Decoupled heading smoothing: a track reports its heading moved by the mean offset of its last
  /// heading_window matched detections' headings from it (each modulo pi, so a back-to-front detection
  /// counts as the same heading), while its filter estimates the heading as before (1, the default: the
  /// filter's). 1..kMaxSizeWindow.
  int heading_window = 1;
  /// The offline mode, for batch runs (track_sequences, `mot3d track`): after a sequence, each track's
  /// reported centres are replaced by a fixed-interval smoother's over its whole life (smooth_centres), so
  /// every frame uses the track's later detections too. The online Tracker ignores it (it cannot see the
  /// future). Needs motion_model cv without detection_velocity, and mot3d's own ego compensation.
  bool offline_smoothing = false;
  /// Two-stage association (SimpleTrack, ByteTrack): detections scoring below this are matched only after
  /// the others, against the tracks those left unmatched, and never start a track (-inf: one stage).
  double two_stage_score = -std::numeric_limits<double>::infinity();
  /// Confidence life cycle: a track's score (Track::score) is its last matched detection's and drops by
  /// score_decay each frame it coasts (0: kept).
  double score_decay = 0.0;
  /// A track is reported only while its score is at least this (-inf: always, the other rules permitting).
  double min_report_score = -std::numeric_limits<double>::infinity();
  /// A track whose score falls below this dies, whatever its age (-inf: never by score).
  double min_track_score = -std::numeric_limits<double>::infinity();
};

/// Throws std::invalid_argument naming the field when `config` is unusable: a non-finite threshold, an IoU
/// threshold outside (0, 1], a GIoU threshold outside (-1, 1], a non-positive distance threshold, min_hits < 1,
/// max_age < 1, a non-positive or non-finite variance, a frame_period outside [kMinFramePeriod,
/// kMaxFramePeriod], a NaN score setting, an nms_threshold outside (0, 1], an nms_scale not positive and
/// finite, a back_predict outside [0, 1] or with mahalanobis, a size_window or heading_window
/// outside 1..kMaxSizeWindow, offline_smoothing with a motion_model other than cv or with detection_velocity, a motion
/// model along the heading (ctrv, ctra, bicycle) with angular_velocity or detection_velocity, or a negative or
/// non-finite score_decay. After validate() succeeds a Tracker built from the config cannot fail on configuration.
void validate(const TrackerConfig& config);

[[nodiscard]] std::string_view to_string(AffinityMetric m) noexcept;
[[nodiscard]] std::string_view to_string(MatchAlgorithm a) noexcept;
/// Parses the names used in configs and on the command line (`iou_3d`, `giou_3d`, `iou_bev`, `giou_bev`,
/// `dist_3d`, `dist_bev`, `mahalanobis`, `ro_gdiou_bev`; `hungarian`, `greedy`).
[[nodiscard]] std::optional<AffinityMetric> parse_affinity_metric(std::string_view s) noexcept;
[[nodiscard]] std::optional<MatchAlgorithm> parse_match_algorithm(std::string_view s) noexcept;
[[nodiscard]] std::string_view to_string(Association a) noexcept;
[[nodiscard]] std::string_view to_string(MotionModel m) noexcept;
/// Parses `cv`, `ctrv`, `ca`, `ctra` and `bicycle`.
[[nodiscard]] std::optional<MotionModel> parse_motion_model(std::string_view s) noexcept;
/// Parses `sparse` and `dense`.
[[nodiscard]] std::optional<Association> parse_association(std::string_view s) noexcept;

}  // namespace mot3d
