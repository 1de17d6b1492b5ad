#pragma once
/// \file
/// Datasets' class tables and the tracker presets (per-class TrackerConfig) of AB3DMOT's releases.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mot3d/track/tracker_config.hpp"

namespace mot3d {

/// One object class of a dataset: the numeric id used in AB3DMOT detection files and its name (the word
/// written in KITTI tracking files).
struct ObjectClass {
  int id;
  std::string_view name;
};

/// A dataset's class table. KITTI: 1 Pedestrian, 2 Car, 3 Cyclist. nuScenes (AB3DMOT's conversion):
/// 1 Pedestrian, 2 Car, 3 Bicycle, 4 Motorcycle, 5 Bus, 6 Trailer, 7 Truck.
struct Dataset {
  std::string_view name;
  std::span<const ObjectClass> classes;

  /// The class with this id, or nullptr.
  [[nodiscard]] const ObjectClass* find(int id) const noexcept;
  /// The class with this name (ASCII case-insensitive), or nullptr.
  [[nodiscard]] const ObjectClass* find(std::string_view name) const noexcept;
};

[[nodiscard]] const Dataset& kitti_dataset() noexcept;
[[nodiscard]] const Dataset& nuscenes_dataset() noexcept;
/// The Waymo Open Dataset's Label.Type: 1 Vehicle, 2 Pedestrian, 3 Sign, 4 Cyclist.
[[nodiscard]] const Dataset& waymo_dataset() noexcept;
/// "kitti", "nuscenes" or "waymo" (case-insensitive), or nullptr.
[[nodiscard]] const Dataset* find_dataset(std::string_view name) noexcept;

/// Where a class's settings were last set in a config file (empty `file` for a built-in preset), so an
/// error found when the class is used can name the line.
struct ConfigSource {
  std::string file;
  int line = 0;    ///< 1-based, 0 when unknown
  int column = 0;  ///< 1-based, 0 when unknown
};

/// The tracker settings for one class.
struct ClassConfig {
  ObjectClass object_class;
  TrackerConfig config;
  ConfigSource source;  ///< see ConfigSource
};

/// A named set of per-class settings over one dataset's classes.
struct Preset {
  std::string name;
  std::string description;
  const Dataset* dataset = nullptr;
  std::vector<ClassConfig> classes;  ///< in the dataset's class order; only the classes it tracks
  /// The detection scores its score rules (score_floor, two_stage_score, min_report_score, ...) are set
  /// for, e.g. "PointRCNN's scores (unbounded, most in -5..10)"; empty when it has no score rule and takes
  /// any scale.
  std::string score_scale;

  /// The settings of a class by name (case-insensitive), or nullptr when the preset does not track it.
  [[nodiscard]] const ClassConfig* find(std::string_view class_name) const noexcept;
  /// Mutable access (for configs that override a preset), or nullptr.
  [[nodiscard]] ClassConfig* find(std::string_view class_name) noexcept;
};

/// The built-in presets:
///  - kitti-2020: AB3DMOT's 2020 release (the paper's published numbers): every class iou_3d >= 0.01,
///    hungarian, min_hits 3, max_age 2.
///  - kitti-paper: the paper's text: Car iou_3d 0.01, Pedestrian dist_3d 1 m, Cyclist dist_3d 6 m.
///  - kitti-2022: the 2022 release: Car giou_3d -0.2 hungarian 3/2; Pedestrian giou_3d -0.4 greedy 1/4;
///    Cyclist dist_3d 2 m hungarian 3/4 (min_hits/max_age).
///  - nuscenes-2022: the 2022 release for Megvii detections, greedy: Car giou_3d -0.5 1/2, Pedestrian
///    dist_3d 2 m 1/2, Truck giou_3d -0.2 1/2, Trailer giou_3d -0.2 3/2, Bus giou_3d -0.2 1/2, Motorcycle
///    giou_3d -0.8 3/2, Bicycle giou_3d -0.6 3/2.
///  - waymo: SimpleTrack's Waymo settings, every class giou_3d -0.5 hungarian 3/2, NMS 0.25, score floor 0.1,
///    two stages at 0.7 (Vehicle) and 0.5 (Pedestrian, Sign, Cyclist).
[[nodiscard]] std::span<const Preset> builtin_presets();
/// A built-in preset by name, or nullptr.
[[nodiscard]] const Preset* find_preset(std::string_view name) noexcept;

/// ASCII case-insensitive equality.
[[nodiscard]] bool iequals(std::string_view a, std::string_view b) noexcept;

}  // namespace mot3d
