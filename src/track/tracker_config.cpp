#include "mot3d/track/tracker_config.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

namespace mot3d {
namespace {

constexpr std::array<std::pair<AffinityMetric, std::string_view>, 8> kMetricNames{{
    {AffinityMetric::kIou3d, "iou_3d"},
    {AffinityMetric::kGiou3d, "giou_3d"},
    {AffinityMetric::kIouBev, "iou_bev"},
    {AffinityMetric::kGiouBev, "giou_bev"},
    {AffinityMetric::kDist3d, "dist_3d"},
    {AffinityMetric::kDistBev, "dist_bev"},
    {AffinityMetric::kMahalanobis, "mahalanobis"},
    {AffinityMetric::kRoGdiouBev, "ro_gdiou_bev"},
}};

[[noreturn]] void invalid(const std::string& what) { throw std::invalid_argument(what); }

void check_variance(double v, std::string_view name) {
  if (!std::isfinite(v) || v <= 0.0) invalid(fmt::format("noise.{} must be a positive number, got {}", name, v));
}

}  // namespace

std::string_view to_string(AffinityMetric m) noexcept {
  for (const auto& [metric, name] : kMetricNames) {
    if (metric == m) return name;
  }
  return "unknown";
}

std::string_view to_string(MatchAlgorithm a) noexcept {
  return a == MatchAlgorithm::kHungarian ? "hungarian" : "greedy";
}

std::optional<AffinityMetric> parse_affinity_metric(std::string_view s) noexcept {
  for (const auto& [metric, name] : kMetricNames) {
    if (name == s) return metric;
  }
  return std::nullopt;
}

std::optional<MatchAlgorithm> parse_match_algorithm(std::string_view s) noexcept {
  if (s == "hungarian") return MatchAlgorithm::kHungarian;
  if (s == "greedy") return MatchAlgorithm::kGreedy;
  return std::nullopt;
}

std::string_view to_string(Association a) noexcept { return a == Association::kSparse ? "sparse" : "dense"; }

std::optional<Association> parse_association(std::string_view s) noexcept {
  if (s == "sparse") return Association::kSparse;
  if (s == "dense") return Association::kDense;
  return std::nullopt;
}

std::string_view to_string(MotionModel m) noexcept {
  switch (m) {
    case MotionModel::kConstantVelocity:
      return "cv";
    case MotionModel::kConstantTurnRate:
      return "ctrv";
    case MotionModel::kConstantAcceleration:
      return "ca";
    case MotionModel::kConstantTurnRateAcceleration:
      return "ctra";
    case MotionModel::kBicycle:
      return "bicycle";
  }
  return "cv";
}

std::optional<MotionModel> parse_motion_model(std::string_view s) noexcept {
  if (s == "cv") return MotionModel::kConstantVelocity;
  if (s == "ctrv") return MotionModel::kConstantTurnRate;
  if (s == "ca") return MotionModel::kConstantAcceleration;
  if (s == "ctra") return MotionModel::kConstantTurnRateAcceleration;
  if (s == "bicycle") return MotionModel::kBicycle;
  return std::nullopt;
}

void validate(const TrackerConfig& c) {
  const double t = c.threshold;
  if (!std::isfinite(t)) invalid(fmt::format("threshold must be finite, got {}", t));
  switch (c.metric) {
    case AffinityMetric::kIou3d:
    case AffinityMetric::kIouBev:
      if (t <= 0.0 || t > 1.0)
        invalid(fmt::format("threshold for {} must be in (0, 1], got {}", to_string(c.metric), t));
      break;
    case AffinityMetric::kGiou3d:
    case AffinityMetric::kGiouBev:
      if (t <= -1.0 || t > 1.0) {
        invalid(fmt::format("threshold for {} must be in (-1, 1], got {}", to_string(c.metric), t));
      }
      break;
    case AffinityMetric::kDist3d:
    case AffinityMetric::kDistBev:
    case AffinityMetric::kMahalanobis:
      if (t <= 0.0)
        invalid(fmt::format("threshold for {} must be a positive distance, got {}", to_string(c.metric), t));
      break;
    case AffinityMetric::kRoGdiouBev: {
      for (const auto& [w, name] : {std::pair{c.ro_gdiou_area_weight, "ro_gdiou_area_weight"},
                                    {c.ro_gdiou_centre_weight, "ro_gdiou_centre_weight"}}) {
        if (!(w >= 0.0 && std::isfinite(w))) invalid(fmt::format("{} must be finite and >= 0, got {}", name, w));
      }
      const double floor = -(c.ro_gdiou_area_weight + c.ro_gdiou_centre_weight);
      if (t <= floor || t > 1.0)
        invalid(
            fmt::format("threshold for ro_gdiou_bev must be in ({}, 1] (minus the weights' sum), got {}", floor, t));
      break;
    }
  }
  if (c.min_hits < 1) invalid(fmt::format("min_hits must be at least 1, got {}", c.min_hits));
  if (c.max_age < 1) invalid(fmt::format("max_age must be at least 1, got {}", c.max_age));
  check_variance(c.noise.initial_variance, "initial_variance");
  check_variance(c.noise.initial_velocity_variance, "initial_velocity_variance");
  check_variance(c.noise.process_variance, "process_variance");
  check_variance(c.noise.process_velocity_variance, "process_velocity_variance");
  check_variance(c.noise.measurement_variance, "measurement_variance");
  // A step shorter than a microsecond turns a detector's velocity (m/s) into metres per step of 1e-300 and
  // a frame's time into 1e300 steps: no sensor runs that fast, and such a value is a mistake.
  if (!std::isfinite(c.frame_period) || !(c.frame_period >= kMinFramePeriod && c.frame_period <= kMaxFramePeriod)) {
    invalid(fmt::format("frame_period must be in [{}, {}] seconds, got {}", kMinFramePeriod, kMaxFramePeriod,
                        c.frame_period));
  }
  if (!std::isfinite(c.velocity_variance) || c.velocity_variance <= 0.0)
    invalid(fmt::format("velocity_variance must be a positive number, got {}", c.velocity_variance));
  for (const auto& [name, v] : {std::pair{"score_floor", c.score_floor},
                                {"two_stage_score", c.two_stage_score},
                                {"min_report_score", c.min_report_score},
                                {"min_track_score", c.min_track_score}}) {
    if (std::isnan(v)) invalid(fmt::format("{} must be a number or -inf, got nan", name));
  }
  if (!(c.nms_threshold > 0.0 && c.nms_threshold <= 1.0))
    invalid(fmt::format("nms_threshold must be in (0, 1] (1: no suppression), got {}", c.nms_threshold));
  if (!(c.nms_scale > 0.0 && std::isfinite(c.nms_scale)))
    invalid(fmt::format("nms_scale must be positive and finite, got {}", c.nms_scale));
  if (!(c.back_predict >= 0.0 && c.back_predict <= 1.0))
    invalid(fmt::format("back_predict must be in [0, 1], got {}", c.back_predict));
  if (c.back_predict > 0.0 && c.metric == AffinityMetric::kMahalanobis)
    invalid("back_predict cannot be combined with metric mahalanobis (its innovation is the predicted track's)");
  if (c.offline_smoothing && (c.motion_model != MotionModel::kConstantVelocity || c.detection_velocity))
    invalid(
        "offline_smoothing smooths the constant-velocity model's centres: not with motion_model ctrv, ca, ctra, "
        "bicycle or detection_velocity");
  if (c.size_window < 1 || c.size_window > kMaxSizeWindow)
    invalid(fmt::format("size_window must be in 1..{}, got {}", kMaxSizeWindow, c.size_window));
  if (c.heading_window < 1 || c.heading_window > kMaxSizeWindow)
    invalid(fmt::format("heading_window must be in 1..{}, got {}", kMaxSizeWindow, c.heading_window));
  if (c.motion_model == MotionModel::kConstantAcceleration && c.angular_velocity)
    invalid("motion_model ca cannot be combined with angular_velocity");
  check_variance(c.noise.initial_acceleration_variance, "initial_acceleration_variance");
  check_variance(c.noise.process_acceleration_variance, "process_acceleration_variance");
  if (moves_along_heading(c.motion_model) && (c.angular_velocity || c.detection_velocity)) {
    invalid(fmt::format("motion_model {} cannot be combined with angular_velocity or detection_velocity",
                        to_string(c.motion_model)));
  }
  if (!std::isfinite(c.score_decay) || c.score_decay < 0.0)
    invalid(fmt::format("score_decay must be a non-negative number, got {}", c.score_decay));
}

}  // namespace mot3d
