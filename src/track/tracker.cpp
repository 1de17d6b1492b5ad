// The tracker: its stages in the order a frame runs them. Each stage is a file of its own:
//   prefilter.cpp    which detections the frame works on (score floor, NMS, the two-stage split)
//   motion.cpp       prediction (CV, CTRV, real time steps), the ego's change of frame, the Kalman update
//   affinity.cpp     how alike a detection and a track are, and the candidate pairs (affinity_bounds.hpp,
//                    far_affinities.cpp: the bounds that let association skip the far pairs)
//   association.cpp  which detection updates which track (Hungarian or greedy, dense or sparse, two stages)
//   life_cycle.cpp   IDs, hits and misses, scores, reporting and death
#include "mot3d/track/tracker.hpp"

#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <variant>
#include <vector>

#include <fmt/format.h>

#include "affinity.hpp"
#include "association.hpp"
#include "life_cycle.hpp"
#include "motion.hpp"
#include "prefilter.hpp"
#include "track_set.hpp"

namespace mot3d {
namespace {

using track_detail::Affinities;
using track_detail::Associator;
using track_detail::LifeCycle;
using track_detail::MeasurementPrediction;
using track_detail::Motion;
using track_detail::Prefilter;
using track_detail::TrackSet;

/// detection_error(d) is empty: the usual answer, found without building a string (every tracked frame
/// checks every detection).
bool usable(const Detection& d) noexcept {
  const Box3D& b = d.box;
  const bool finite = std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.z) && std::isfinite(b.yaw) &&
                      std::isfinite(b.l) && std::isfinite(b.w) && std::isfinite(b.h) && std::isfinite(d.score);
  return finite && b.l > 0.0 && b.w > 0.0 && b.h > 0.0 && (!d.velocity || d.velocity->allFinite());
}

void check_detections(std::span<const Detection> detections) {
  for (std::size_t i = 0; i < detections.size(); ++i) {
    if (usable(detections[i])) continue;
    throw std::invalid_argument(fmt::format("detection {}: {}", i, detection_error(detections[i])));
  }
}

/// The tracker over an N-dimensional state (10, or 11 with a yaw rate); Tracker holds one of the two.
template <int N>
class Core {
 public:
  Core(const TrackerConfig& config, std::int64_t first_id)
      : config_(config),
        prefilter_(config),
        motion_(config),
        affinities_(config),
        associator_(config),
        life_(config, first_id) {
    set_.motion_model = config.motion_model;
    set_.size_window = config.size_window;
    set_.heading_window = config.heading_window;
  }

  std::span<const Track> update(std::span<const Detection> in, const FrameContext& context) {
    // Every detection may start a track: refuse the frame before changing anything if the IDs would run out.
    life_.check_ids_for(in.size());
    const double step = motion_.steps_since_last(context);
    ++frame_count_;
    motion_.predict(set_, step);
    for (Track& track : set_.tracks) LifeCycle::age(track);
    if (context.ego_motion) motion_.change_frame(set_, *context.ego_motion);
    if (context.centre_motion) motion_.move_centres(set_, *context.centre_motion);

    const Prefilter::Selection selection = prefilter_.select(in);
    const std::span<const Detection> dets = selection.detections;
    predictions_.clear();
    if (affinities_.needs_predictions()) {
      for (std::size_t t = 0; t < set_.size(); ++t) predictions_.push_back(motion_.measurement_prediction(set_, t));
    }
    affinities_.prepare(dets, set_.tracks, predictions_, step);
    associator_.match(affinities_, selection.first_stage);

    const std::span<const int> matches = associator_.matches();
    for (std::size_t d = 0; d < dets.size(); ++d) {
      const int t = matches[d];
      if (t < 0) continue;
      motion_.correct(set_, static_cast<std::size_t>(t), dets[d]);
      LifeCycle::hit(set_.tracks[static_cast<std::size_t>(t)], dets[d]);
      set_.matched(static_cast<std::size_t>(t), dets[d].box);
    }
    for (const int d : associator_.births()) {
      const Detection& det = dets[static_cast<std::size_t>(d)];
      set_.add(life_.birth(det), motion_.start(det));
    }
    set_.smooth_sizes();
    life_.report(set_.tracks, frame_count_, reported_);
    set_.remove_if([&](const Track& track) { return life_.dead(track); });
    motion_.finish_frame(context);
    return reported_;
  }

  void reset(std::int64_t first_id) {
    set_.clear();
    reported_.clear();
    frame_count_ = 0;
    life_.reset(first_id);
    motion_.reset();
  }

  std::span<const Track> live() const noexcept { return set_.tracks; }
  const typename TrackSet<N>::Filter::State& state(std::size_t i) const { return set_.filters[live_index(i)].x(); }
  const typename TrackSet<N>::Filter::StateCov& covariance(std::size_t i) const {
    return set_.covariance(live_index(i));
  }
  std::int64_t next_id() const noexcept { return life_.next_id(); }
  int frame_count() const noexcept { return frame_count_; }
  const TrackerConfig& config() const noexcept { return config_; }

 private:
  std::size_t live_index(std::size_t i) const {
    if (i >= set_.size()) throw std::out_of_range(fmt::format("live track {} of {}", i, set_.size()));
    return i;
  }

  TrackerConfig config_;
  Prefilter prefilter_;
  Motion<N> motion_;
  Affinities affinities_;
  Associator associator_;
  LifeCycle life_;
  TrackSet<N> set_;
  std::vector<MeasurementPrediction> predictions_;
  std::vector<Track> reported_;
  int frame_count_ = 0;
};

}  // namespace

