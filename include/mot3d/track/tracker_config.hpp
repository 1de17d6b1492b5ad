#pragma once
/// \file
/// TrackerConfig: every setting of the AB3DMOT tracker, with defaults and units.

#include <optional>
#include <string>
#include <string_view>

#include "mot3d/filter/motion_model.hpp"

namespace mot3d {

/// How a detection and a predicted track are compared. IoU-like metrics are similarities (higher is
/// better, a match needs affinity >= threshold); distance metrics are costs (a match needs
/// distance <= threshold).
enum class AffinityMetric {
  kIou3d,       ///< 3D IoU, unitless in [0, 1]
  kGiou3d,      ///< generalised 3D IoU (AB3DMOT 2022), unitless in [-1, 1]
  kIouBev,      ///< bird's-eye-view IoU, unitless in [0, 1]
  kGiouBev,     ///< bird's-eye-view GIoU, unitless in [-1, 1]
  kDist3d,      ///< distance between geometric centres, metres
  kDistBev,     ///< distance between centres in the x-z plane, metres
  kMahalanobis  ///< Mahalanobis distance of the detection under the track's innovation covariance, unitless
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
  /// out (GatedAssignmentSolver; see the README's scale section).
  kSparse,
  /// Every detection scored against every track and the assignment solved on the full matrix, as AB3DMOT
  /// does: cost grows with their product. Kept as the reference the sparse path is tested against.
  kDense
};

/// True for the metrics that are distances (lower is better).
[[nodiscard]] constexpr bool is_distance(AffinityMetric m) noexcept {
  return m == AffinityMetric::kDist3d || m == AffinityMetric::kDistBev || m == AffinityMetric::kMahalanobis;
}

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
  /// degrees (AB3DMOT's orientation correction). Yaws are unwrapped to an acute difference either way.
  bool orientation_correction = true;
  /// Use the 11-D state with a yaw rate instead of AB3DMOT's 10-D state.
  bool angular_velocity = false;
  MotionNoise noise{};
  /// A matter of speed only: both give the same tracks.
  Association association = Association::kSparse;
};

/// Throws std::invalid_argument naming the field when `config` is unusable: a non-finite threshold,
/// an IoU threshold outside (0, 1], a GIoU threshold outside (-1, 1], a non-positive distance threshold,
/// min_hits < 1, max_age < 1, or a non-positive or non-finite variance. After validate() succeeds a
/// Tracker built from the config cannot fail on configuration.
void validate(const TrackerConfig& config);

[[nodiscard]] std::string_view to_string(AffinityMetric m) noexcept;
[[nodiscard]] std::string_view to_string(MatchAlgorithm a) noexcept;
/// Parses the names used in configs and on the command line (`iou_3d`, `giou_3d`, `iou_bev`, `giou_bev`,
/// `dist_3d`, `dist_bev`, `mahalanobis`; `hungarian`, `greedy`).
[[nodiscard]] std::optional<AffinityMetric> parse_affinity_metric(std::string_view s) noexcept;
[[nodiscard]] std::optional<MatchAlgorithm> parse_match_algorithm(std::string_view s) noexcept;
[[nodiscard]] std::string_view to_string(Association a) noexcept;
/// Parses `sparse` and `dense`.
[[nodiscard]] std::optional<Association> parse_association(std::string_view s) noexcept;

}  // namespace mot3d
