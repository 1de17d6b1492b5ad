#pragma once
/// \file
/// A linear Kalman filter on fixed-size Eigen matrices.

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace mot3d {

/// Linear Kalman filter with an N-dimensional state and M-dimensional measurements.
///
/// Predict:  x <- F x,                 P <- F P F^T + Q
/// Update:   y = z - H x,  S = H P H^T + R,  K = P H^T S^-1,
///           x <- x + K y, P <- (I - K H) P (I - K H)^T + K R K^T      (Joseph form, keeps P symmetric PSD)
/// S is factorised once per update with LDLT; nothing allocates. Invariant: P is symmetric positive
/// semi-definite and x, P are finite as long as the inputs are (update() refuses a non-finite or singular
/// innovation and leaves the filter unchanged).
template <int N, int M>
class KalmanFilter {
 public:
  using State = Eigen::Matrix<double, N, 1>;
  using StateCov = Eigen::Matrix<double, N, N>;
  using Measurement = Eigen::Matrix<double, M, 1>;
  using MeasurementCov = Eigen::Matrix<double, M, M>;
  using Observation = Eigen::Matrix<double, M, N>;

  KalmanFilter() = default;
  KalmanFilter(const State& x0, const StateCov& p0) : x_(x0), p_(p0) {}

  /// Advances the state by the transition F with process noise Q.
  void predict(const StateCov& f, const StateCov& q) noexcept {
    x_ = f * x_;
    p_ = f * p_ * f.transpose() + q;
  }

  /// Innovation covariance S = H P H^T + R of the current state.
  [[nodiscard]] MeasurementCov innovation_covariance(const Observation& h, const MeasurementCov& r) const noexcept {
    return h * p_ * h.transpose() + r;
  }

  /// Fuses measurement z (model H, noise R). Returns false, leaving the filter unchanged, when the
  /// innovation covariance is not positive definite or the result would not be finite.
  bool update(const Measurement& z, const Observation& h, const MeasurementCov& r) noexcept {
    const Measurement y = z - h * x_;
    const MeasurementCov s = innovation_covariance(h, r);
    const Eigen::LDLT<MeasurementCov> ldlt(s);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
    const Eigen::Matrix<double, N, M> pht = p_ * h.transpose();
    // K = P H^T S^-1  <=>  S K^T = H P^T = (P H^T)^T  (S and P symmetric)
    const Eigen::Matrix<double, N, M> k = ldlt.solve(pht.transpose()).transpose();
    const State x_new = x_ + k * y;
    const StateCov i_kh = StateCov::Identity() - k * h;
    const StateCov p_new = i_kh * p_ * i_kh.transpose() + k * r * k.transpose();
    if (!x_new.allFinite() || !p_new.allFinite()) return false;
    x_ = x_new;
    p_ = p_new;
    return true;
  }

  /// Squared Mahalanobis distance of measurement z from the predicted measurement H x under S = HPH^T+R.
  /// `residual` lets the caller adjust the raw residual z - Hx (e.g. wrap an angle) before it is used.
  template <typename ResidualFn>
  [[nodiscard]] double mahalanobis_squared(const Measurement& z,
                                           const Observation& h,
                                           const MeasurementCov& r,
                                           ResidualFn&& residual) const noexcept {
    Measurement y = z - h * x_;
    residual(y);
    const Eigen::LDLT<MeasurementCov> ldlt(innovation_covariance(h, r));
    return y.dot(ldlt.solve(y));
  }

  [[nodiscard]] const State& x() const noexcept { return x_; }
  [[nodiscard]] State& x() noexcept { return x_; }
  [[nodiscard]] const StateCov& p() const noexcept { return p_; }

 private:
  State x_ = State::Zero();
  StateCov p_ = StateCov::Identity();
};

}  // namespace mot3d
