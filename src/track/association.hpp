#pragma once
// The tracker's association stage: which detection updates which track (internal).

#include <cstddef>
#include <span>
#include <vector>

#include "affinity.hpp"
#include "mot3d/assign/gated_assignment.hpp"
#include "mot3d/assign/linear_assignment.hpp"
#include "mot3d/assign/sparse_assignment.hpp"
#include "mot3d/track/tracker.hpp"

namespace mot3d::track_detail {

/// Pairs a frame's detections with its predicted tracks on the prepared Affinities: the first stage's
/// detections against every track, by TrackerConfig's algorithm (Hungarian or greedy) over the full matrix
/// (dense) or, with the same result, over the candidate pairs (sparse); pairs below the threshold are
/// rejected; then the second stage's detections against the tracks left unmatched, on the full block
/// between them (dense) or, with the same result, the candidate pairs of that block (sparse).
class Associator {
 public:
  static constexpr int kUnassigned = -1;  ///< left out by the assignment
  static constexpr int kRejected = -2;    ///< assigned below the threshold: both sides stay unmatched

  explicit Associator(const TrackerConfig& config);

  /// Matches detections 0..first_stage, then first_stage..detection_count() of `affinities`.
  void match(Affinities& affinities, std::size_t first_stage);

  /// Per detection: its track, kUnassigned or kRejected.
  [[nodiscard]] std::span<const int> matches() const noexcept { return first_.det_to_trk; }
  /// The first stage's unmatched detections, which start tracks: first those the assignment left out,
  /// then those it paired below the threshold, each group in detection order. This is the order in which
  /// AB3DMOT builds its unmatched list, and it decides the IDs.
  [[nodiscard]] std::span<const int> births() const noexcept { return births_; }

 private:
  /// One matching's outcome: per detection its track, kUnassigned or kRejected; per track whether matched.
  struct Matching {
    std::vector<int> det_to_trk;
    std::vector<char> trk_matched;
    void reset(std::size_t detections, std::size_t tracks) {
      det_to_trk.assign(detections, kUnassigned);
      trk_matched.assign(tracks, 0);
    }
    /// Detection d assigned to track t with affinity `value`: a match, or rejected below the threshold.
    void settle(std::size_t d, int t, double value, double min_affinity);
  };

  void match_dense(const Affinities& a, std::size_t nd);
  void match_sparse(Affinities& a, std::size_t nd, Matching& out);
  void greedy_sparse(const Affinities& a, std::size_t nd, Matching& out);
  void match_second_stage(const Affinities& a, std::size_t first_stage);
  void match_second_stage_sparse(const Affinities& a, std::size_t first_stage);
  void assign(const MatrixView& view, std::span<int> picks);
  void list_births(std::size_t first_stage);

  bool hungarian_;
  bool sparse_;
  // Per-frame scratch, reused.
  Matching first_;  // every detection; the second stage's are filled in after the first's
  std::vector<int> births_;
  // The sparse second stage: its detections and the unmatched tracks, copied, with their own Affinities.
  Affinities second_affinities_;
  Matching second_;
  std::vector<int> second_cols_;  // the second stage's columns: the tracks the first left unmatched
  std::vector<Detection> second_dets_;
  std::vector<Track> second_trks_;
  std::vector<MeasurementPrediction> second_predictions_;
  std::vector<double> matrix_, block_, costs_;
  std::vector<int> rows_, free_dets_, free_trks_, block_pick_, order_, cand_row_, greedy_scratch_;
  CandidateRows candidates_;
  LinearAssignmentSolver solver_;
  SparseAssignmentSolver sparse_solver_;
  GatedAssignmentSolver gated_solver_;
};

}  // namespace mot3d::track_detail
