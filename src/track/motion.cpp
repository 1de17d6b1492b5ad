#include "motion.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <fmt/format.h>
#include <unsupported/Eigen/AutoDiff>

namespace mot3d::track_detail {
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

/// The bicycle's steering angle prior at birth and its random walk per step, rad^2: about +-30 degrees at
/// one sigma, and a few degrees a step (a steering angle is not a velocity: the velocity variances of
/// MotionNoise, 10^4 at birth, would let the first updates wind it round).
constexpr double kSteeringInitialVariance = 0.25;
constexpr double kSteeringProcessVariance = 0.0025;

/// The constant-velocity model's matrices, with the 11-D models along the heading (CTRA, bicycle) taking
/// MotionNoise's acceleration variances for their acceleration and the steering variances above.
template <int N>
ConstantVelocityModel<N> noise_model(const TrackerConfig& config) {
  ConstantVelocityModel<N> m(config.noise);
  if constexpr (N == 11) {
    if (moves_along_heading(config.motion_model)) {
      m.q(10, 10) = config.noise.process_acceleration_variance;
      m.p0(10, 10) = config.noise.initial_acceleration_variance;
    }
    if (config.motion_model == MotionModel::kBicycle) {
      m.q(9, 9) = kSteeringProcessVariance;
      m.p0(9, 9) = kSteeringInitialVariance;
    }
  }
  return m;
}

/// How far a box moving along its heading goes in `s` steps, and how much it turns: CTRA (turn rate
/// `turn`, constant) or the kinematic bicycle (steering angle `turn`; the box's centre midway along a
/// wheelbase of 0.8 of its `length`). The speed is `speed` + `accel` t. Positions are the integral of the
/// velocity, (cos, -sin) of the direction of travel in the x-z plane, by 4-point Gauss-Legendre quadrature:
/// exact for a straight path, and within 1e-9 m of the closed form for a turn of a radian a step. Written
/// once over the scalar type, so that automatic differentiation gives the extended Kalman filter's Jacobian.
template <typename T>
struct PlanarStep {
  T dx, dz, dyaw;
};

inline constexpr double kWheelbaseFraction = 0.8;

template <typename T>
PlanarStep<T> planar_step(
    bool bicycle, const T& yaw, const T& length, const T& speed, const T& turn, const T& accel, double s) {
  using std::cos;
  using std::max;
  using std::sin;
  constexpr std::array<double, 4> kNodes{-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                         0.8611363115940526};
  constexpr std::array<double, 4> kWeights{0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                           0.3478548451374538};
  // The bicycle turns sin(slip) / (wheelbase / 2) radians a metre travelled (a wheelbase of 10 cm at least).
  T slip(0.0), per_metre(0.0);
  if (bicycle) {
    slip = bicycle_slip(turn);
    const T half_wheelbase = 0.5 * kWheelbaseFraction * length;
    per_metre = sin(slip) / (half_wheelbase > T(0.05) ? half_wheelbase : T(0.05));
  }
  const auto heading = [&](double t) -> T {
    return bicycle ? T(yaw + per_metre * (speed * t + 0.5 * accel * t * t)) : T(yaw + turn * t);
  };
  T dx(0.0), dz(0.0);
  for (std::size_t k = 0; k < kNodes.size(); ++k) {
    const double t = 0.5 * s * (1.0 + kNodes[k]);
    const T v = speed + accel * t;
    const T direction = heading(t) + slip;
    dx += kWeights[k] * v * cos(direction);
    dz -= kWeights[k] * v * sin(direction);
  }
  return {T(0.5 * s * dx), T(0.5 * s * dz), T(heading(s) - yaw)};
}

template <int N>
typename KalmanFilter<N, 2>::Observation velocity_observation() {
  typename KalmanFilter<N, 2>::Observation h = KalmanFilter<N, 2>::Observation::Zero();
  h(0, 7) = 1.0;  // vx
  h(1, 9) = 1.0;  // vz: the ground plane is x-z
  return h;
}

}  // namespace

template <int N>
Motion<N>::Motion(const TrackerConfig& config)
    : motion_model_(config.motion_model),
      along_heading_(moves_along_heading(config.motion_model)),
      time_aware_(config.time_aware),
      detection_velocity_(config.detection_velocity),
      orientation_correction_(config.orientation_correction),
      yaw_unwrap_(config.yaw_unwrap),
      frame_period_(config.frame_period),
      velocity_variance_(config.velocity_variance),
      model_(noise_model<N>(config)),
      transition_(model_.f, model_.q),
      sensor_(model_.h, model_.r),
      velocity_sensor_(velocity_observation<N>(), Eigen::Matrix2d::Identity() * config.velocity_variance) {}

