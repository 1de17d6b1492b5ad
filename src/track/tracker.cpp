#include "mot3d/track/tracker.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <variant>
#include <vector>

#include <fmt/format.h>
#include <Eigen/Cholesky>

#include "mot3d/assign/gated_assignment.hpp"
#include "mot3d/assign/linear_assignment.hpp"
#include "mot3d/assign/sparse_assignment.hpp"
#include "mot3d/filter/kalman_filter.hpp"
#include "mot3d/filter/motion_model.hpp"
#include "mot3d/geometry/bev_grid.hpp"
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
/// for a box seen back to front and the track turned by pi; with `unwrap`, a difference of 270 degrees or
/// more is then closed by a 2*pi step, so the filter never averages angles across the wrap.
/// Returns whether the track was turned by pi.
bool correct_orientation(double& track_yaw, double& measured, bool flip, bool unwrap) noexcept {
  wrap_yaw(track_yaw);
  wrap_yaw(measured);
  bool flipped = false;
  if (flip) {
    const double diff = std::abs(measured - track_yaw);
    if (diff > kPi / 2.0 && diff < kPi * 3.0 / 2.0) {
      track_yaw += kPi;
      if (track_yaw > kPi) track_yaw -= 2.0 * kPi;
      if (track_yaw < -kPi) track_yaw += 2.0 * kPi;
      flipped = true;
    }
  }
  if (unwrap && std::abs(measured - track_yaw) >= kPi * 3.0 / 2.0) {
    track_yaw += measured > 0.0 ? 2.0 * kPi : -2.0 * kPi;
  }
  return flipped;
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

/// The Kalman gains already computed, by covariance. A covariance evolves the same way whatever the
/// measurements (predict adds Q, update depends on P, H and R alone), so tracks with the same history of
/// hits and misses since birth share their P bit for bit: on KITTI val Car 36,770 updates see 6,323
/// distinct ones. A hit costs a hash and a compare of P's bits instead of the factorisation and the four
/// Joseph products, and returns exactly the computed Gain. Bounded (a tracker is made per sequence, and a
/// large table costs more in fresh pages than it saves): beyond kCapacity covariances new ones
/// are computed and not kept.
template <typename Filter>
class GainMemo {
 public:
  using StateCov = typename Filter::StateCov;
  using Gain = typename Filter::Gain;

  /// The Gain for covariance p, or nullptr when Filter::gain fails for it.
  const Gain* find(const StateCov& p, const typename Filter::Sensor& sensor) {
    const std::uint64_t h = hash(p);
    std::size_t slot = static_cast<std::size_t>(h) & (kSlots - 1);
    if (slots_.empty()) {
      slots_.assign(kSlots, -1);
      entries_.reserve(kCapacity);  // grown by doubling, it touched twice the pages and copied every entry
    }
    for (; slots_[slot] >= 0; slot = (slot + 1) & (kSlots - 1)) {
      const Entry& e = entries_[static_cast<std::size_t>(slots_[slot])];
      if (e.hash == h && std::memcmp(e.p.data(), p.data(), sizeof(double) * StateCov::SizeAtCompileTime) == 0) {
        return e.ok ? &e.gain : nullptr;
      }
    }
    if (entries_.size() >= kCapacity) {
      return Filter::gain(p, sensor, scratch_) ? &scratch_ : nullptr;
    }
    Entry& e = entries_.emplace_back();
    e.hash = h;
    e.p = p;
    e.ok = Filter::gain(p, sensor, e.gain);
    slots_[slot] = static_cast<int>(entries_.size() - 1);
    return e.ok ? &e.gain : nullptr;
  }

 private:
  static constexpr std::size_t kCapacity = 512;  // about 1.1 MB; young tracks share the most covariances
  static constexpr std::size_t kSlots = 1024;    // a power of two, at least twice kCapacity

  struct Entry {
    std::uint64_t hash = 0;
    StateCov p;
    Gain gain;
    bool ok = false;
  };

  /// The diagonal's bits in two lanes: ten words tell covariances apart as well as a hundred (histories
  /// differ in every variance), at a tenth of the cost. (Any hash would do: a hit is confirmed bit for bit.)
  static std::uint64_t hash(const StateCov& p) noexcept {
    std::array<std::uint64_t, 2> h{0x243F6A8885A308D3ULL, 0x13198A2E03707344ULL};
    for (int i = 0; i < StateCov::RowsAtCompileTime; ++i) {
      std::uint64_t& lane = h[static_cast<std::size_t>(i & 1)];
      lane = (lane ^ std::bit_cast<std::uint64_t>(p(i, i))) * 0x9E3779B97F4A7C15ULL;
      lane ^= lane >> 29;
    }
    const std::uint64_t out = (h[0] ^ (h[0] >> 31) ^ h[1]) * 0xBF58476D1CE4E5B9ULL;
    return out ^ (out >> 29);
  }

  std::vector<int> slots_;  // index into entries_, -1 for empty
  std::vector<Entry> entries_;
  Gain scratch_;
};

/// The tracker over an N-dimensional state; Tracker holds one of two instantiations.
template <int N>
class Core {
 public:
  using Model = ConstantVelocityModel<N>;
  using Filter = KalmanFilter<N, 7>;

  Core(const TrackerConfig& config, std::int64_t first_id)
      : config_(config),
        ctrv_(config.motion_model == MotionModel::kConstantTurnRate),
        model_(config.noise),
        transition_(model_.f, model_.q),
        sensor_(model_.h, model_.r),
        velocity_sensor_(velocity_observation(), Eigen::Matrix2d::Identity() * config.velocity_variance),
        next_id_(first_id) {}

  std::span<const Track> update(std::span<const Detection> in, const FrameContext& context) {
    // Every detection may start a track: refuse the frame before changing anything if the IDs would run out.
    if (static_cast<std::uint64_t>(in.size()) > static_cast<std::uint64_t>(kMaxTrackId - next_id_ + 1)) {
      throw std::overflow_error(fmt::format("track IDs exhausted: {} detections, next ID {}, largest ID {}", in.size(),
                                            next_id_, kMaxTrackId));
    }
    const double step = step_of(context);
    ++frame_count_;
    predict_all(step);
    if (context.ego_motion) move_tracks(*context.ego_motion);
    const std::span<const Detection> dets = select_detections(in);
    const std::span<const Detection> first = dets.first(first_stage_);
    prepare_corners(dets);
    if (sparse_applies()) {
      match_sparse(first);
    } else {
      compute_affinity(first);
      match(first.size());
    }
    if (first.size() < dets.size()) match_second_stage(dets);
    update_matched(dets);
    start_tracks(first);
    report_and_prune();
    if (context.timestamp) last_timestamp_ = *context.timestamp;
    return reported_;
  }

  void reset(std::int64_t first_id) {
    tracks_.clear();
    filters_.clear();
    reported_.clear();
    frame_count_ = 0;
    next_id_ = first_id;
    last_timestamp_.reset();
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
    if (ctrv_) {  // speed along the heading (cos yaw, -sin yaw) in the x-z plane, and the vertical velocity
      tracks_[t].velocity = Eigen::Vector3d(x(7) * std::cos(x(3)), x(8), -x(7) * std::sin(x(3)));
    } else {
      tracks_[t].velocity = x.template segment<3>(7);
    }
  }

  /// The CTRV prediction of filter `kf` over `s` steps: the box moves along the arc of its heading at its
  /// speed and yaw rate, and P <- F P F^T + s Q with F the motion's Jacobian (an extended Kalman filter).
  void predict_ctrv(Filter& kf, double s) const {
    typename Filter::State x = kf.x();
    const double th = x(3), v = x(7), w = x(9);
    const double c = std::cos(th), sn = std::sin(th);
    double dx, dz, dx_dth, dz_dth, dx_dv, dz_dv, dx_dw, dz_dw;
    if (std::abs(w * s) < 1e-6) {  // a straight step: the arc's limit, to first order in the turn
      dx = v * c * s;
      dz = -v * sn * s;
      dx_dth = -v * sn * s;
      dz_dth = -v * c * s;
      dx_dv = c * s;
      dz_dv = -sn * s;
      dx_dw = -0.5 * v * sn * s * s;
      dz_dw = -0.5 * v * c * s * s;
    } else {
      const double th1 = th + w * s;
      const double c1 = std::cos(th1), s1 = std::sin(th1);
      dx = v / w * (s1 - sn);
      dz = v / w * (c1 - c);
      dx_dth = v / w * (c1 - c);
      dz_dth = -v / w * (s1 - sn);
      dx_dv = (s1 - sn) / w;
      dz_dv = (c1 - c) / w;
      dx_dw = v * s * c1 / w - v * (s1 - sn) / (w * w);
      dz_dw = -v * s * s1 / w - v * (c1 - c) / (w * w);
    }
    typename Filter::StateCov f = Filter::StateCov::Identity();
    f(0, 3) = dx_dth;
    f(0, 7) = dx_dv;
    f(0, 9) = dx_dw;
    f(2, 3) = dz_dth;
    f(2, 7) = dz_dv;
    f(2, 9) = dz_dw;
    f(1, 8) = s;
    f(3, 9) = s;
    x(0) += dx;
    x(2) += dz;
    x(1) += x(8) * s;
    x(3) += w * s;
    kf = Filter(x, f * kf.p() * f.transpose() + model_.q * s);
  }

  /// Steps of the motion model from the previous frame to this one: 1, or with time_aware and timestamps
  /// the time between them over frame_period. Throws std::invalid_argument for time running backwards.
  double step_of(const FrameContext& context) const {
    if (!config_.time_aware || !context.timestamp || !last_timestamp_) return 1.0;
    const double dt = *context.timestamp - *last_timestamp_;
    if (!(dt > 0.0)) {
      throw std::invalid_argument(
          fmt::format("timestamp {} is not after the previous frame's, {}", *context.timestamp, *last_timestamp_));
    }
    return dt / config_.frame_period;
  }

  /// The transition over `step` steps: position += step * velocity, Q scaled by step (the model's noise is
  /// a random walk per step). One step is the model's own transition, untouched.
  const typename Filter::Transition& transition_for(double step) {
    if (step == 1.0) return transition_;
    if (!stepped_ || stepped_step_ != step) {
      typename Filter::StateCov f = model_.f;
      for (int i = 0; i < 3; ++i) f(i, 7 + i) = step;
      if constexpr (N == 11) f(3, 10) = step;
      stepped_.emplace(f, model_.q * step);
      stepped_step_ = step;
    }
    return *stepped_;
  }

  /// Moves every track into this frame's sensor coordinates: x' = J x with the rotation acting on the centre
  /// and the velocity (the track's velocity is over the ground, which the ego's motion does not change,
  /// expressed in the new axes), the heading turned by rotate_yaw and the centre translated; P' = J P J^T.
  void move_tracks(const RigidTransform& m) {
    // No motion: nothing to do (and a heading through rotate_yaw's atan2 could come back a bit apart).
    if (m.rotation == Eigen::Matrix3d::Identity() && m.translation.isZero(0.0)) return;
    typename Filter::StateCov j = Filter::StateCov::Identity();
    j.template block<3, 3>(0, 0) = m.rotation;
    if (!ctrv_) j.template block<3, 3>(7, 7) = m.rotation;  // CTRV's speed, climb and turn rate are the box's own
    for (std::size_t t = 0; t < tracks_.size(); ++t) {
      const Filter& kf = filters_[t];
      typename Filter::State x = kf.x();
      x.template head<3>() = m.apply(x.template head<3>());
      x(3) = rotate_yaw(m.rotation, x(3));
      wrap_yaw(x(3));
      if (!ctrv_) x.template segment<3>(7) = m.rotation * x.template segment<3>(7);
      const typename Filter::StateCov p = j * kf.p() * j.transpose();
      filters_[t] = Filter(x, p);
      sync_track(t);
    }
  }

  /// The detections the frame works on: `in`, or when a score floor, NMS or two stages are set, the ones
  /// kept, confident ones first (first_stage_ of them), each group in input order.
  std::span<const Detection> select_detections(std::span<const Detection> in) {
    constexpr double kOff = -std::numeric_limits<double>::infinity();
    const bool floor = config_.score_floor > kOff;
    const bool nms = config_.nms_threshold < 1.0;
    const bool two_stage = config_.two_stage_score > kOff;
    if (!floor && !nms && !two_stage) {
      first_stage_ = in.size();
      return in;
    }
    keep_.assign(in.size(), 1);
    for (std::size_t d = 0; d < in.size(); ++d) keep_[d] = in[d].score >= config_.score_floor;
    if (nms) suppress(in);
    selected_.clear();
    low_.clear();
    for (std::size_t d = 0; d < in.size(); ++d) {
      if (!keep_[d]) continue;
      (in[d].score >= config_.two_stage_score ? selected_ : low_).push_back(in[d]);
    }
    first_stage_ = selected_.size();
    selected_.insert(selected_.end(), low_.begin(), low_.end());
    return selected_;
  }

  /// Greedy BEV non-maximum suppression over the kept detections: best score first (ties: input order), each
  /// drops the later-ranked ones overlapping it by more than nms_threshold. A detection can only suppress
  /// those whose footprints may touch its own (nms_threshold > 0), which a grid over the detections finds:
  /// the same outcome as testing every later-ranked one, in time linear in the detections and their near
  /// pairs.
  void suppress(std::span<const Detection> in) {
    order_.clear();
    for (std::size_t d = 0; d < in.size(); ++d) {
      if (keep_[d]) order_.push_back(static_cast<int>(d));
    }
    // Ties broken by input order explicitly: std::sort, unlike std::stable_sort, needs no buffer.
    std::sort(order_.begin(), order_.end(), [&](int a, int b) {
      const double sa = in[static_cast<std::size_t>(a)].score, sb = in[static_cast<std::size_t>(b)].score;
      return sa > sb || (sa == sb && a < b);
    });
    nms_rank_.assign(in.size(), -1);
    nms_x_.resize(in.size());
    nms_z_.resize(in.size());
    double r_max = 0.0, r_sum = 0.0;
    for (std::size_t d = 0; d < in.size(); ++d) {
      nms_x_[d] = in[d].box.x;
      nms_z_[d] = in[d].box.z;
      const double r = circumradius(in[d].box);
      r_max = std::max(r_max, r);
      r_sum += r;
    }
    for (std::size_t i = 0; i < order_.size(); ++i)
      nms_rank_[static_cast<std::size_t>(order_[i])] = static_cast<int>(i);
    if (order_.empty()) return;
    const double cell = 2.0 * r_sum / static_cast<double>(in.size());
    nms_grid_.build(nms_x_, nms_z_, std::isfinite(cell) && cell > 0.0 ? cell : 1.0);
    for (std::size_t i = 0; i < order_.size(); ++i) {
      const auto a_index = static_cast<std::size_t>(order_[i]);
      if (!keep_[a_index]) continue;
      const Detection& a = in[a_index];
      nms_grid_.for_each_near(a.box.x, a.box.z, circumradius(a.box) + r_max, [&](int k) {
        const auto b = static_cast<std::size_t>(k);
        if (nms_rank_[b] > static_cast<int>(i) && keep_[b] && may_overlap_bev(a.box, in[b].box) &&
            iou_bev(a.box, in[b].box) > config_.nms_threshold) {
          keep_[b] = 0;
        }
      });
    }
  }

  /// The second stage: the low-score detections (those after first_stage_) against the tracks the first
  /// stage left unmatched, on the full block between them, with the same metric, algorithm and threshold.
  void match_second_stage(std::span<const Detection> dets) {
    const std::size_t n1 = first_stage_;
    const std::size_t n2 = dets.size() - n1;
    det_to_trk_.resize(dets.size(), kUnassigned);
    trk_matched_.resize(tracks_.size(), 0);
    free_trks_.clear();
    for (std::size_t t = 0; t < tracks_.size(); ++t) {
      if (!trk_matched_[t]) free_trks_.push_back(static_cast<int>(t));
    }
    const std::size_t ft = free_trks_.size();
    if (ft == 0) return;
    prepare_innovations();
    block_.resize(n2 * ft);
    for (std::size_t i = 0; i < n2; ++i) {
      for (std::size_t j = 0; j < ft; ++j) {
        block_[i * ft + j] = matrix_entry(n1 + i, dets[n1 + i].box, static_cast<std::size_t>(free_trks_[j]));
      }
    }
    const MatrixView view{block_.data(), static_cast<int>(n2), static_cast<int>(ft)};
    block_pick_.assign(n2, kUnassigned);
    if (config_.algorithm == MatchAlgorithm::kHungarian) {
      solver_.solve(view, /*maximize=*/true, block_pick_);
    } else {
      greedy_assignment(view, /*maximize=*/true, block_pick_, greedy_scratch_);
    }
    const double min_affinity = is_distance(config_.metric) ? -config_.threshold : config_.threshold;
    for (std::size_t i = 0; i < n2; ++i) {
      const int j = block_pick_[i];
      if (j < 0) continue;
      if (view(static_cast<int>(i), j) < min_affinity) {
        det_to_trk_[n1 + i] = kRejected;
      } else {
        const int t = free_trks_[static_cast<std::size_t>(j)];
        det_to_trk_[n1 + i] = t;
        trk_matched_[static_cast<std::size_t>(t)] = 1;
      }
    }
  }

  static typename KalmanFilter<N, 2>::Observation velocity_observation() {
    typename KalmanFilter<N, 2>::Observation h = KalmanFilter<N, 2>::Observation::Zero();
    h(0, 7) = 1.0;  // vx
    h(1, 9) = 1.0;  // vz: the ground plane is x-z
    return h;
  }

  /// The detector's velocity in metres per step.
  Eigen::Vector2d velocity_per_step(const Eigen::Vector2d& v) const { return v * config_.frame_period; }

  /// Fuses a detector velocity (metres per step) into filter `kf`: a second, independent measurement after
  /// the box's, so the joint update it equals needs no 9-D sensor.
  void fuse_velocity(Filter& kf, const Eigen::Vector2d& v) {
    KalmanFilter<N, 2> vf(kf.x(), kf.p());
    if (vf.update(v, velocity_sensor_)) kf = Filter(vf.x(), vf.p());
  }

  void predict_all(double step) {
    const typename Filter::Transition& transition = transition_for(step);
    for (std::size_t t = 0; t < tracks_.size();) {
      Filter& kf = filters_[t];
      if (ctrv_) {
        predict_ctrv(kf, step);
      } else {
        kf.predict(transition);
      }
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

  /// Each box's BEV rectangle and footprint, once a frame, for the overlap metrics (the pairs would each
  /// recompute them).
  void prepare_corners(std::span<const Detection> dets) {
    if (!uses_corners()) return;
    // The circles' radii (a hypot each) pay in a dense frame, where many neighbours fall between
    // may_overlap_bev's cheap bounds.
    const bool dense = dets.size() + tracks_.size() >= 64;
    const auto fill = [dense](auto&& box_at, std::size_t n, std::vector<BevRect>& rects,
                              std::vector<BevFootprint>& shapes) {
      rects.resize(n);
      shapes.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        rects[i] = bev_rect(box_at(i));
        shapes[i] = dense ? bev_footprint(box_at(i), rects[i]) : BevFootprint{corners_bev(rects[i])};
      }
    };
    fill([&](std::size_t i) -> const Box3D& { return dets[i].box; }, dets.size(), det_rects_, det_shapes_);
    fill([&](std::size_t i) -> const Box3D& { return tracks_[i].box; }, tracks_.size(), trk_rects_, trk_shapes_);
  }

  [[nodiscard]] bool uses_corners() const noexcept {
    return config_.metric == AffinityMetric::kIou3d || config_.metric == AffinityMetric::kGiou3d ||
           config_.metric == AffinityMetric::kIouBev || config_.metric == AffinityMetric::kGiouBev;
  }

  /// The affinity of detection d (box `det`) and track t.
  double affinity(std::size_t d, const Box3D& det, std::size_t t) const noexcept {
    const Box3D& trk = tracks_[t].box;
    switch (config_.metric) {
      case AffinityMetric::kIou3d:
        return iou_3d(det, trk, det_shapes_[d], trk_shapes_[t]);
      case AffinityMetric::kGiou3d:
        return giou_3d(det, trk, det_shapes_[d], trk_shapes_[t]);
      case AffinityMetric::kIouBev:
        return iou_bev(det, trk, det_shapes_[d], trk_shapes_[t]);
      case AffinityMetric::kGiouBev:
        return giou_bev(det, trk, det_shapes_[d], trk_shapes_[t]);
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

  [[nodiscard]] bool is_iou() const noexcept {
    return config_.metric == AffinityMetric::kIou3d || config_.metric == AffinityMetric::kIouBev;
  }

  /// The entry (d, t) of the affinity matrix: IoU is exactly 0 for pairs whose footprints cannot touch,
  /// so the polygon work is skipped for them.
  double matrix_entry(std::size_t d, const Box3D& det, std::size_t t) const noexcept {
    return (is_iou() && !may_overlap_bev(det, tracks_[t].box)) ? 0.0 : affinity(d, det, t);
  }

  void prepare_innovations() {
    if (config_.metric != AffinityMetric::kMahalanobis) return;
    const std::size_t nt = tracks_.size();
    innovation_.resize(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      innovation_[t].compute(filters_[t].innovation_covariance(sensor_));
    }
  }

  /// affinity_ = (detections x tracks), higher is better.
  void compute_affinity(std::span<const Detection> dets) {
    const std::size_t nd = dets.size();
    const std::size_t nt = tracks_.size();
    affinity_.resize(nd * nt);
    prepare_innovations();
    for (std::size_t d = 0; d < nd; ++d) {
      const Box3D& det = dets[d].box;
      double* row = affinity_.data() + d * nt;
      for (std::size_t t = 0; t < nt; ++t) row[t] = matrix_entry(d, det, t);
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

  // ---- Sparse association: the same pairs as match() on the full matrix, from candidate pairs only. ----

  /// The sparse path gives match()'s result exactly for every metric and algorithm: greedy on the
  /// candidates, Hungarian on IoU on the candidates (every other entry is 0), and Hungarian on a signed
  /// metric on the candidates plus the far pairs its search cannot rule out by distance (FarAffinities).
  [[nodiscard]] bool sparse_applies() const noexcept { return config_.association == Association::kSparse; }

  /// Hungarian matching on a signed metric: every track of the smaller side is paired, through pairs far
  /// below the threshold whose values decide the outcome.
  [[nodiscard]] bool needs_far_pairs() const noexcept {
    return config_.algorithm == MatchAlgorithm::kHungarian && !is_iou();
  }

  /// Fills the candidate rows cand_*_ (one per detection): every pair that can reach the threshold (for
  /// Hungarian on IoU: every pair of non-zero IoU) with its matrix entry. The grid over the track centres
  /// finds the pairs within a reach that depends on the metric; each is then tested exactly.
  void build_candidates(std::span<const Detection> dets) {
    const std::size_t nd = dets.size();
    const std::size_t nt = tracks_.size();
    cand_begin_.assign(nd + 1, 0);
    cand_col_.clear();
    cand_val_.clear();
    if (nd == 0 || nt == 0) return;
    prepare_innovations();
    if (config_.metric == AffinityMetric::kGiou3d || config_.metric == AffinityMetric::kGiouBev)
      prepare_box_terms(dets);
    tx_.resize(nt);
    tz_.resize(nt);
    double r_max = 0.0, v_max = 0.0, a_max = 0.0, a_min = std::numeric_limits<double>::infinity(),
           s_min = std::numeric_limits<double>::infinity();
    reach_.resize(nt);
    sigma_.resize(nt);
    for (std::size_t t = 0; t < nt; ++t) {
      const Box3D& b = tracks_[t].box;
      tx_[t] = b.x;
      tz_[t] = b.z;
      reach_[t] = circumradius(b);
      r_max = std::max(r_max, reach_[t]);
      v_max = std::max(v_max, b.l * b.w * b.h);
      a_max = std::max(a_max, b.l * b.w);
      a_min = std::min(a_min, b.l * b.w);
      s_min = std::min(s_min, std::min(b.l, b.w));
      if (config_.metric == AffinityMetric::kMahalanobis) {
        sigma_[t] = mahalanobis_sigma(t);
        reach_[t] = std::isfinite(sigma_[t]) ? config_.threshold * sigma_[t] : sigma_[t];
      }
    }
    const double tau = config_.threshold;
    const double min_affinity = is_distance(config_.metric) ? -tau : tau;
    // Hungarian on IoU keeps every non-zero entry, on a signed metric every pair in the gate (the rest
    // come from FarAffinities on demand); greedy keeps the pairs that reach the threshold.
    const bool hungarian = config_.algorithm == MatchAlgorithm::kHungarian;
    const bool iou = is_iou();
    double reach_max = 0.0;
    for (const double r : reach_) reach_max = std::max(reach_max, r);
    // Query radius of detection d: no track further away can reach the threshold.
    auto query_radius = [&](const Box3D& det) {
      switch (config_.metric) {
        case AffinityMetric::kIou3d:
        case AffinityMetric::kIouBev:
          return circumradius(det) + r_max;
        case AffinityMetric::kGiou3d:
        case AffinityMetric::kGiouBev: {
          const bool bev = config_.metric == AffinityMetric::kGiouBev;
          const GiouTerms g{bev ? det.l * det.w + a_max : det.l * det.w * det.h + v_max, std::min(det.l, det.w) + s_min,
                            det.l * det.w + a_min, bev ? 1.0 : det.h};
          return std::max(circumradius(det) + r_max, giou_reach(g, tau));
        }
        case AffinityMetric::kDist3d:
        case AffinityMetric::kDistBev:
          return tau;
        case AffinityMetric::kMahalanobis:
          return reach_max;
      }
      return std::numeric_limits<double>::infinity();
    };
    // Exact gate of a pair at BEV centre distance^2 dist2: false only when it cannot reach the threshold.
    auto in_gate = [&](std::size_t d, const Box3D& det, std::size_t t, double dist2) {
      const Box3D& trk = tracks_[t].box;
      double reach = 0.0;
      switch (config_.metric) {
        case AffinityMetric::kIou3d:
        case AffinityMetric::kIouBev:
          return may_overlap_bev(det, trk, det_shapes_[d], trk_shapes_[t]);
        case AffinityMetric::kGiou3d:
        case AffinityMetric::kGiouBev:
          // Out only when the pair's cost floor shows GIoU below the threshold (most pairs by the chord
          // bound's few products).
          return !giou_chord_rules_out(d, t, dist2, tau) && !(giou_pair_floor(d, t) > -tau);
        case AffinityMetric::kDist3d:
        case AffinityMetric::kDistBev:
          reach = tau;
          break;
        case AffinityMetric::kMahalanobis:
          reach = reach_[t];
          break;
      }
      reach *= 1.0 + 1e-9;
      return dist2 <= reach * reach;
    };
    // Cells about as wide as a typical query reaches.
    double cell = 0.0;
    for (std::size_t d = 0; d < nd; ++d) cell += query_radius(dets[d].box);
    cell = std::max(cell / static_cast<double>(nd), 1e-3);
    grid_.build(tx_, tz_, std::isfinite(cell) ? cell : 1e300);
    for (std::size_t d = 0; d < nd; ++d) {
      const Box3D& det = dets[d].box;
      const double radius = query_radius(det);
      // The grid's cells cover a square about the circle: the tracks in its corners are out at the cost of
      // a comparison (with room for the rounding of the squares; the radius bounds every track).
      const double reach2 = radius * radius * (1.0 + 1e-9);
      grid_.for_each_near(det.x, det.z, radius, [&](int ti) {
        const auto t = static_cast<std::size_t>(ti);
        const double dx = det.x - tx_[t], dz = det.z - tz_[t];
        const double dist2 = dx * dx + dz * dz;
        if (dist2 > reach2 || !in_gate(d, det, t, dist2)) return;
        // matrix_entry() without its second overlap test: IoU's gate is that test.
        const double a = affinity(d, det, t);
        if (hungarian ? (!iou || a != 0.0) : a >= min_affinity) {
          cand_col_.push_back(ti);
          cand_val_.push_back(a);
        }
      });
      cand_begin_[d + 1] = static_cast<int>(cand_col_.size());
    }
  }

  /// The radius of the circle about the footprint, rounded up (every use needs a radius at least the exact
  /// one: a reach, or "further apart than this, the footprints are disjoint"). sqrt is within 2 ulp of the
  /// exact value, and much cheaper than hypot, which only takes over when the squares under- or overflow.
  static double circumradius(const Box3D& b) noexcept {
    constexpr double kUp = 1.0 + 1e-15;
    const double s = b.l * b.l + b.w * b.w;
    if (s > 1e-300 && s < 1e300) return 0.5 * std::sqrt(s) * kUp;
    return 0.5 * std::hypot(b.l, b.w) * kUp;
  }

  /// GIoU of boxes far apart. Boxes whose centres are further apart than their circumradii have disjoint
  /// footprints, IoU 0 and GIoU = U / C - 1, with U their summed volumes (areas in BEV) and C their hull's.
  /// With centres D apart the BEV hull holds three disjoint pieces: the trapezoid between the boxes' chords
  /// through their centres across the joining line (each chord at least the box's shorter side s: at least
  /// D (s_a + s_b) / 2) and the half of each box beyond its chord (A / 2: a rectangle is symmetric about
  /// its centre). A 3D hull is that times the vertical span h, so C >= (D (s_a + s_b) + A_a + A_b) h / 2.
  /// The terms of that bound for a pair, or, with the extremes of a set standing in, for a box against
  /// any box of the set (U and A_a + A_b's largest and smallest, s's smallest, h's smallest):
  struct GiouTerms {
    double u;  ///< summed volumes (areas in BEV)
    double s;  ///< summed shorter sides
    double a;  ///< summed footprint areas
    double h;  ///< vertical span (1 in BEV)
  };

  /// The largest centre distance at which two disjoint boxes can still have GIoU >= tau: C <= U / (1 + tau)
  /// needs D <= (2 U / ((1 + tau) h) - A_a - A_b) / (s_a + s_b). (Overlapping boxes are within the sum of
  /// their circumradii, which callers add.)
  static double giou_reach(const GiouTerms& g, double tau) noexcept {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    if (!(1.0 + tau > 0.0)) return kInf;  // every GIoU reaches a threshold of -1
    const double r = (2.0 * g.u / ((1.0 + tau) * g.h) - g.a) / g.s;
    return std::isfinite(r) ? std::max(r, 0.0) * (1.0 + 1e-6) : kInf;
  }

  /// A lower bound on the cost -GIoU of disjoint boxes with centres d apart: 1 - U / C, and at least 0
  /// (GIoU <= IoU = 0), less a slack for rounding.
  static double giou_cost_floor(const GiouTerms& g, double d) noexcept {
    return giou_cost_floor_of_hull(g.u, 0.5 * (d * g.s + g.a), g.h);
  }

  /// The same from a lower bound `hull` on the BEV hull's area; `hull` loses a relative 1e-12 first.
  static double giou_cost_floor_of_hull(double u, double hull, double h) noexcept {
    const double f = 1.0 - u / (hull * (1.0 - 1e-12) * h);
    return (f > 0.0 ? f : 0.0) - 1e-9;
  }

  /// True when detection d and track t, centres dist2 apart squared, are out of the GIoU gate for threshold
  /// tau by the chord bound alone: their circumscribed circles are apart and giou_cost_floor() of the pair's
  /// own terms at that distance passes -tau with a relative 1e-6 to spare, far above the floors' slack. Then
  /// giou_pair_floor() rules the pair out too (its hull floor is never below the chord bound's), so this only
  /// spares it: D s h (1 + tau) >= 2 U (1 + 1e-6) - A h (1 + tau), squared, is a few products where the hull
  /// floor takes a square root and a division. Thresholds within 0.01 of -1 leave every pair to the floor.
  bool giou_chord_rules_out(std::size_t d, std::size_t t, double dist2, double tau) const noexcept {
    const double room = 1.0 + tau;
    if (!(room >= 0.01)) return false;
    const BoxTerms& a = far_terms_[0][d];
    const BoxTerms& b = far_terms_[1][t];
    const double r = a.radius + b.radius;
    if (!(dist2 > r * r * (1.0 + 1e-9))) return false;  // may overlap: the chord bound is for disjoint boxes
    const bool bev = config_.metric == AffinityMetric::kGiouBev;
    const double u = bev ? a.area + b.area : a.volume + b.volume;
    const double h = bev ? 1.0 : std::max(a.bottom, b.bottom) - std::min(a.top, b.top);
    const double per_metre = (a.short_side + b.short_side) * h * room;
    const double needed = 2.0 * u * (1.0 + 1e-6) - (a.area + b.area) * h * room;
    return needed <= 0.0 || dist2 * per_metre * per_metre >= needed * needed * (1.0 + 1e-6);
  }

  /// A lower bound on the cost -GIoU of detection d and track t (no tighter than -1 for footprints that may
  /// overlap), from disjoint_hull_area_floor, which is exact for equal boxes side by side. Footprints are
  /// disjoint when their circumscribed circles are, or else when they are apart along the line joining the
  /// centres (cars side by side in neighbouring lanes: their circles meet).
  double giou_pair_floor(std::size_t d, std::size_t t) const noexcept {
    const BoxTerms& a = far_terms_[0][d];
    const BoxTerms& b = far_terms_[1][t];
    const double dx = a.x - b.x, dz = a.z - b.z;
    const double d2 = dx * dx + dz * dz;
    const double r = a.radius + b.radius;
    if (d2 <= r * r && !apart_along_centre_line(a.rect, b.rect)) return -1.0 - 1e-9;  // they may overlap
    const bool bev = config_.metric == AffinityMetric::kGiouBev;
    return giou_cost_floor_of_hull(bev ? a.area + b.area : a.volume + b.volume,
                                   disjoint_hull_area_floor(a.rect, b.rect),
                                   bev ? 1.0 : std::max(a.bottom, b.bottom) - std::min(a.top, b.top));
  }

  /// Fills far_terms_ for the frame's detections and tracks.
  void prepare_box_terms(std::span<const Detection> dets) {
    far_terms_[0].resize(dets.size());
    for (std::size_t i = 0; i < dets.size(); ++i) far_terms_[0][i] = BoxTerms::of(dets[i].box, det_rects_[i]);
    far_terms_[1].resize(tracks_.size());
    for (std::size_t i = 0; i < tracks_.size(); ++i) far_terms_[1][i] = BoxTerms::of(tracks_[i].box, trk_rects_[i]);
  }

  /// The largest standard deviation of the x-z block of track t's innovation covariance (slightly
  /// enlarged): a BEV centre offset D gives a Mahalanobis distance of at least D / sigma (the marginal
  /// distance never exceeds the full one), so distance <= tau needs D <= tau sigma.
  double mahalanobis_sigma(std::size_t t) const noexcept {
    const auto s = filters_[t].innovation_covariance(sensor_);
    const double a = s(0, 0), b = s(0, 2), c = s(2, 2);
    const double lambda = 0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b);
    const double sigma = std::sqrt(lambda) * (1.0 + 1e-6);
    return std::isfinite(sigma) ? sigma : std::numeric_limits<double>::infinity();
  }

  /// What the GIoU bound of a pair needs of each box, computed once a frame.
  struct BoxTerms {
    double x = 0.0, z = 0.0, radius = 0.0, area = 0.0, volume = 0.0, short_side = 0.0, top = 0.0, bottom = 0.0;
    BevRect rect;

    /// The terms of box b, whose bev_rect is `rect`.
    static BoxTerms of(const Box3D& b, const BevRect& rect) noexcept {
      return {b.x, b.z, circumradius(b), b.l * b.w, b.l * b.w * b.h, std::min(b.l, b.w), b.y_top(), b.y_bottom(), rect};
    }
  };

  /// The affinity matrix's pairs off the candidates, as costs (-affinity) for GatedAssignmentSolver, with
  /// lower bounds from the BEV distance between a detection (side 0) and a predicted track (side 1):
  ///   GIoU: boxes further apart than their circumradii are disjoint, so the cost is at least
  ///     max(0, 1 - U / C_floor) (see GiouTerms);
  ///   distances: the 3D distance is at least the BEV one;
  ///   Mahalanobis: at least D / sigma (see mahalanobis_sigma).
  /// For a whole side the other side's largest volume (area), smallest short side and largest
  /// circumradius (sigma) stand in. Every bound leaves 1e-9 for rounding.
  class FarAffinities final : public FarCosts {
   public:
    FarAffinities(const Core& core, std::span<const Detection> dets) : core_(core), dets_(dets) {
      const auto& tracks = core.tracks_;
      stats_[0] = side_stats(dets.size(), [&](std::size_t i) -> const Box3D& { return dets[i].box; });
      stats_[1] = side_stats(tracks.size(), [&](std::size_t i) -> const Box3D& { return tracks[i].box; });
      if (core.config_.metric == AffinityMetric::kMahalanobis) {
        for (const double s : core.sigma_) stats_[1].sigma_max = std::max(stats_[1].sigma_max, s);
      }
    }

    [[nodiscard]] double cost(int row, int col) const override {
      const auto d = static_cast<std::size_t>(row);
      return -core_.matrix_entry(d, dets_[d].box, static_cast<std::size_t>(col));
    }

    [[nodiscard]] double pair_bound(int row, int col) const override {
      if (is_giou()) return core_.giou_pair_floor(static_cast<std::size_t>(row), static_cast<std::size_t>(col));
      const Box3D& a = dets_[static_cast<std::size_t>(row)].box;
      const Box3D& b = core_.tracks_[static_cast<std::size_t>(col)].box;
      const double dx = a.x - b.x, dz = a.z - b.z;
      const double d = std::sqrt(dx * dx + dz * dz);
      switch (core_.config_.metric) {
        case AffinityMetric::kMahalanobis:
          return d / core_.sigma_[static_cast<std::size_t>(col)] * (1.0 - kSlack);
        default:
          return d * (1.0 - kSlack);
      }
    }

    [[nodiscard]] double off_entry_bound() const override {
      const double tau = core_.config_.threshold;
      return is_distance(core_.config_.metric) ? tau * (1.0 - kSlack) - kSlack : -tau - kSlack;
    }

    [[nodiscard]] double bound_beyond(int side, int index, double radius) const override {
      const Box3D& q = box(side, index);
      const Stats& other = stats_[1 - side];
      switch (core_.config_.metric) {
        case AffinityMetric::kGiou3d:
        case AffinityMetric::kGiouBev:
          if (radius <= circumradius(q) + other.radius_max) return -1.0 - kSlack;
          return giou_cost_floor(side_terms(q, other), radius);
        case AffinityMetric::kMahalanobis:
          return radius / sigma(side, index) * (1.0 - kSlack);
        default:
          return radius * (1.0 - kSlack);
      }
    }

    [[nodiscard]] double radius_for(int side, int index, double c) const override {
      const Box3D& q = box(side, index);
      const Stats& other = stats_[1 - side];
      constexpr double kInf = std::numeric_limits<double>::infinity();
      switch (core_.config_.metric) {
        case AffinityMetric::kGiou3d:
        case AffinityMetric::kGiouBev: {
          const double disjoint = (circumradius(q) + other.radius_max) * (1.0 + 1e-9);
          if (c <= -kSlack) return disjoint;
          // 1 - U / ((D s + a) h / 2) >= c + slack  <=>  D >= (2 U / ((1 - c - slack) h) - a) / s
          const double room = 1.0 - c - 2.0 * kSlack;
          if (!(room > 0.0)) return kInf;
          const GiouTerms g = side_terms(q, other);
          return std::max(disjoint, (2.0 * g.u / (room * g.h) - g.a) / g.s * (1.0 + 1e-9));
        }
        case AffinityMetric::kMahalanobis:
          return std::max(0.0, c) * sigma(side, index) * (1.0 + 1e-8);
        default:
          return std::max(0.0, c) * (1.0 + 1e-8);
      }
    }

    bool within(int side, int index, double radius, std::vector<int>& out) const override {
      const Box3D& q = box(side, index);
      const Stats& other = stats_[1 - side];
      const double fx = std::max(std::abs(q.x - other.x_min), std::abs(q.x - other.x_max));
      const double fz = std::max(std::abs(q.z - other.z_min), std::abs(q.z - other.z_max));
      if (!(radius < std::sqrt(fx * fx + fz * fz))) {  // every point of the other side
        const std::size_t n = side == 0 ? core_.tracks_.size() : dets_.size();
        for (std::size_t k = 0; k < n; ++k) out.push_back(static_cast<int>(k));
        return true;
      }
      const BevGrid& grid = side == 0 ? core_.grid_ : det_grid();
      grid.for_each_near(q.x, q.z, radius, [&](int k) { out.push_back(k); });
      return false;
    }

   private:
    static constexpr double kSlack = 1e-9;

    [[nodiscard]] bool is_giou() const noexcept {
      return core_.config_.metric == AffinityMetric::kGiou3d || core_.config_.metric == AffinityMetric::kGiouBev;
    }

    struct Stats {
      double volume_max = 0.0, area_max = 0.0, area_min = std::numeric_limits<double>::infinity();
      double short_min = std::numeric_limits<double>::infinity();
      double radius_max = 0.0, sigma_max = 0.0;
      double x_min = 0.0, x_max = 0.0, z_min = 0.0, z_max = 0.0;
    };

    template <typename BoxAt>
    static Stats side_stats(std::size_t n, BoxAt&& at) {
      Stats s;
      if (n == 0) return s;
      s.x_min = s.x_max = at(0).x;
      s.z_min = s.z_max = at(0).z;
      for (std::size_t i = 0; i < n; ++i) {
        const Box3D& b = at(i);
        s.volume_max = std::max(s.volume_max, b.l * b.w * b.h);
        s.area_max = std::max(s.area_max, b.l * b.w);
        s.area_min = std::min(s.area_min, b.l * b.w);
        s.short_min = std::min(s.short_min, std::min(b.l, b.w));
        s.radius_max = std::max(s.radius_max, circumradius(b));
        s.x_min = std::min(s.x_min, b.x);
        s.x_max = std::max(s.x_max, b.x);
        s.z_min = std::min(s.z_min, b.z);
        s.z_max = std::max(s.z_max, b.z);
      }
      return s;
    }

    /// The GiouTerms of box q against any box of the other side (the weakest bound any pair can have).
    [[nodiscard]] GiouTerms side_terms(const Box3D& q, const Stats& other) const noexcept {
      const bool bev = core_.config_.metric == AffinityMetric::kGiouBev;
      return {bev ? q.l * q.w + other.area_max : q.l * q.w * q.h + other.volume_max,
              std::min(q.l, q.w) + other.short_min, q.l * q.w + other.area_min, bev ? 1.0 : q.h};
    }

    [[nodiscard]] const Box3D& box(int side, int index) const noexcept {
      const auto i = static_cast<std::size_t>(index);
      return side == 0 ? dets_[i].box : core_.tracks_[i].box;
    }

    [[nodiscard]] double sigma(int side, int index) const noexcept {
      return side == 0 ? stats_[1].sigma_max : core_.sigma_[static_cast<std::size_t>(index)];
    }

    /// The grid over the detections, built on first use (only a transposed search asks for it).
    const BevGrid& det_grid() const {
      if (!det_grid_built_) {
        auto& xs = core_.det_x_;
        auto& zs = core_.det_z_;
        xs.resize(dets_.size());
        zs.resize(dets_.size());
        for (std::size_t i = 0; i < dets_.size(); ++i) {
          xs[i] = dets_[i].box.x;
          zs[i] = dets_[i].box.z;
        }
        core_.det_grid_.build(xs, zs, core_.grid_.cell_size());
        det_grid_built_ = true;
      }
      return core_.det_grid_;
    }

    const Core& core_;
    std::span<const Detection> dets_;
    std::array<Stats, 2> stats_;
    mutable bool det_grid_built_ = false;
  };

  void match_sparse(std::span<const Detection> dets) {
    const std::size_t nd = dets.size();
    const std::size_t nt = tracks_.size();
    det_to_trk_.assign(nd, kUnassigned);
    trk_matched_.assign(nt, 0);
    if (nd == 0 || nt == 0) return;
    build_candidates(dets);
    const double min_affinity = is_distance(config_.metric) ? -config_.threshold : config_.threshold;
    if (config_.algorithm == MatchAlgorithm::kHungarian) {
      if (needs_far_pairs()) {
        // The dense solver minimises -1 * affinity: the same values, negated exactly.
        cand_cost_.resize(cand_val_.size());
        for (std::size_t k = 0; k < cand_val_.size(); ++k) cand_cost_[k] = -cand_val_[k];
        const FarAffinities far(*this, dets);
        gated_solver_.solve({static_cast<int>(nd), static_cast<int>(nt), cand_begin_, cand_col_, cand_cost_}, far,
                            det_to_trk_);
      } else {
        sparse_solver_.solve({static_cast<int>(nd), static_cast<int>(nt), cand_begin_, cand_col_, cand_val_},
                             /*maximize=*/true, det_to_trk_);
      }
      for (std::size_t d = 0; d < nd; ++d) {
        const int t = det_to_trk_[d];
        if (t < 0) continue;
        // Off the candidates the entry is 0 for IoU; a pair outside a signed metric's gate is scored.
        bool found = false;
        double a = 0.0;
        for (int k = cand_begin_[d]; k < cand_begin_[d + 1]; ++k) {
          if (cand_col_[k] == t) {
            a = cand_val_[k];
            found = true;
          }
        }
        if (!found && !is_iou()) a = matrix_entry(d, dets[d].box, static_cast<std::size_t>(t));
        if (a < min_affinity) {
          det_to_trk_[d] = kRejected;
        } else {
          trk_matched_[t] = 1;
        }
      }
      return;
    }
    greedy_sparse(dets);
  }

  /// greedy_assignment over the full matrix takes pairs best first (ties in row-major order) until the
  /// smaller side is used up. Every pair at or above the threshold comes before every pair below it, so the
  /// matches are the greedy matching of the candidates alone; what follows pairs the left-over detections
  /// with left-over tracks below the threshold (rejected), which only decides which detections are left
  /// out when they outnumber the tracks: then the left-over block is scored and run greedily as well.
  void greedy_sparse(std::span<const Detection> dets) {
    const std::size_t nd = dets.size();
    const std::size_t nt = tracks_.size();
    const std::size_t n = cand_col_.size();
    order_.resize(n);
    cand_row_.resize(n);
    for (std::size_t d = 0; d < nd; ++d) {
      for (int k = cand_begin_[d]; k < cand_begin_[d + 1]; ++k)
        cand_row_[static_cast<std::size_t>(k)] = static_cast<int>(d);
    }
    std::iota(order_.begin(), order_.end(), 0);
    std::sort(order_.begin(), order_.end(), [&](int a, int b) {
      const double va = cand_val_[a], vb = cand_val_[b];
      if (va != vb) return va > vb;
      return cand_row_[a] != cand_row_[b] ? cand_row_[a] < cand_row_[b] : cand_col_[a] < cand_col_[b];
    });
    for (const int k : order_) {
      const auto d = static_cast<std::size_t>(cand_row_[k]);
      const int t = cand_col_[k];
      if (det_to_trk_[d] != kUnassigned || trk_matched_[t]) continue;
      det_to_trk_[d] = t;
      trk_matched_[t] = 1;
    }
    free_dets_.clear();
    free_trks_.clear();
    for (std::size_t d = 0; d < nd; ++d) {
      if (det_to_trk_[d] == kUnassigned) free_dets_.push_back(static_cast<int>(d));
    }
    for (std::size_t t = 0; t < nt; ++t) {
      if (!trk_matched_[t]) free_trks_.push_back(static_cast<int>(t));
    }
    if (free_trks_.empty()) return;
    if (free_dets_.size() <= free_trks_.size()) {
      for (const int d : free_dets_) det_to_trk_[static_cast<std::size_t>(d)] = kRejected;
      return;
    }
    // More left-over detections than tracks: greedy on the left-over block decides which are paired.
    const std::size_t fd = free_dets_.size(), ft = free_trks_.size();
    block_.resize(fd * ft);
    for (std::size_t i = 0; i < fd; ++i) {
      const auto d = static_cast<std::size_t>(free_dets_[i]);
      for (std::size_t j = 0; j < ft; ++j)
        block_[i * ft + j] = matrix_entry(d, dets[d].box, static_cast<std::size_t>(free_trks_[j]));
    }
    block_pick_.resize(fd);
    greedy_assignment({block_.data(), static_cast<int>(fd), static_cast<int>(ft)}, /*maximize=*/true, block_pick_,
                      greedy_scratch_);
    for (std::size_t i = 0; i < fd; ++i) {
      if (block_pick_[i] >= 0) det_to_trk_[static_cast<std::size_t>(free_dets_[i])] = kRejected;
    }
  }

  void update_matched(std::span<const Detection> dets) {
    for (std::size_t d = 0; d < dets.size(); ++d) {
      const int t = det_to_trk_[d];
      if (t < 0) continue;
      Filter& kf = filters_[t];
      BoxMeasurement z = to_measurement(dets[d].box);
      const bool flipped = correct_orientation(kf.x()(3), z(3), config_.orientation_correction, config_.yaw_unwrap);
      if (ctrv_ && flipped) reverse_speed(kf);
      // kf.update(z, sensor_) with the gain looked up by covariance (GainMemo): the same bits. S = HPH^T + R
      // is positive definite (R is), so the gain exists.
      if (const typename Filter::Gain* g = gains_.find(kf.p(), sensor_)) kf.apply(z, sensor_, *g);
      wrap_yaw(kf.x()(3));
      if (config_.detection_velocity && dets[d].velocity) fuse_velocity(kf, velocity_per_step(*dets[d].velocity));
      Track& trk = tracks_[t];
      trk.time_since_update = 0;
      ++trk.hits;
      trk.detection = dets[d];
      trk.score = dets[d].score;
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
    if (config_.detection_velocity && det.velocity) {
      const Eigen::Vector2d v = velocity_per_step(*det.velocity);
      typename Filter::StateCov p0 = model_.p0;
      x0(7) = v.x();
      x0(9) = v.y();
      p0(7, 7) = p0(9, 9) = config_.velocity_variance;
      filters_.emplace_back(x0, p0);
    } else {
      filters_.emplace_back(x0, model_.p0);
    }
    Track trk;
    trk.id = next_id_++;
    trk.detection = det;
    trk.score = det.score;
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
      if (trk.time_since_update > 0 && config_.score_decay > 0.0) trk.score -= config_.score_decay;
      if (!dead(trk) && (trk.hits >= config_.min_hits || warmup) && trk.score >= config_.min_report_score) {
        reported_.push_back(trk);
      }
    }
    // Drop the dead in one ordered pass (erasing each in place moved every later track: quadratic in a
    // dense scene).
    std::size_t kept = 0;
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      if (dead(tracks_[k])) continue;
      if (kept != k) {
        tracks_[kept] = std::move(tracks_[k]);
        filters_[kept] = std::move(filters_[k]);
      }
      ++kept;
    }
    tracks_.resize(kept);
    filters_.resize(kept);
  }

  /// A CTRV track turned by pi keeps moving the same way: its speed along the heading changes sign (and
  /// with it every covariance with the speed).
  static void reverse_speed(Filter& kf) {
    typename Filter::State x = kf.x();
    typename Filter::StateCov p = kf.p();
    x(7) = -x(7);
    p.row(7) = -p.row(7);
    p.col(7) = -p.col(7);
    kf = Filter(x, p);
  }

  /// Dead by age (max_age frames missed in a row) or by score (below min_track_score).
  [[nodiscard]] bool dead(const Track& trk) const noexcept {
    return trk.time_since_update >= config_.max_age || trk.score < config_.min_track_score;
  }

  TrackerConfig config_;
  bool ctrv_ = false;  // config_.motion_model is kConstantTurnRate
  Model model_;
  typename Filter::Transition transition_;               // model_'s F and Q, their structure found once
  typename Filter::Sensor sensor_;                       // model_'s H and R
  typename KalmanFilter<N, 2>::Sensor velocity_sensor_;  // the detector velocity's H and R
  std::optional<typename Filter::Transition> stepped_;   // the transition of a time step other than one
  double stepped_step_ = 0.0;
  std::optional<double> last_timestamp_;
  // The detections a frame works on when some are dropped or deferred (select_detections).
  std::vector<Detection> selected_, low_;
  std::vector<char> keep_;
  std::size_t first_stage_ = 0;
  GainMemo<Filter> gains_;
  std::vector<BevRect> det_rects_, trk_rects_;  // this frame's, for the overlap metrics
  std::vector<BevFootprint> det_shapes_, trk_shapes_;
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
  // Sparse association scratch, reused.
  BevGrid grid_;
  std::vector<double> tx_, tz_, reach_;
  std::vector<int> cand_begin_, cand_col_, cand_row_, order_;
  std::vector<double> cand_val_;
  std::vector<int> free_dets_, free_trks_, block_pick_;
  std::vector<double> block_;
  SparseAssignmentSolver sparse_solver_;
  GatedAssignmentSolver gated_solver_;
  std::vector<double> sigma_, cand_cost_;
  // The detections' grid of a transposed gated search (FarAffinities builds it, hence mutable).
  mutable BevGrid det_grid_;
  mutable std::vector<double> det_x_, det_z_;
  // Non-maximum suppression's grid over the frame's detections and their ranks by score.
  BevGrid nms_grid_;
  std::vector<double> nms_x_, nms_z_;
  std::vector<int> nms_rank_;
  mutable std::array<std::vector<BoxTerms>, 2> far_terms_;  // detections, tracks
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
  // The usual answer first: every tracked frame checks every detection.
  const bool finite = std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.z) && std::isfinite(b.yaw) &&
                      std::isfinite(b.l) && std::isfinite(b.w) && std::isfinite(b.h) && std::isfinite(d.score);
  if (finite && b.l > 0.0 && b.w > 0.0 && b.h > 0.0 && (!d.velocity || d.velocity->allFinite())) return {};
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
