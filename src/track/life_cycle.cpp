#include "life_cycle.hpp"

#include <stdexcept>

#include <fmt/format.h>

namespace mot3d::track_detail {

LifeCycle::LifeCycle(const TrackerConfig& config, std::int64_t first_id) noexcept
    : min_hits_(config.min_hits),
      max_age_(config.max_age),
      score_decay_(config.score_decay),
      min_report_score_(config.min_report_score),
      min_track_score_(config.min_track_score),
      next_id_(first_id) {}

void LifeCycle::check_ids_for(std::size_t detections) const {
  if (static_cast<std::uint64_t>(detections) > static_cast<std::uint64_t>(kMaxTrackId - next_id_ + 1)) {
    throw std::overflow_error(fmt::format("track IDs exhausted: {} detections, next ID {}, largest ID {}", detections,
                                          next_id_, kMaxTrackId));
  }
}

Track LifeCycle::birth(const Detection& det) {
  Track track;
  track.id = next_id_++;
  track.detection = det;
  track.score = det.score;
  return track;
}

void LifeCycle::age(Track& track) noexcept {
  ++track.age;
  ++track.time_since_update;
}

void LifeCycle::hit(Track& track, const Detection& det) noexcept {
  track.time_since_update = 0;
  ++track.hits;
  track.detection = det;
  track.score = det.score;
}

void LifeCycle::report(std::span<Track> tracks, int frame, std::vector<Track>& out) const {
  out.clear();
  const bool warmup = frame <= min_hits_;
  for (std::size_t k = tracks.size(); k-- > 0;) {
    Track& track = tracks[k];
    track.status = track.time_since_update > 0 ? TrackStatus::kCoasting
                   : track.hits >= min_hits_   ? TrackStatus::kConfirmed
                                               : TrackStatus::kTentative;
    if (track.time_since_update > 0 && score_decay_ > 0.0) track.score -= score_decay_;
    if (!dead(track) && (track.hits >= min_hits_ || warmup) && track.score >= min_report_score_) out.push_back(track);
  }
}

}  // namespace mot3d::track_detail