template <int N>
double Motion<N>::steps_since_last(const FrameContext& context) const {
  if (!time_aware_ || !context.timestamp || !last_timestamp_) return 1.0;
  const double dt = *context.timestamp - *last_timestamp_;
  if (!(dt > 0.0)) {
    throw std::invalid_argument(
        fmt::format("timestamp {} is not after the previous frame's, {}", *context.timestamp, *last_timestamp_));
  }
  return dt / frame_period_;
}

template <int N>
void Motion<N>::finish_frame(const FrameContext& context) noexcept {
  if (context.timestamp) last_timestamp_ = *context.timestamp;
}

/// The transition over `step` steps: position += step * velocity, Q scaled by step (the model's noise is
/// a random walk per step). One step is the model's own transition, untouched.
template <int N>
const typename Motion<N>::Filter::Transition& Motion<N>::transition_for(double step) {
  if (step == 1.0) return transition_;
  if (!stepped_ || stepped_step_ != step) {
    typename Filter::StateCov f = model_.f;
    for (int i = 0; i < 3; ++i) f(i, 7 + i) = step;
    if constexpr (N == 11) f(3, 10) = step;
    if constexpr (N == 13) {
      for (int i = 0; i < 3; ++i) {
        f(i, 10 + i) = 0.5 * step * step;
        f(7 + i, 10 + i) = step;
      }
    }
    stepped_.emplace(f, model_.q * step);
    stepped_step_ = step;
  }
  return *stepped_;
}

/// The CTRV prediction of filter `kf` over `s` steps: the box moves along the arc of its heading at its
/// speed and yaw rate, and P <- F P F^T + s Q with F the motion's Jacobian (an extended Kalman filter).
template <int N>
void Motion<N>::predict_ctrv(Filter& kf, double s) const {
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

/// The CTRA or bicycle prediction of filter `kf` over `s` steps (N = 11): planar_step moves the box, the
/// speed grows by the acceleration, and P <- F P F^T + s Q with F the step's Jacobian, from forward-mode
/// automatic differentiation over the five entries the step depends on (fixed-size: no allocation).
template <int N>
void Motion<N>::predict_along_heading(Filter& kf, double s) const {
  if constexpr (N == 11) {
    using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, 5, 1>>;
    constexpr std::array<int, 5> kInputs{3, 4, 7, 9, 10};  // yaw, length, speed, turn rate or steering, acceleration
    typename Filter::State x = kf.x();
    // A steering angle matters modulo pi (the same line of the wheel): kept in [-pi/2, pi/2).
    if (motion_model_ == MotionModel::kBicycle) x(9) -= kPi * std::floor(x(9) / kPi + 0.5);
    std::array<Ad, 5> in;
    for (int i = 0; i < 5; ++i) in[static_cast<std::size_t>(i)] = Ad(x(kInputs[static_cast<std::size_t>(i)]), 5, i);
    const PlanarStep<Ad> d = planar_step(motion_model_ == MotionModel::kBicycle, in[0], in[1], in[2], in[3], in[4], s);
    typename Filter::StateCov f = Filter::StateCov::Identity();
    for (std::size_t i = 0; i < kInputs.size(); ++i) {
      const int k = kInputs[i];
      f(0, k) += d.dx.derivatives()(static_cast<int>(i));
      f(2, k) += d.dz.derivatives()(static_cast<int>(i));
      f(3, k) += d.dyaw.derivatives()(static_cast<int>(i));
    }
    f(1, 8) = s;
    f(7, 10) = s;
    x(0) += d.dx.value();
    x(2) += d.dz.value();
    x(3) += d.dyaw.value();
    x(1) += x(8) * s;
    x(7) += x(10) * s;
    kf = Filter(x, f * kf.p() * f.transpose() + model_.q * s);
  } else {
    predict_ctrv(kf, s);  // unreachable: Tracker gives CTRA and the bicycle the 11-D state
  }
}

/// A track along its heading turned by pi keeps moving the same way: its speed and acceleration along the
/// heading change sign, and so does the bicycle's steering (the same turn seen from the other end), with
/// every covariance of those entries. CTRV's and CTRA's turn rate is the body's and stays.
template <int N>
void Motion<N>::reverse_direction(Filter& kf) const {
  Eigen::Matrix<double, N, 1> sign = Eigen::Matrix<double, N, 1>::Ones();
  sign(7) = -1.0;
  if constexpr (N == 11) {
    if (motion_model_ != MotionModel::kConstantTurnRate) sign(10) = -1.0;
    if (motion_model_ == MotionModel::kBicycle) sign(9) = -1.0;
  }
  const typename Filter::State x = sign.cwiseProduct(kf.x());
  const typename Filter::StateCov p = sign.asDiagonal() * kf.p() * sign.asDiagonal();
  kf = Filter(x, p);
}

template <int N>
void Motion<N>::predict(TrackSet<N>& set, double step) {
  constexpr int kNone = TrackSet<N>::kNone;
  const typename Filter::Transition& transition = transition_for(step);
  for (std::size_t t = 0; t < set.size();) {
    int& node = set.nodes[t];
    if (node != kNone && step == 1.0) {
      // A shared covariance (a linear model's) steps to its node's successor under transition_: the bits
      // that kf.predict(transition) would compute.
      const int next = set.covariances.predicted(node, transition);
      if (next != kNone) {
        Filter::predict_state(transition, set.filters[t].x());
        node = next;
      } else {
        set.own(t).predict(transition);
      }
    } else {
      Filter& kf = set.own(t);
      if (motion_model_ == MotionModel::kConstantTurnRate) {
        predict_ctrv(kf, step);
      } else if (along_heading_) {
        predict_along_heading(kf, step);
      } else {
        kf.predict(transition);
      }
    }
    typename Filter::State& x = set.filters[t].x();
    wrap_yaw(x(3));
    if (!x.allFinite()) {
      set.erase(t);
      continue;
    }
    set.sync(t);
    ++t;
  }
}

namespace {

/// True when J P J^T = P for every rotation r in J (see rotate_blocks): each 3x3 block of P between two
/// turned blocks is a multiple of the identity (R s I R^T = s I), and no turned entry is correlated with one
/// that stays. A filter with the same noise on the three axes keeps its covariance so (AB3DMOT's P0, Q and
/// R: each axis's position and velocity evolve alike and apart), and then the product's rounding would
/// only scatter noise of 1e-17 over the zeros, breaking the position-velocity pattern that
/// structured_gain() and the shared covariances serve: the exact value is P itself.
template <int N>
bool turns_into_itself(const Eigen::Matrix<double, N, N>& p, const std::array<int, 3>& blocks) noexcept {
  std::array<bool, N> turned{};
  for (const int b : blocks) {
    if (b >= 0) turned[b] = turned[b + 1] = turned[b + 2] = true;
  }
  for (const int b : blocks) {
    if (b < 0) continue;
    for (int j = 0; j < N; ++j) {
      if (turned[j]) continue;
      for (int i = 0; i < 3; ++i) {
        if (p(b + i, j) != 0.0 || p(j, b + i) != 0.0) return false;
      }
    }
    for (const int c : blocks) {
      if (c < 0) continue;
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) {
          if (i == k ? p(b + i, c + k) != p(b, c) : p(b + i, c + k) != 0.0) return false;
        }
      }
    }
  }
  return true;
}

