#pragma once
// The tracker's life-cycle stage: track IDs, hits and misses, scores, reporting and death (internal).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "mot3d/track/tracker.hpp"

namespace mot3d::track_detail {

/// Birth, bookkeeping and death of tracks by TrackerConfig's min_hits, max_age, score_decay,
/// min_report_score and min_track_score, and the IDs they get.
class LifeCycle {
 public:
  LifeCycle(const TrackerConfig& config, std::int64_t first_id) noexcept;

  /// Throws std::overflow_error, before anything changes, when `detections` births could exhaust the IDs.
  void check_ids_for(std::size_t detections) const;
  /// A new track of `det`, with the next ID.
  [[nodiscard]] Track birth(const Detection& det);
  /// A track predicted one more frame.
  static void age(Track& track) noexcept;
  /// A track matched to `det` in this frame.
  static void hit(Track& track, const Detection& det) noexcept;
  /// Sets each track's status and coasting score; `out` gets the tracks reported this frame (the
  /// `frame`-th, from 1), newest first.
  void report(std::span<Track> tracks, int frame, std::vector<Track>& out) const;
  /// Dead by age (max_age frames missed in a row) or by score (below min_track_score).
  [[nodiscard]] bool dead(const Track& track) const noexcept {
    return track.time_since_update >= max_age_ || track.score < min_track_score_;
  }

  [[nodiscard]] std::int64_t next_id() const noexcept { return next_id_; }
  void reset(std::int64_t first_id) noexcept { next_id_ = first_id; }

 private:
  int min_hits_;
  int max_age_;
  double score_decay_;
  double min_report_score_;
  double min_track_score_;
  std::int64_t next_id_;
};

}  // namespace mot3d::track_detail
