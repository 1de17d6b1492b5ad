#pragma once
/// \file
/// AB3DMOT's constant-velocity box motion model (Weng et al., IROS 2020, Sec. III-B).

#include <Eigen/Core>

#include "mot3d/geometry/box3d.hpp"

namespace mot3d {

/// Noise parameters of the constant-velocity model, as variances in state units (metres, radians, per frame).
/// The defaults are AB3DMOT's: P0 = 10 I with the velocity block 10 * 1000 I, Q = I with the velocity block
/// 0.01 I, R = I.
struct MotionNoise {
  double initial_variance = 10.0;               ///< P0 for x, y, z, yaw, l, w, h
  double initial_velocity_variance = 10000.0;   ///< P0 for the velocities (unobserved at birth)
  double process_variance = 1.0;                ///< Q for x, y, z, yaw, l, w, h
  double process_velocity_variance = 0.01;      ///< Q for the velocities
  double measurement_variance = 1.0;            ///< R for every measured component
  double initial_acceleration_variance = 10.0;  ///< P0 for the accelerations (N = 13, constant acceleration)
  double process_acceleration_variance = 0.01;  ///< Q for the accelerations (N = 13)
};

/// Measurement of a box: (x, y, z, yaw, l, w, h), KITTI camera frame, metres and radians.
using BoxMeasurement = Eigen::Matrix<double, 7, 1>;

/// Constant-velocity model over the box state.
///   N = 10: (x, y, z, yaw, l, w, h, vx, vy, vz)            -- AB3DMOT
///   N = 11: (x, y, z, yaw, l, w, h, vx, vy, vz, vyaw)      -- with angular velocity
///   N = 13: (x, y, z, yaw, l, w, h, vx, vy, vz, ax, ay, az) -- constant acceleration (MCTrack's CA):
///           position += velocity + acceleration / 2, velocity += acceleration
/// One step is one frame: position += velocity (and yaw += vyaw when N = 11). H observes the first 7 states.
template <int N>
struct ConstantVelocityModel {
  static_assert(N == 10 || N == 11 || N == 13, "the box state has 10, 11 or 13 dimensions");
  static constexpr int kStateDim = N;
  static constexpr int kMeasDim = 7;
  using StateCov = Eigen::Matrix<double, N, N>;
  using Observation = Eigen::Matrix<double, 7, N>;
  using MeasurementCov = Eigen::Matrix<double, 7, 7>;

  StateCov f = StateCov::Identity();
  StateCov q = StateCov::Identity();
  StateCov p0 = StateCov::Identity();
  Observation h = Observation::Zero();
  MeasurementCov r = MeasurementCov::Identity();

  explicit ConstantVelocityModel(const MotionNoise& noise = {}) {
    for (int i = 0; i < 3; ++i) f(i, 7 + i) = 1.0;
    if constexpr (N == 11) f(3, 10) = 1.0;
    if constexpr (N == 13) {
      for (int i = 0; i < 3; ++i) {
        f(i, 10 + i) = 0.5;
        f(7 + i, 10 + i) = 1.0;
      }
    }
    h.template leftCols<7>().setIdentity();
    for (int i = 0; i < N; ++i) {
      const bool acceleration = N == 13 && i >= 10;
      const bool velocity = i >= 7 && !acceleration;
      q(i, i) = acceleration ? noise.process_acceleration_variance
                : velocity   ? noise.process_velocity_variance
                             : noise.process_variance;
      p0(i, i) = acceleration ? noise.initial_acceleration_variance
                 : velocity   ? noise.initial_velocity_variance
                              : noise.initial_variance;
    }
    r *= noise.measurement_variance;
  }
};

/// The measurement vector of a box.
[[nodiscard]] inline BoxMeasurement to_measurement(const Box3D& b) noexcept {
  BoxMeasurement z;
  z << b.x, b.y, b.z, b.yaw, b.l, b.w, b.h;
  return z;
}

/// The box held in the first seven entries of a state vector.
template <typename Derived>
[[nodiscard]] Box3D box_from_state(const Eigen::MatrixBase<Derived>& x) noexcept {
  return Box3D{x(0), x(1), x(2), x(3), x(4), x(5), x(6)};
}

}  // namespace mot3d
