#pragma once
/// \file
/// `mot3d convert --format waymo`: the ground truth and the ego poses of Waymo Open Dataset TFRecord files
/// (the released segments), without TensorFlow.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

namespace mot3d {

struct WaymoConvertRequest {
  std::vector<std::filesystem::path> tfrecords;  ///< segment files of `Frame` records
  std::filesystem::path out;                     ///< the ground truth: one serialized `Objects`
  /// A folder for one pose file a context (`<context_name>.txt`: one line a frame, its timestamp in
  /// microseconds then the 3x4 world-from-vehicle matrix row by row), or none.
  std::optional<std::filesystem::path> poses;
};

struct WaymoConvertSummary {
  std::size_t files = 0, frames = 0, contexts = 0, boxes = 0;
};

/// Streams every frame of every file (one record in memory at a time; images and lasers skipped) and
/// writes its laser labels to `out` and, with `poses`, each context's poses. Everything is read and checked
/// before anything is written: ParseError for a corrupt or truncated record or label, a frame without a
/// pose when poses are asked for, and two frames of one context at the same time; std::invalid_argument when
/// an output would overwrite an input.
WaymoConvertSummary convert_waymo_tfrecords(const WaymoConvertRequest& request);

}  // namespace mot3d
