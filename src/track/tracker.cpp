#include "mot3d/track/tracker.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <variant>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Cholesky>

#include "mot3d/assign/linear_assignment.hpp"
#include "mot3d/filter/kalman_filter.hpp"
#include "mot3d/filter/motion_model.hpp"
#include "mot3d/geometry/overlap.hpp"

namespace mot3d {
namespace {

constexpr double kPi = std::numbers::pi;

/// Wraps the yaw state into [-pi, pi) after predict and update. For a yaw less than a turn out of range
/// this is AB3DMOT's single 2*pi step, bit for bit; a yaw further out (a detection of 19.35 rad, say) is
/// reduced by whole turns, where the single step would leave it out of range for frames on end.
void wrap_yaw(double& yaw) noexcept { yaw = wrap_angle(yaw); }

/// The yaw a track starts with: the detection's as given when the single 2*pi step would bring it into
/// range (AB3DMOT starts there, and its output keeps yaws such as 3.1517 in a track's first frame), else
/// reduced by whole turns, so a yaw many turns out never reaches the output.
double birth_yaw(double yaw) noexcept { return std::abs(yaw) < 3.0 * kPi ? yaw : wrap_angle(yaw); }

/// Brings the track's yaw next to the measured yaw before a Kalman update (AB3DMOT 2020, `update`).
/// `measured` is wrapped into range in place. With `flip`, a difference of more than 90 degrees is taken
/// for a box seen back to front and the track turned by pi; the difference is then made acute by a 2*pi
/// step, so the filter never averages angles across the wrap.
void correct_orientation(double& track_yaw, double& measured, bool flip) noexcept {
  wrap_yaw(track_yaw);
  wrap_yaw(measured);
  if (flip) {
    const double diff = std::abs(measured - track_yaw);
    if (diff > kPi / 2.0 && diff < kPi * 3.0 / 2.0) {
      track_yaw += kPi;
      if (track_yaw > kPi) track_yaw -= 2.0 * kPi;
      if (track_yaw < -kPi) track_yaw += 2.0 * kPi;
    }
  }
  if (std::abs(measured - track_yaw) >= kPi * 3.0 / 2.0) {
    track_yaw += measured > 0.0 ? 2.0 * kPi : -2.0 * kPi;
  }
}

/// Residual of a Mahalanobis comparison: the yaw difference is taken modulo pi into [-pi/2, pi/2], the
/// same ambiguity that orientation correction resolves.
void wrap_yaw_residual(BoxMeasurement& y) noexcept {
  double d = wrap_angle(y(3));
  if (d > kPi / 2.0) d -= kPi;
  if (d < -kPi / 2.0) d += kPi;
  y(3) = d;
}

void check_detections(std::span<const Detection> detections) {
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const std::string problem = detection_error(detections[i]);
    if (!problem.empty()) throw std::invalid_argument(fmt::format("detection {}: {}", i, problem));
  }
}

/// The tracker over an N-dimensional state; Tracker holds one of two instantiations.
template <int N>
class Core {
 public:
  using Model = ConstantVelocityModel<N>;
  using Filter = KalmanFilter<N, 7>;

  Core(const TrackerConfig& config, std::int64_t first_id)
      : config_(config), model_(config.noise), next_id_(first_id) {}

  std::span<const Track> update(std::span<const Detection> dets) {
    // Every detection may start a track: refuse the frame before changing anything if the IDs would run out.
    if (static_cast<std::uint64_t>(dets.size()) > static_cast<std::uint64_t>(kMaxTrackId - next_id_ + 1)) {
      throw std::overflow_error(fmt::format("track IDs exhausted: {} detections, next ID {}, largest ID {}",
                                            dets.size(), next_id_, kMaxTrackId));
    }
    ++frame_count_;
    predict_all();
    compute_affinity(dets);
    match(dets.size());
    update_matched(dets);
    start_tracks(dets);
    report_and_prune();
    return reported_;
  }

  void reset(std::int64_t first_id) {
    tracks_.clear();
    filters_.clear();
    reported_.clear();
    frame_count_ = 0;
    next_id_ = first_id;
  }

