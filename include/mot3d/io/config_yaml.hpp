#pragma once
/// \file
/// YAML tracker configs: every TrackerConfig field, per class, on top of a preset or from scratch.

#include <string>
#include <string_view>

#include "mot3d/track/presets.hpp"

namespace mot3d::io {

/// Parses a tracker config. The document is a map:
///
///     preset: kitti-2022        # optional: start from a built-in preset (its dataset and classes)
///     dataset: kitti            # required without a preset: kitti or nuscenes
///     default:                  # optional: fields applied to every class first
///       max_age: 3
///     classes:                  # optional: per-class fields; a class not in the preset is added
///       Car:        {metric: giou_3d, threshold: -0.2, algorithm: hungarian, min_hits: 3, max_age: 2}
///       Pedestrian: {metric: dist_3d, threshold: 1.0, orientation_correction: true}
///
/// Class fields: metric, threshold, algorithm, min_hits, max_age, orientation_correction,
/// angular_velocity, and noise: {initial_variance, initial_velocity_variance, process_variance,
/// process_velocity_variance, measurement_variance}. Without a preset, a class starts from TrackerConfig's
/// defaults. Unknown keys, unknown classes, wrong types, duplicate keys (a class named twice, in any case,
/// too) and keys that are not plain names throw ParseError with the line and column of the offending node.
/// The classes' settings are not validated here but where a class is used (select_classes in
/// pipeline/track_run.hpp), so that a run is stopped only by the classes it tracks; each ClassConfig's
/// `source` names the config entry that set it last, for that error.
[[nodiscard]] Preset parse_tracker_config(std::string_view yaml_text, const std::string& file_name);
[[nodiscard]] Preset read_tracker_config(const std::string& path);

}  // namespace mot3d::io
