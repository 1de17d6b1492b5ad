#pragma once
// The live tracks and their Kalman filters, side by side: what the tracker's stages share (internal).

#include <cmath>
#include <cstddef>
#include <vector>

#include "covariance_store.hpp"
#include "mot3d/filter/kalman_filter.hpp"
#include "mot3d/filter/motion_model.hpp"
#include "mot3d/track/tracker.hpp"
#include "mot3d/track/tracker_config.hpp"
#include "size_window.hpp"

namespace mot3d::track_detail {

/// The kinematic bicycle's slip angle at the box's centre, midway along the wheelbase: the angle between
/// its heading and its direction of travel, atan(tan(steering) / 2) for a steering angle in [-pi/2, pi/2)
/// (written with atan2, which automatic differentiation has).
template <typename T>
[[nodiscard]] T bicycle_slip(const T& steering) {
  using std::atan2;
  using std::cos;
  using std::sin;
  return atan2(sin(steering), T(2.0 * cos(steering)));
}

/// tracks[i] is reported from filters[i]; both stay oldest first. The state holds the box (x, y, z, yaw, l,
/// w, h) and then either the constant-velocity model's velocity (vx, vy, vz and, with N = 11, the yaw rate)
/// or, for the models along the heading (moves_along_heading), the speed along the heading, the climb, the
/// turn rate (ctrv, ctra) or steering angle (bicycle) and, with N = 11, the acceleration along the heading.
///
/// Invariant: track i's covariance is covariances.p(nodes[i]) when nodes[i] is a node, and filters[i].p()
/// only when nodes[i] is kNone (a node's track leaves its filter's P stale: read it through covariance(),
/// change it through own()). Under the linear models (shares_covariances) tracks start on a node.
template <int N>
struct TrackSet {
  using Filter = KalmanFilter<N, 7>;
  using Store = CovarianceStore<Filter>;
  static constexpr int kNone = Store::kNone;

  std::vector<Track> tracks;
  std::vector<Filter> filters;
  std::vector<int> nodes;  ///< each track's covariance in `covariances`, or kNone
  Store covariances;
  /// With TrackerConfig::size_window or heading_window > 1, each track's recent boxes (else empty).
  std::vector<SizeWindow> sizes;
  MotionModel motion_model = MotionModel::kConstantVelocity;
  int size_window = 1;
  int heading_window = 1;
  [[nodiscard]] bool smoothing() const noexcept { return size_window > 1 || heading_window > 1; }
  /// Whether a covariance's evolution is the same for every track: a linear motion model (the extended
  /// filters' Jacobians depend on the state).
  [[nodiscard]] bool shares_covariances() const noexcept { return !moves_along_heading(motion_model); }

  [[nodiscard]] std::size_t size() const noexcept { return tracks.size(); }

  [[nodiscard]] const typename Filter::StateCov& covariance(std::size_t t) const noexcept {
    return nodes[t] == kNone ? filters[t].p() : covariances.p(nodes[t]);
  }
  /// Track t's filter with its own covariance, for a change other than the shared steps.
  Filter& own(std::size_t t) {
    if (nodes[t] != kNone) {
      filters[t] = Filter(filters[t].x(), covariances.p(nodes[t]));
      nodes[t] = kNone;
    }
    return filters[t];
  }

  /// Writes track t's box and velocity from its filter's state.
  void sync(std::size_t t) noexcept {
    const typename Filter::State& x = filters[t].x();
    tracks[t].box = box_from_state(x);
    if (moves_along_heading(motion_model)) {
      // the speed along the direction of travel (cos, -sin of the heading, or of heading + slip for the
      // bicycle) in the x-z plane, and the vertical velocity
      const double direction = motion_model == MotionModel::kBicycle ? x(3) + bicycle_slip(x(9)) : x(3);
      tracks[t].velocity = Eigen::Vector3d(x(7) * std::cos(direction), x(8), -x(7) * std::sin(direction));
    } else {
      tracks[t].velocity = x.template segment<3>(7);
    }
  }

  void add(const Track& track, const Filter& filter) {
    filters.push_back(filter);
    nodes.push_back(shares_covariances() ? covariances.intern(filter.p()) : kNone);
    tracks.push_back(track);
    if (smoothing()) {
      sizes.emplace_back();
      sizes.back().push(track.detection.box);
    }
    sync(tracks.size() - 1);
  }

  /// Track t was matched to a detection with this box.
  void matched(std::size_t t, const Box3D& box) noexcept {
    if (smoothing()) sizes[t].push(box);
  }

  /// Each track's reported size and heading from its windows, until the next sync.
  void smooth_sizes() noexcept {
    for (std::size_t t = 0; t < sizes.size(); ++t) sizes[t].apply(tracks[t].box, size_window, heading_window);
  }

  void erase(std::size_t t) {
    tracks.erase(tracks.begin() + static_cast<std::ptrdiff_t>(t));
    filters.erase(filters.begin() + static_cast<std::ptrdiff_t>(t));
    nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(t));
    if (!sizes.empty()) sizes.erase(sizes.begin() + static_cast<std::ptrdiff_t>(t));
  }

  /// Drops the tracks for which dead(track) holds, in one ordered pass (erasing each in place moved every
  /// later track: quadratic in a dense scene).
  template <typename Dead>
  void remove_if(Dead&& dead) {
    std::size_t kept = 0;
    for (std::size_t k = 0; k < tracks.size(); ++k) {
      if (dead(tracks[k])) continue;
      if (kept != k) {
        tracks[kept] = std::move(tracks[k]);
        filters[kept] = std::move(filters[k]);
        nodes[kept] = nodes[k];
        if (!sizes.empty()) sizes[kept] = sizes[k];
      }
      ++kept;
    }
    tracks.resize(kept);
    filters.resize(kept);
    nodes.resize(kept);
    if (!sizes.empty()) sizes.resize(kept);
  }

  /// Forgets every track. The shared covariances stay: they depend on the configuration alone, and a
  /// tracker reset for the next sequence meets the young tracks' covariances again.
  void clear() noexcept {
    tracks.clear();
    filters.clear();
    nodes.clear();
    sizes.clear();
  }
};

}  // namespace mot3d::track_detail
