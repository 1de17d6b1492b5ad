#pragma once
// The tracker's affinity stage: how alike a detection and a track are, and which pairs can match at all
// (internal).

#include <array>
#include <cstddef>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>

#include "affinity_bounds.hpp"
#include "mot3d/geometry/bev_grid.hpp"
#include "mot3d/geometry/overlap.hpp"
#include "mot3d/track/tracker.hpp"
#include "motion.hpp"

namespace mot3d::track_detail {

/// A T on the heap that copies by value, so that what holds it stays copyable (Tracker is).
template <typename T>
class CopiedPtr {
 public:
  CopiedPtr() = default;
  explicit CopiedPtr(std::unique_ptr<T> p) noexcept : p_(std::move(p)) {}
  CopiedPtr(const CopiedPtr& o) : p_(o.p_ ? std::make_unique<T>(*o.p_) : nullptr) {}
  CopiedPtr(CopiedPtr&&) noexcept = default;
  CopiedPtr& operator=(const CopiedPtr& o) {
    if (this != &o) p_ = o.p_ ? std::make_unique<T>(*o.p_) : nullptr;
    return *this;
  }
  CopiedPtr& operator=(CopiedPtr&&) noexcept = default;
  ~CopiedPtr() = default;
  T* operator->() const noexcept { return p_.get(); }
  explicit operator bool() const noexcept { return p_ != nullptr; }

 private:
  std::unique_ptr<T> p_;
};

/// Candidate pairs, one row a detection: row d's track indices cols[begin[d] .. begin[d + 1]) and their
/// affinities.
struct CandidateRows {
  std::vector<int> begin, cols;
  std::vector<double> values;
};

/// The affinity matrix of a frame (detections x tracks, higher is better) under TrackerConfig's metric,
/// entry by entry, and its candidate pairs. prepare() readies a frame; every other call reads the boxes it
/// was given. A new affinity is a case of affinity() with, for sparse association, its reach in
/// candidates().
class Affinities {
 public:
  explicit Affinities(const TrackerConfig& config);

  /// Whether prepare() needs each track's MeasurementPrediction (the Mahalanobis distance).
  [[nodiscard]] bool needs_predictions() const noexcept { return metric_ == AffinityMetric::kMahalanobis; }

  /// Readies the frame's detections and predicted tracks (and, when needs_predictions(), the tracks'
  /// predictions, one a track), `step` steps after the previous frame. The spans must outlive every later
  /// call until the next prepare().
  void prepare(std::span<const Detection> detections,
               std::span<const Track> tracks,
               std::span<const MeasurementPrediction> predictions,
               double step = 1.0);

  /// The affinity of detection d and track t (with back_predict, mixed with the pair one step back).
  [[nodiscard]] double affinity(std::size_t d, std::size_t t) const noexcept {
    return back_ ? mix(own_affinity(d, t), back_->own_affinity(d, t)) : own_affinity(d, t);
  }
  /// The matrix entry (d, t): affinity(d, t), with IoU exactly 0 for pairs whose footprints cannot touch
  /// (the polygon work skipped).
  [[nodiscard]] double entry(std::size_t d, std::size_t t) const noexcept {
    return back_ ? mix(own_entry(d, t), back_->own_entry(d, t)) : own_entry(d, t);
  }
  /// The rows 0..rows of the matrix, row-major.
  void fill_rows(std::size_t rows, std::vector<double>& out) const;
  /// The block of the given detections and tracks, row-major.
  void fill_block(std::span<const int> detections, std::span<const int> tracks, std::vector<double>& out) const;
  /// The candidate pairs of detections 0..rows: every pair that can reach the threshold (for Hungarian on
  /// IoU every pair of non-zero IoU, for Hungarian on a signed metric every pair in its gate), each tested
  /// exactly, found from a grid over the track centres.
  void candidates(std::size_t rows, CandidateRows& out);

