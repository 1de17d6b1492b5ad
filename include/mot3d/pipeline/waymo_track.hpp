#pragma once
/// \file
/// Tracking on the Waymo Open Dataset: detections (a serialized `Objects`, boxes in each frame's vehicle
/// frame) in, a submission `Objects` with track IDs out. Each context is a sequence whose frames are its
/// timestamps in order; each type has its own tracker. With poses the trackers follow the ego's motion
/// between frames (SequenceDetections::poses) and report in each frame's vehicle frame, as the metrics read
/// it. This is what `mot3d track --format waymo` runs.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mot3d/io/waymo.hpp"
#include "mot3d/pipeline/track_run.hpp"

namespace mot3d {

struct WaymoTrackRequest {
  std::filesystem::path detections;  ///< one serialized `Objects`; IDs, if any, are ignored
  /// A folder of pose files, `<context_name>.txt` (io::read_waymo_poses): every context needs one, and every
  /// detection's timestamp must be one of its frames; the frames are then the file's, detected or not.
  /// None: the frames are the detections' timestamps, and the tracks stay in the vehicle frame.
  std::optional<std::filesystem::path> poses;
  std::filesystem::path out;          ///< the tracks: one serialized `Objects`, written atomically
  std::optional<std::string> preset;  ///< exclusive with config; neither: waymo
  std::optional<std::filesystem::path> config;
  std::vector<std::string> classes;  ///< empty: every class of the preset
  int threads = 1;
  std::optional<Association> association;
};

/// A detections file as tracking input: a sequence a context (in name order), its frames' times beside it.
struct WaymoTrackInput {
  std::vector<SequenceDetections> sequences;
  std::vector<std::vector<std::int64_t>> frame_times;  ///< per sequence, each frame's timestamp in us, ascending
};

/// Reads and checks the detections and (with `poses`, as WaymoTrackRequest::poses) each context's pose file.
/// TYPE_UNKNOWN detections are dropped; each detection's Detection::tag is its index in the file.
/// io::ParseError as run_waymo_tracking.
[[nodiscard]] WaymoTrackInput read_waymo_track_input(const std::filesystem::path& detections,
                                                     const std::optional<std::filesystem::path>& poses);

/// Calls fn once for each box `result` reports (track_sequences of `input.sequences` with `classes`), as the
/// submission holds it: context, timestamp, box in the vehicle frame, type, decimal track ID and score.
void for_each_waymo_track(const WaymoTrackInput& input,
                          const TrackRunResult& result,
                          const std::vector<ClassConfig>& classes,
                          const std::function<void(const io::WaymoObject&)>& fn);

/// Reads the detections (and poses), checks them all before anything is tracked, tracks every context and
/// writes the tracks: each reported box with its context and timestamp, the type of its tracker, the track
/// ID (as a decimal string, unique in its context) and the score of the detection last matched.
/// TYPE_UNKNOWN detections are dropped (no metric scores them). io::ParseError for a bad detection or pose
/// file, a context without a pose file, a detection at a time its pose file lacks.
[[nodiscard]] TrackSummary run_waymo_tracking(const WaymoTrackRequest& request);

}  // namespace mot3d