/// J P J^T for a J that is the identity but for `r` on the diagonal 3x3 blocks at `blocks` (-1: none): the
/// terms of the dense product that are not exact zeros, added in the dense product's order (k ascending),
/// so the same bits at a tenth of the work. For a P that does not turn into itself (the caller keeps one
/// that does as it is).
template <int N>
Eigen::Matrix<double, N, N> rotate_blocks(const Eigen::Matrix<double, N, N>& p,
                                          const Eigen::Matrix3d& r,
                                          const std::array<int, 3>& blocks) {
  Eigen::Matrix<double, N, N> a = p;  // J P: the rows of each block rotated
  for (const int b : blocks) {
    if (b < 0) continue;
    for (int j = 0; j < N; ++j) {
      for (int i = 0; i < 3; ++i) {
        a(b + i, j) = r(i, 0) * p(b, j) + r(i, 1) * p(b + 1, j) + r(i, 2) * p(b + 2, j);
      }
    }
  }
  Eigen::Matrix<double, N, N> out = a;  // (J P) J^T: the columns of each block rotated
  for (const int b : blocks) {
    if (b < 0) continue;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j < 3; ++j) {
        out(i, b + j) = a(i, b) * r(j, 0) + a(i, b + 1) * r(j, 1) + a(i, b + 2) * r(j, 2);
      }
    }
  }
  return out;
}

}  // namespace

