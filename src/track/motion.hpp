#pragma once
// The tracker's motion stage: prediction, the ego's change of frame, and the measurement update (internal).

#include <cstddef>
#include <optional>

#include <Eigen/Core>

#include "mot3d/filter/kalman_filter.hpp"
#include "mot3d/filter/motion_model.hpp"
#include "mot3d/geometry/rigid_transform.hpp"
#include "mot3d/track/tracker.hpp"
#include "track_set.hpp"

namespace mot3d::track_detail {

/// What association needs of a track's filter for the Mahalanobis distance: the predicted measurement Hx
/// and the innovation covariance S = H P H^T + R.
struct MeasurementPrediction {
  BoxMeasurement hx;
  Eigen::Matrix<double, 7, 7> s;
};

/// Everything that moves a track's state: the constant-velocity model (TrackerConfig::noise, with a yaw
/// rate when N is 11, with accelerations when N is 13) or a model along the heading (CTRV; CTRA and the
/// kinematic bicycle when N is 11: extended Kalman filters), steps of real time with
/// time_aware, the ego's change of frame, and the update by a matched detection with orientation
/// correction and, with detection_velocity, the detector's velocity. A new motion model is a branch of
/// predict() and its state's layout in TrackSet::sync.
template <int N>
class Motion {
 public:
  using Filter = KalmanFilter<N, 7>;

  explicit Motion(const TrackerConfig& config);

  /// Steps of the motion model from the previous frame to this one: 1, or with time_aware and timestamps
  /// the time between them over frame_period. Throws std::invalid_argument for time running backwards.
  [[nodiscard]] double steps_since_last(const FrameContext& context) const;
  /// Remembers the frame's time for the next frame's steps_since_last (after the frame succeeded).
  void finish_frame(const FrameContext& context) noexcept;

  /// Predicts every track `step` steps ahead; a track whose state stops being finite (which valid input
  /// never causes) is dropped, so no NaN reaches the output.
  void predict(TrackSet<N>& set, double step);
  /// Moves every track into this frame's sensor coordinates (FrameContext::ego_motion).
  void change_frame(TrackSet<N>& set, const RigidTransform& current_from_previous) const;
  /// Moves every track's centre by `m` and nothing else (FrameContext::centre_motion: AB3DMOT 2022).
  void move_centres(TrackSet<N>& set, const AffineTransform& m) const;
  /// Updates track t by its matched detection.
  void correct(TrackSet<N>& set, std::size_t t, const Detection& det);
  /// The filter a track born of `det` starts with.
  [[nodiscard]] Filter start(const Detection& det) const;
  /// Hx and S of track t under the box sensor.
  [[nodiscard]] MeasurementPrediction measurement_prediction(const TrackSet<N>& set, std::size_t t) const;

  void reset() noexcept { last_timestamp_.reset(); }

 private:
  void predict_ctrv(Filter& kf, double s) const;
  void predict_along_heading(Filter& kf, double s) const;
  void reverse_direction(Filter& kf) const;
  const typename Filter::Transition& transition_for(double step);
  void fuse_velocity(Filter& kf, const Eigen::Vector2d& v);
  [[nodiscard]] Eigen::Vector2d velocity_per_step(const Eigen::Vector2d& v) const { return v * frame_period_; }

  MotionModel motion_model_;
  bool along_heading_;  // moves_along_heading(motion_model_)
  bool time_aware_;
  bool detection_velocity_;
  bool orientation_correction_;
  bool yaw_unwrap_;
  double frame_period_;
  double velocity_variance_;
  ConstantVelocityModel<N> model_;
  typename Filter::Transition transition_;               // model_'s F and Q, their structure found once
  typename Filter::Sensor sensor_;                       // model_'s H and R
  typename KalmanFilter<N, 2>::Sensor velocity_sensor_;  // the detector velocity's H and R
  std::optional<typename Filter::Transition> stepped_;   // the transition of a time step other than one
  double stepped_step_ = 0.0;
  std::optional<double> last_timestamp_;
};

extern template class Motion<10>;
extern template class Motion<11>;
extern template class Motion<13>;

}  // namespace mot3d::track_detail