  /// The smallest affinity a match may have: the threshold, or minus it for a distance.
  [[nodiscard]] double min_affinity() const noexcept { return is_distance(metric_) ? -threshold_ : threshold_; }
  [[nodiscard]] bool is_iou() const noexcept {
    return metric_ == AffinityMetric::kIou3d || metric_ == AffinityMetric::kIouBev;
  }
  [[nodiscard]] bool is_giou() const noexcept {
    return metric_ == AffinityMetric::kGiou3d || metric_ == AffinityMetric::kGiouBev;
  }
  [[nodiscard]] AffinityMetric metric() const noexcept { return metric_; }
  [[nodiscard]] double threshold() const noexcept { return threshold_; }
  [[nodiscard]] std::size_t detection_count() const noexcept { return dets_.size(); }
  [[nodiscard]] std::size_t track_count() const noexcept { return tracks_.size(); }
  /// The frame's detections, tracks and predictions as prepare() took them (detections and tracks with
  /// their headings at 0 under aligned_overlap).
  [[nodiscard]] std::span<const Detection> detections() const noexcept { return dets_; }
  [[nodiscard]] std::span<const Track> tracks() const noexcept { return tracks_; }
  [[nodiscard]] std::span<const MeasurementPrediction> predictions() const noexcept { return predictions_; }
  /// The box of detection `index` (side 0) or track `index` (side 1).
  [[nodiscard]] const Box3D& box(int side, std::size_t index) const noexcept {
    return side == 0 ? dets_[index].box : tracks_[index].box;
  }

  // What FarAffinities bounds far pairs with, valid after candidates().
  /// The largest standard deviation of track t's innovation in the ground plane (Mahalanobis).
  [[nodiscard]] double sigma(std::size_t t) const noexcept { return sigma_[t]; }
  [[nodiscard]] std::span<const double> sigmas() const noexcept { return sigma_; }
  /// The grid over the track centres.
  [[nodiscard]] const BevGrid& track_grid() const noexcept { return grid_; }
  /// A grid over detections 0..rows, as fine as track_grid(), built anew on each call.
  [[nodiscard]] const BevGrid& detection_grid(std::size_t rows) const;
  /// giou_pair_floor of detection d and track t.
  [[nodiscard]] double giou_floor(std::size_t d, std::size_t t) const noexcept {
    return giou_pair_floor(far_terms_[0][d], far_terms_[1][t], metric_ == AffinityMetric::kGiouBev);
  }

 private:
  [[nodiscard]] double own_affinity(std::size_t d, std::size_t t) const noexcept;
  [[nodiscard]] double own_entry(std::size_t d, std::size_t t) const noexcept {
    return (is_iou() && !may_overlap_bev(box(0, d), box(1, t))) ? 0.0 : own_affinity(d, t);
  }
  [[nodiscard]] double mix(double predicted, double back) const noexcept {
    return (1.0 - back_weight_) * predicted + back_weight_ * back;
  }
  void prepare_back(std::span<const Detection> detections, std::span<const Track> tracks, double step);
  [[nodiscard]] bool uses_corners() const noexcept {
    return is_iou() || is_giou() || metric_ == AffinityMetric::kRoGdiouBev;
  }
  void prepare_corners();
  void prepare_box_terms(std::size_t rows);
  [[nodiscard]] double mahalanobis_sigma(std::size_t t) const noexcept;

  AffinityMetric metric_;
  double threshold_;
  bool hungarian_;
  bool aligned_;
  double ro_area_weight_, ro_centre_weight_;
  double back_weight_, frame_period_;
  CopiedPtr<Affinities> back_;  // back_predict > 0: the same metric over the boxes one step back
  std::vector<Detection> back_dets_;
  std::vector<Track> back_tracks_;
  std::vector<Detection> aligned_dets_;  // aligned_overlap: the frame's boxes with their headings at 0
  std::vector<Track> aligned_tracks_;
  std::span<const Detection> dets_;
  std::span<const Track> tracks_;
  std::span<const MeasurementPrediction> predictions_;
  // This frame's, reused from frame to frame.
  std::vector<BevRect> det_rects_, trk_rects_;  // for the overlap metrics
  std::vector<BevFootprint> det_shapes_, trk_shapes_;
  std::vector<Eigen::LDLT<Eigen::Matrix<double, 7, 7>>> innovation_;  // Mahalanobis: S of each track, factored
  std::array<std::vector<BoxTerms>, 2> far_terms_;                    // GIoU: detections, tracks
  BevGrid grid_;
  std::vector<double> tx_, tz_, reach_, sigma_;
  mutable BevGrid det_grid_;
  mutable std::vector<double> det_x_, det_z_;
};

}  // namespace mot3d::track_detail