struct Tracker::Impl {
  std::variant<Core<10>, Core<11>, Core<13>> core;
  static Impl make(const TrackerConfig& config, std::int64_t first_id) {
    if (config.motion_model == MotionModel::kConstantAcceleration) return Impl{Core<13>(config, first_id)};
    if (config.angular_velocity || config.motion_model == MotionModel::kConstantTurnRateAcceleration ||
        config.motion_model == MotionModel::kBicycle)
      return Impl{Core<11>(config, first_id)};
    return Impl{Core<10>(config, first_id)};
  }
};

namespace {

void check_first_id(std::int64_t first_id) {
  if (first_id < 1 || first_id > kMaxTrackId) {
    throw std::invalid_argument(fmt::format("first_id must be in 1..{}, got {}", kMaxTrackId, first_id));
  }
}

[[noreturn]] void moved_from() {
  throw std::logic_error("mot3d::Tracker: used after being moved from (assign a Tracker to it first)");
}

const TrackerConfig kEmptyConfig{};

}  // namespace

std::string detection_error(const Detection& d) {
  if (usable(d)) return {};
  const Box3D& b = d.box;
  for (const auto& [name, v] : {std::pair{"x", b.x},
                                {"y", b.y},
                                {"z", b.z},
                                {"yaw", b.yaw},
                                {"l", b.l},
                                {"w", b.w},
                                {"h", b.h},
                                {"score", d.score}}) {
    if (!std::isfinite(v)) return fmt::format("{} must be finite, got {}", name, v);
  }
  for (const auto& [name, v] : {std::pair{"l", b.l}, {"w", b.w}, {"h", b.h}}) {
    if (!(v > 0.0)) return fmt::format("{} must be positive, got {}", name, v);
  }
  if (d.velocity && !d.velocity->allFinite()) {
    return fmt::format("velocity must be finite, got ({}, {})", d.velocity->x(), d.velocity->y());
  }
  return {};
}

Tracker::Tracker(const TrackerConfig& config, std::int64_t first_id) {
  validate(config);
  check_first_id(first_id);
  impl_ = std::make_unique<Impl>(Impl::make(config, first_id));
}

Tracker::~Tracker() = default;
Tracker::Tracker(Tracker&&) noexcept = default;
Tracker& Tracker::operator=(Tracker&&) noexcept = default;
Tracker::Tracker(const Tracker& other) : impl_(other.impl_ ? std::make_unique<Impl>(*other.impl_) : nullptr) {}
Tracker& Tracker::operator=(const Tracker& other) {
  if (this != &other) impl_ = other.impl_ ? std::make_unique<Impl>(*other.impl_) : nullptr;
  return *this;
}

bool Tracker::valid() const noexcept { return impl_ != nullptr; }

std::span<const Track> Tracker::update(std::span<const Detection> detections) { return update(detections, {}); }

std::span<const Track> Tracker::update(std::span<const Detection> detections, const FrameContext& context) {
  if (!impl_) moved_from();
  check_detections(detections);
  if (context.timestamp && !std::isfinite(*context.timestamp)) {
    throw std::invalid_argument(fmt::format("timestamp must be finite, got {}", *context.timestamp));
  }
  if (context.centre_motion) {
    if (context.ego_motion) throw std::invalid_argument("give ego_motion or centre_motion, not both");
    if (!context.centre_motion->linear.allFinite() || !context.centre_motion->translation.allFinite()) {
      throw std::invalid_argument("centre_motion must be finite");
    }
  }
  if (context.ego_motion) {
    const double error = rigidity_error(*context.ego_motion);
    if (!(error <= kRigidTolerance)) {
      throw std::invalid_argument(fmt::format(
          "ego_motion must be a finite rigid transform (an orthonormal rotation with det 1, to {})", kRigidTolerance));
    }
    if (error > kExactRigidity) {
      FrameContext exact = context;
      exact.ego_motion = orthonormalized(*context.ego_motion);
      return std::visit([&](auto& core) { return core.update(detections, exact); }, impl_->core);
    }
  }
  return std::visit([&](auto& core) { return core.update(detections, context); }, impl_->core);
}

void Tracker::reset(std::int64_t first_id) {
  if (!impl_) moved_from();
  check_first_id(first_id);
  std::visit([&](auto& core) { core.reset(first_id); }, impl_->core);
}

std::span<const Track> Tracker::live_tracks() const noexcept {
  if (!impl_) return {};
  return std::visit([](const auto& core) { return core.live(); }, impl_->core);
}

Eigen::VectorXd Tracker::state(std::size_t i) const {
  if (!impl_) moved_from();
  return std::visit([&](const auto& core) -> Eigen::VectorXd { return core.state(i); }, impl_->core);
}

Eigen::MatrixXd Tracker::covariance(std::size_t i) const {
  if (!impl_) moved_from();
  return std::visit([&](const auto& core) -> Eigen::MatrixXd { return core.covariance(i); }, impl_->core);
}

std::int64_t Tracker::next_id() const noexcept {
  if (!impl_) return 0;
  return std::visit([](const auto& core) { return core.next_id(); }, impl_->core);
}

int Tracker::frame_count() const noexcept {
  if (!impl_) return 0;
  return std::visit([](const auto& core) { return core.frame_count(); }, impl_->core);
}

const TrackerConfig& Tracker::config() const noexcept {
  if (!impl_) return kEmptyConfig;
  return std::visit([](const auto& core) -> const TrackerConfig& { return core.config(); }, impl_->core);
}

}  // namespace mot3d
