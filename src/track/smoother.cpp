#include "mot3d/track/smoother.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace mot3d {
namespace {

using State = Eigen::Matrix<double, 6, 1>;  // x, y, z, vx, vy, vz
using Cov = Eigen::Matrix<double, 6, 6>;

}  // namespace

std::vector<Eigen::Vector3d> smooth_centres(std::span<const SmootherFrame> frames, const MotionNoise& noise) {
  if (frames.empty()) return {};
  if (!frames.front().measurement) throw std::invalid_argument("smooth_centres: the birth frame needs its detection");
  const std::size_t n = frames.size();
  std::vector<State> filtered(n), predicted(n);
  std::vector<Cov> filtered_cov(n), predicted_cov(n), transition(n);
  const Cov q = (Eigen::Matrix<double, 6, 1>() << Eigen::Vector3d::Constant(noise.process_variance),
                 Eigen::Vector3d::Constant(noise.process_velocity_variance))
                    .finished()
                    .asDiagonal();
  const Eigen::Matrix3d r = Eigen::Matrix3d::Identity() * noise.measurement_variance;

  State x = State::Zero();
  x.head<3>() = *frames.front().measurement;
  Cov p = Cov::Zero();
  p.diagonal() << Eigen::Vector3d::Constant(noise.initial_variance),
      Eigen::Vector3d::Constant(noise.initial_velocity_variance);
  filtered[0] = x;
  filtered_cov[0] = p;
  for (std::size_t k = 1; k < n; ++k) {
    const SmootherFrame& f = frames[k];
    if (!(f.step > 0.0 && std::isfinite(f.step))) {
      throw std::invalid_argument("smooth_centres: a step must be positive and finite");
    }
    // Predict (F with the step, Q scaled by it), then the ego's change of frame: x' = J x + c.
    Cov a = Cov::Identity();
    a.topRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * f.step;
    x = a * x;
    p = a * p * a.transpose() + q * f.step;
    if (f.ego_motion) {
      Cov j = Cov::Zero();
      j.topLeftCorner<3, 3>() = f.ego_motion->rotation;
      j.bottomRightCorner<3, 3>() = f.ego_motion->rotation;
      x = j * x;
      x.head<3>() += f.ego_motion->translation;
      p = j * p * j.transpose();
      a = j * a;
    }
    transition[k] = a;
    predicted[k] = x;
    predicted_cov[k] = p;
    if (f.measurement) {
      const Eigen::Matrix3d s = p.topLeftCorner<3, 3>() + r;
      const Eigen::Matrix<double, 6, 3> gain = p.leftCols<3>() * s.inverse();
      x += gain * (*f.measurement - x.head<3>());
      p = p - gain * p.topRows<3>();
      p = 0.5 * (p + p.transpose());
    }
    filtered[k] = x;
    filtered_cov[k] = p;
  }
  // Backward: x_s(k) = x(k) + C (x_s(k+1) - x_pred(k+1)), C = P(k) A(k+1)^T P_pred(k+1)^-1.
  std::vector<Eigen::Vector3d> out(n);
  State smoothed = filtered[n - 1];
  out[n - 1] = smoothed.head<3>();
  for (std::size_t k = n - 1; k-- > 0;) {
    const Eigen::LDLT<Cov> pred(predicted_cov[k + 1]);
    const Cov c = pred.solve(transition[k + 1] * filtered_cov[k]).transpose();
    smoothed = filtered[k] + c * (smoothed - predicted[k + 1]);
    out[k] = smoothed.head<3>();
  }
  return out;
}

}  // namespace mot3d