  std::span<const Track> live() const noexcept { return tracks_; }
  const Filter& filter(std::size_t i) const { return filters_.at(i); }
  std::int64_t next_id() const noexcept { return next_id_; }
  int frame_count() const noexcept { return frame_count_; }
  const TrackerConfig& config() const noexcept { return config_; }

 private:
  void sync_track(std::size_t t) noexcept {
    const typename Filter::State& x = filters_[t].x();
    tracks_[t].box = box_from_state(x);
    tracks_[t].velocity = x.template segment<3>(7);
  }

  void predict_all() {
    for (std::size_t t = 0; t < tracks_.size();) {
      Filter& kf = filters_[t];
      kf.predict(model_.f, model_.q);
      wrap_yaw(kf.x()(3));
      Track& trk = tracks_[t];
      ++trk.age;
      ++trk.time_since_update;
      if (!kf.x().allFinite()) {  // cannot happen with valid input; never let a NaN reach the output
        tracks_.erase(tracks_.begin() + static_cast<std::ptrdiff_t>(t));
        filters_.erase(filters_.begin() + static_cast<std::ptrdiff_t>(t));
        continue;
      }
      sync_track(t);
      ++t;
    }
  }

  double affinity(const Box3D& det, std::size_t t) const noexcept {
    const Box3D& trk = tracks_[t].box;
    switch (config_.metric) {
      case AffinityMetric::kIou3d:
        return iou_3d(det, trk);
      case AffinityMetric::kGiou3d:
        return giou_3d(det, trk);
      case AffinityMetric::kIouBev:
        return iou_bev(det, trk);
      case AffinityMetric::kGiouBev:
        return giou_bev(det, trk);
      case AffinityMetric::kDist3d:
        return -centre_distance_3d(det, trk);
      case AffinityMetric::kDistBev:
        return -centre_distance_bev(det, trk);
      case AffinityMetric::kMahalanobis: {
        BoxMeasurement y = to_measurement(det) - model_.h * filters_[t].x();
        wrap_yaw_residual(y);
        return -std::sqrt(std::max(0.0, y.dot(innovation_[t].solve(y))));
      }
    }
    return 0.0;
  }

  /// affinity_ = (detections x tracks), higher is better.
  void compute_affinity(std::span<const Detection> dets) {
    const std::size_t nd = dets.size();
    const std::size_t nt = tracks_.size();
    affinity_.resize(nd * nt);
    if (config_.metric == AffinityMetric::kMahalanobis) {
      innovation_.resize(nt);
      for (std::size_t t = 0; t < nt; ++t) {
        innovation_[t].compute(filters_[t].innovation_covariance(model_.h, model_.r));
      }
    }
    // IoU is exactly 0 for pairs whose footprints cannot touch: skip the polygon work for them.
    const bool gate = config_.metric == AffinityMetric::kIou3d || config_.metric == AffinityMetric::kIouBev;
    for (std::size_t d = 0; d < nd; ++d) {
      const Box3D& det = dets[d].box;
      double* row = affinity_.data() + d * nt;
      for (std::size_t t = 0; t < nt; ++t) {
        row[t] = (gate && !may_overlap_bev(det, tracks_[t].box)) ? 0.0 : affinity(det, t);
      }
    }
  }

  static constexpr int kUnassigned = -1;
  static constexpr int kRejected = -2;

  /// det_to_trk_[d]: the matched track, kUnassigned or kRejected.
  void match(std::size_t nd) {
    const std::size_t nt = tracks_.size();
    det_to_trk_.assign(nd, kUnassigned);
    trk_matched_.assign(nt, 0);
    if (nd == 0 || nt == 0) return;
    const MatrixView view{affinity_.data(), static_cast<int>(nd), static_cast<int>(nt)};
    if (config_.algorithm == MatchAlgorithm::kHungarian) {
      solver_.solve(view, /*maximize=*/true, det_to_trk_);
    } else {
      greedy_assignment(view, /*maximize=*/true, det_to_trk_, greedy_scratch_);
    }
    const double min_affinity = is_distance(config_.metric) ? -config_.threshold : config_.threshold;
    for (std::size_t d = 0; d < nd; ++d) {
      const int t = det_to_trk_[d];
      if (t < 0) continue;
      if (view(static_cast<int>(d), t) < min_affinity) {
        det_to_trk_[d] = kRejected;  // assigned but too weak: both sides stay unmatched
      } else {
        trk_matched_[t] = 1;
      }
    }
  }

