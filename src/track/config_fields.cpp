#include "mot3d/track/config_fields.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <variant>

#include <fmt/format.h>

namespace mot3d {
namespace {

using FieldRef = std::variant<double*, int*, bool*, AffinityMetric*, MatchAlgorithm*, Association*, MotionModel*>;

struct Entry {
  ConfigField field;
  FieldRef (*ref)(TrackerConfig&);
};

#define MOT3D_FIELD(name, member, type, help)                                             \
  Entry {                                                                                 \
    ConfigField{name, type, help}, [](TrackerConfig& c) -> FieldRef { return &c.member; } \
  }

constexpr std::string_view kNumber = "a number";
constexpr std::string_view kInteger = "an integer";
constexpr std::string_view kBool = "true or false";

const std::array<Entry, 35> kFields{{
    MOT3D_FIELD("metric", metric, "a metric name", "affinity of a detection and a track"),
    MOT3D_FIELD("threshold", threshold, kNumber, "minimum similarity or maximum distance of a match"),
    MOT3D_FIELD("algorithm", algorithm, "hungarian or greedy", "how pairs are chosen"),
    MOT3D_FIELD("min_hits", min_hits, kInteger, "matches before a track is reported"),
    MOT3D_FIELD("max_age", max_age, kInteger, "missed frames in a row before a track dies"),
    MOT3D_FIELD("orientation_correction", orientation_correction, kBool, "flip a track seen back to front"),
    MOT3D_FIELD("yaw_unwrap", yaw_unwrap, kBool, "turn a track's yaw by 2 pi next to the detection's"),
    MOT3D_FIELD("angular_velocity", angular_velocity, kBool, "11-D state with a yaw rate"),
    MOT3D_FIELD("motion_model",
                motion_model,
                "cv, ctrv, ca, ctra or bicycle",
                "constant velocity, turn rate (EKF), acceleration, turn rate and acceleration, kinematic bicycle"),
    MOT3D_FIELD("association", association, "sparse or dense", "candidate pairs or the full matrix (same tracks)"),
    MOT3D_FIELD("frame_period", frame_period, kNumber, "seconds a step stands for"),
    MOT3D_FIELD("time_aware", time_aware, kBool, "predict by the frame's real time step"),
    MOT3D_FIELD("detection_velocity", detection_velocity, kBool, "fuse the detector's velocity"),
    MOT3D_FIELD("velocity_variance", velocity_variance, kNumber, "variance of a detector's velocity"),
    MOT3D_FIELD("score_floor", score_floor, kNumber, "drop detections scoring below"),
    MOT3D_FIELD("nms_threshold", nms_threshold, kNumber, "BEV IoU above which the weaker detection is dropped"),
    MOT3D_FIELD("aligned_overlap", aligned_overlap, kBool, "overlap metrics on heading-aligned boxes (A-gIoU)"),
    MOT3D_FIELD("ro_gdiou_area_weight", ro_gdiou_area_weight, kNumber, "ro_gdiou_bev's enclosing-area weight"),
    MOT3D_FIELD("ro_gdiou_centre_weight", ro_gdiou_centre_weight, kNumber, "ro_gdiou_bev's centre-distance weight"),
    MOT3D_FIELD("nms_scale", nms_scale, kNumber, "footprints scaled by this for the suppression (scale-NMS)"),
    MOT3D_FIELD("back_predict", back_predict, kNumber, "weight of MCTrack's BackPredict cost, one step back"),
    MOT3D_FIELD("two_stage_score", two_stage_score, kNumber, "detections below are matched second, start nothing"),
    MOT3D_FIELD("score_decay", score_decay, kNumber, "score lost each frame a track coasts"),
    MOT3D_FIELD("min_report_score", min_report_score, kNumber, "report a track only while its score is this"),
    MOT3D_FIELD("min_track_score", min_track_score, kNumber, "a track whose score falls below dies"),
    MOT3D_FIELD("size_window", size_window, kInteger, "report the median size of this many last matches"),
    MOT3D_FIELD("heading_window", heading_window, kInteger, "report the mean heading of this many last matches"),
    MOT3D_FIELD("offline_smoothing", offline_smoothing, kBool, "batch runs: smooth each finished track's centres"),
    MOT3D_FIELD("noise.initial_variance", noise.initial_variance, kNumber, "P0 of the box"),
    MOT3D_FIELD("noise.initial_velocity_variance", noise.initial_velocity_variance, kNumber, "P0 of the velocity"),
    MOT3D_FIELD("noise.process_variance", noise.process_variance, kNumber, "Q of the box"),
    MOT3D_FIELD("noise.process_velocity_variance", noise.process_velocity_variance, kNumber, "Q of the velocity"),
    MOT3D_FIELD("noise.measurement_variance", noise.measurement_variance, kNumber, "R of the box"),
    MOT3D_FIELD("noise.initial_acceleration_variance",
                noise.initial_acceleration_variance,
                kNumber,
                "P0 of the acceleration (ca)"),
    MOT3D_FIELD("noise.process_acceleration_variance",
                noise.process_acceleration_variance,
                kNumber,
                "Q of the acceleration (ca)"),
}};

#undef MOT3D_FIELD

const std::array<ConfigField, kFields.size()> kPublic = [] {
  std::array<ConfigField, kFields.size()> out{};
  for (std::size_t i = 0; i < kFields.size(); ++i) out[i] = kFields[i].field;
  return out;
}();

const Entry* find_entry(std::string_view name) noexcept {
  for (const Entry& e : kFields) {
    if (e.field.name == name) return &e;
  }
  return nullptr;
}

std::optional<double> parse_number(std::string_view s) {
  if (s == ".inf" || s == "+.inf" || s == ".Inf" || s == "+.Inf" || s == "inf" || s == "+inf")
    return std::numeric_limits<double>::infinity();
  if (s == "-.inf" || s == "-.Inf" || s == "-inf") return -std::numeric_limits<double>::infinity();
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty() || std::isnan(v)) return std::nullopt;
  return v;
}

std::optional<int> parse_integer(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  int v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

std::optional<bool> parse_bool(std::string_view s) {
  for (const std::string_view t : {"true", "True", "TRUE", "yes", "Yes", "YES", "on", "On", "ON"}) {
    if (s == t) return true;
  }
  for (const std::string_view f : {"false", "False", "FALSE", "no", "No", "NO", "off", "Off", "OFF"}) {
    if (s == f) return false;
  }
  return std::nullopt;
}

}  // namespace

std::span<const ConfigField> config_fields() noexcept { return kPublic; }

const ConfigField* find_config_field(std::string_view name) noexcept {
  const Entry* e = find_entry(name);
  return e == nullptr ? nullptr : &kPublic[static_cast<std::size_t>(e - kFields.data())];
}

std::string set_config_field(TrackerConfig& config, std::string_view name, std::string_view value) {
  const Entry* e = find_entry(name);
  if (e == nullptr) return fmt::format("unknown field \"{}\"", name);
  const auto bad = [&] { return fmt::format("{} must be {}, got \"{}\"", name, e->field.type, value); };
  return std::visit(
      [&](auto* field) -> std::string {
        using T = std::remove_pointer_t<decltype(field)>;
        if constexpr (std::is_same_v<T, double>) {
          const auto v = parse_number(value);
          if (!v) return bad();
          *field = *v;
        } else if constexpr (std::is_same_v<T, int>) {
          const auto v = parse_integer(value);
          if (!v) return bad();
          *field = *v;
        } else if constexpr (std::is_same_v<T, bool>) {
          const auto v = parse_bool(value);
          if (!v) return bad();
          *field = *v;
        } else if constexpr (std::is_same_v<T, AffinityMetric>) {
          const auto v = parse_affinity_metric(value);
          if (!v) {
            return fmt::format(
                "unknown metric \"{}\" (iou_3d, giou_3d, iou_bev, giou_bev, dist_3d, dist_bev, mahalanobis)", value);
          }
          *field = *v;
        } else if constexpr (std::is_same_v<T, MatchAlgorithm>) {
          const auto v = parse_match_algorithm(value);
          if (!v) return fmt::format("unknown algorithm \"{}\" (hungarian, greedy)", value);
          *field = *v;
        } else if constexpr (std::is_same_v<T, Association>) {
          const auto v = parse_association(value);
          if (!v) return fmt::format("unknown association \"{}\" (sparse, dense)", value);
          *field = *v;
        } else {
          const auto v = parse_motion_model(value);
          if (!v) return fmt::format("unknown motion model \"{}\" (cv, ctrv, ca, ctra, bicycle)", value);
          *field = *v;
        }
        return {};
      },
      e->ref(config));
}

std::string config_field_text(const TrackerConfig& config, std::string_view name) {
  const Entry* e = find_entry(name);
  if (e == nullptr) return {};
  TrackerConfig& c = const_cast<TrackerConfig&>(config);  // read only: the table hands out mutable refs
  return std::visit(
      [](auto* field) -> std::string {
        using T = std::remove_pointer_t<decltype(field)>;
        if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) {
          return fmt::format("{}", *field);
        } else if constexpr (std::is_same_v<T, bool>) {
          return *field ? "true" : "false";
        } else {
          return std::string(to_string(*field));
        }
      },
      e->ref(c));
}

}  // namespace mot3d