/// x' = J x with the rotation acting on the centre and the velocity (the track's velocity is over the
/// ground, which the ego's motion does not change, expressed in the new axes), the heading turned by
/// rotate_yaw and the centre translated; P' = J P J^T.
template <int N>
void Motion<N>::change_frame(TrackSet<N>& set, const RigidTransform& m) const {
  // No motion: nothing to do (and a heading through rotate_yaw's atan2 could come back a bit apart).
  if (m.rotation == Eigen::Matrix3d::Identity() && m.translation.isZero(0.0)) return;
  // J is the identity but for the rotation on the diagonal blocks of the centre and the velocity (the
  // speed, climb, turn rate or steering and acceleration of a model along the heading are the box's own).
  std::array<int, 3> blocks{0, -1, -1};
  if (!along_heading_) blocks[1] = 7;
  if constexpr (N == 13) blocks[2] = 10;
  for (std::size_t t = 0; t < set.size(); ++t) {
    typename Filter::State& x = set.filters[t].x();
    x.template head<3>() = m.apply(x.template head<3>());
    x(3) = rotate_yaw(m.rotation, x(3));
    wrap_yaw(x(3));
    if (!along_heading_) x.template segment<3>(7) = m.rotation * x.template segment<3>(7);
    if constexpr (N == 13) x.template segment<3>(10) = m.rotation * x.template segment<3>(10);
    // A covariance that turns into itself stays as it is, on its node if it has one.
    if (!turns_into_itself(set.covariance(t), blocks)) {
      Filter& kf = set.own(t);
      kf = Filter(kf.x(), rotate_blocks(kf.p(), m.rotation, blocks));
    }
    set.sync(t);
  }
}

/// The centre alone, as AB3DMOT 2022's ego_motion_compensation writes kf.x[:3]: the heading, the velocity
/// and the covariance stay in the previous frame's axes.
template <int N>
void Motion<N>::move_centres(TrackSet<N>& set, const AffineTransform& m) const {
  for (std::size_t t = 0; t < set.size(); ++t) {
    auto& x = set.filters[t].x();
    x.template head<3>() = m.apply(x.template head<3>());
    set.sync(t);
  }
}

/// Fuses a detector velocity (metres per step) into filter `kf`: a second, independent measurement after
/// the box's, so the joint update it equals needs no 9-D sensor.
template <int N>
void Motion<N>::fuse_velocity(Filter& kf, const Eigen::Vector2d& v) {
  KalmanFilter<N, 2> vf(kf.x(), kf.p());
  if (vf.update(v, velocity_sensor_)) kf = Filter(vf.x(), vf.p());
}

template <int N>
void Motion<N>::correct(TrackSet<N>& set, std::size_t t, const Detection& det) {
  constexpr int kNone = TrackSet<N>::kNone;
  BoxMeasurement z = to_measurement(det.box);
  const bool flipped = correct_orientation(set.filters[t].x()(3), z(3), orientation_correction_, yaw_unwrap_);
  if (along_heading_ && flipped) reverse_direction(set.own(t));
  // A linear model's covariance joins the store's node of its bits, if it is not on one (a time step other
  // than one, a change of frame that turned it, a detector velocity fused, or a full store).
  int& node = set.nodes[t];
  if (node == kNone && set.shares_covariances()) node = set.covariances.intern(set.filters[t].p());
  if (node != kNone) {
    // kf.update(z, sensor_) by the node's gain and successor: the same bits. S = HPH^T + R is positive
    // definite (R is), so the gain exists.
    const typename TrackSet<N>::Store::Update u = set.covariances.updated(node, sensor_);
    if (u.gain != nullptr) {
      if (u.next != kNone) {
        if (Filter::corrected_state(set.filters[t].x(), z, sensor_, *u.gain)) node = u.next;
      } else {
        set.own(t).update(z, sensor_);  // the covariance after is not held: computed here
      }
    }
  } else {
    set.filters[t].update(z, sensor_);
  }
  wrap_yaw(set.filters[t].x()(3));
  if (detection_velocity_ && det.velocity) fuse_velocity(set.own(t), velocity_per_step(*det.velocity));
  set.sync(t);
}

template <int N>
typename Motion<N>::Filter Motion<N>::start(const Detection& det) const {
  typename Filter::State x0 = Filter::State::Zero();
  x0.template head<7>() = to_measurement(det.box);  // AB3DMOT starts at the detection as given
  x0(3) = birth_yaw(x0(3));
  if (detection_velocity_ && det.velocity) {
    const Eigen::Vector2d v = velocity_per_step(*det.velocity);
    typename Filter::StateCov p0 = model_.p0;
    x0(7) = v.x();
    x0(9) = v.y();
    p0(7, 7) = p0(9, 9) = velocity_variance_;
    return Filter(x0, p0);
  }
  return Filter(x0, model_.p0);
}

template <int N>
MeasurementPrediction Motion<N>::measurement_prediction(const TrackSet<N>& set, std::size_t t) const {
  return {model_.h * set.filters[t].x(), Filter::innovation_covariance(set.covariance(t), sensor_)};
}

template class Motion<10>;
template class Motion<11>;
template class Motion<13>;

}  // namespace mot3d::track_detail