  void update_matched(std::span<const Detection> dets) {
    for (std::size_t d = 0; d < dets.size(); ++d) {
      const int t = det_to_trk_[d];
      if (t < 0) continue;
      Filter& kf = filters_[t];
      BoxMeasurement z = to_measurement(dets[d].box);
      correct_orientation(kf.x()(3), z(3), config_.orientation_correction);
      kf.update(z, model_.h, model_.r);  // S = HPH^T + R is positive definite: R is
      wrap_yaw(kf.x()(3));
      Track& trk = tracks_[t];
      trk.time_since_update = 0;
      ++trk.hits;
      trk.detection = dets[d];
      sync_track(t);
    }
  }

  /// New tracks for the unmatched detections: first those the assignment left out, then those it paired
  /// below the threshold, each group in detection order. This is the order in which AB3DMOT builds its
  /// unmatched list, and it decides the IDs.
  void start_tracks(std::span<const Detection> dets) {
    for (const int group : {kUnassigned, kRejected}) {
      for (std::size_t d = 0; d < dets.size(); ++d) {
        if (det_to_trk_[d] == group) start_track(dets[d]);
      }
    }
  }

  void start_track(const Detection& det) {
    typename Filter::State x0 = Filter::State::Zero();
    x0.template head<7>() = to_measurement(det.box);  // AB3DMOT starts at the detection as given
    x0(3) = birth_yaw(x0(3));
    filters_.emplace_back(x0, model_.p0);
    Track trk;
    trk.id = next_id_++;
    trk.detection = det;
    tracks_.push_back(trk);
    sync_track(tracks_.size() - 1);
  }

  void report_and_prune() {
    reported_.clear();
    const bool warmup = frame_count_ <= config_.min_hits;
    for (std::size_t k = tracks_.size(); k-- > 0;) {
      Track& trk = tracks_[k];
      trk.status = trk.time_since_update > 0      ? TrackStatus::kCoasting
                   : trk.hits >= config_.min_hits ? TrackStatus::kConfirmed
                                                  : TrackStatus::kTentative;
      if (trk.time_since_update < config_.max_age && (trk.hits >= config_.min_hits || warmup)) {
        reported_.push_back(trk);
      }
      if (trk.time_since_update >= config_.max_age) {
        tracks_.erase(tracks_.begin() + static_cast<std::ptrdiff_t>(k));
        filters_.erase(filters_.begin() + static_cast<std::ptrdiff_t>(k));
      }
    }
  }

  TrackerConfig config_;
  Model model_;
  std::int64_t next_id_;
  int frame_count_ = 0;
  std::vector<Track> tracks_;    // oldest first
  std::vector<Filter> filters_;  // filters_[i] belongs to tracks_[i]
  std::vector<Track> reported_;
  // Per-frame scratch, reused.
  std::vector<double> affinity_;
  std::vector<int> det_to_trk_;
  std::vector<char> trk_matched_;
  std::vector<int> greedy_scratch_;
  std::vector<Eigen::LDLT<Eigen::Matrix<double, 7, 7>>> innovation_;
  LinearAssignmentSolver solver_;
};

}  // namespace

struct Tracker::Impl {
  std::variant<Core<10>, Core<11>> core;
  static Impl make(const TrackerConfig& config, std::int64_t first_id) {
    if (config.angular_velocity) return Impl{Core<11>(config, first_id)};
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

std::span<const Track> Tracker::update(std::span<const Detection> detections) {
  if (!impl_) moved_from();
  check_detections(detections);
  return std::visit([&](auto& core) { return core.update(detections); }, impl_->core);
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
  return std::visit([&](const auto& core) -> Eigen::VectorXd { return core.filter(i).x(); }, impl_->core);
}

Eigen::MatrixXd Tracker::covariance(std::size_t i) const {
  if (!impl_) moved_from();
  return std::visit([&](const auto& core) -> Eigen::MatrixXd { return core.filter(i).p(); }, impl_->core);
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
