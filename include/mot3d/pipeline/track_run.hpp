#pragma once
/// \file
/// One tracking run as `mot3d track` and the Python module's track_sequences() make it: resolve the preset
/// or config, choose and validate the classes, read the detection folders, track, write the results, and
/// sum it up. Both front ends call this, so every check is made by one rule.

#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "mot3d/pipeline/track_sequences.hpp"

namespace mot3d {

/// The preset named `preset_name`, or the config read from `config_path` (both given: std::invalid_argument;
/// neither: kitti-2020). std::invalid_argument for an unknown preset name (listing the known ones),
/// io::ParseError for a bad config file.
[[nodiscard]] Preset resolve_preset(const std::optional<std::string>& preset_name,
                                    const std::optional<std::filesystem::path>& config_path);

/// The classes to run: all of the preset's (empty `names`), or the named ones in the named order
/// (case-insensitive). Each chosen class's settings are validated here: a bad one throws io::ParseError at
/// the config entry that set it (ClassConfig::source), or std::invalid_argument for a built-in preset.
/// std::invalid_argument for a class the preset does not configure or one named twice.
[[nodiscard]] std::vector<ClassConfig> select_classes(const Preset& preset, const std::vector<std::string>& names);

/// What to track and where to write it; mirrors `mot3d track`'s arguments.
struct TrackRequest {
  std::vector<std::filesystem::path> detections;  ///< folders of <seq>.txt; each at most once
  std::filesystem::path out;                      ///< results go to out/data/<seq>.txt
  std::optional<std::string> preset;              ///< exclusive with config; neither: kitti-2020
  std::optional<std::filesystem::path> config;
  std::vector<std::string> classes;  ///< empty: every class of the preset
  std::optional<std::filesystem::path> seqmap;
  int threads = 1;
  std::optional<Association> association;  ///< overrides every class's (a matter of speed: same tracks)
  /// Ego poses, one file a sequence (`<dir>/<seq>.txt`), for ego-motion compensation: a folder of pose
  /// files (io::read_poses), or of KITTI oxts files with `calib` the folder of the sequences' calibration
  /// files (io::read_oxts_poses). At most one of poses and oxts; each sequence tracked must have its file,
  /// covering its frames.
  std::optional<std::filesystem::path> poses;
  std::optional<std::filesystem::path> oxts;
  std::optional<std::filesystem::path> calib;
  /// A reference's behaviour where it differs from mot3d's (kTrackCompatModes); none: mot3d's own.
  /// "ab3dmot-2022", the AB3DMOT 2022 release (xinshuoweng/AB3DMOT 61f3bd7, main.py): every frame of
  /// each sequence (FrameRange::kSequence: the seqmap's range, else the oxts'), IDs class by class
  /// (IdOrder::kClassMajor), and with oxts the release's ego compensation, which moves each track's centre
  /// alone by a map that is not rigid (io::read_ab3dmot_2022_centre_motion). Pose files are refused with it:
  /// the release's compensation is defined on oxts.
  std::optional<std::string> compat;
};

/// The values TrackRequest::compat takes.
inline constexpr std::string_view kTrackCompatModes[] = {"ab3dmot-2022"};

/// Reads the ego poses of every sequence (`request`'s poses or oxts with calib) into them: rigid poses, or
/// with compat ab3dmot-2022 the release's centre motions; a sequence whose frame range is unknown (no
/// seqmap) gets 0..poses-1. ParseError naming the file for a missing or bad file, or one with fewer poses
/// than the sequence has frames.
void attach_poses(std::vector<SequenceDetections>& sequences, const TrackRequest& request);

/// attach_poses() of one sequence, the request's pose arguments checked first (std::invalid_argument).
void attach_poses(SequenceDetections& sequence, const TrackRequest& request);

/// What setting_warnings() needs of a run's detections, gathered sequence by sequence (add) and merged in any
/// order: the counts add up and the score ranges join, so the warnings do not depend on it.
struct DetectionTally {
  struct Class {
    std::size_t n = 0, below_floor = 0, below_stage = 0, with_velocity = 0;
    double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  };
  std::vector<Class> per_class;  ///< one a class of the run, in its order
  bool timestamps = false;       ///< a sequence has timestamps

  /// Counts the detections of `sequence` of each of `classes` (the run's: the same list on every call).
  void add(const SequenceDetections& sequence, const std::vector<ClassConfig>& classes);
  void merge(const DetectionTally& other);
};

/// Settings that the detections make pointless, one sentence each, for the user to see: a score rule
/// (score_floor, two_stage_score) that puts every detection of a class on one side (a preset's score
/// rules assume its detector's score scale: Preset::score_scale), time_aware without timestamps,
/// detection_velocity without velocities. Empty when every setting has something to act on.
[[nodiscard]] std::vector<std::string> setting_warnings(const std::vector<SequenceDetections>& sequences,
                                                        const std::vector<ClassConfig>& classes,
                                                        const Preset& preset);

/// setting_warnings() from a tally of the run's detections over `classes`.
[[nodiscard]] std::vector<std::string> setting_warnings(const DetectionTally& tally,
                                                        const std::vector<ClassConfig>& classes,
                                                        const Preset& preset);

/// What a run did: the tracks and the figures `mot3d track --json` writes.
struct TrackSummary {
  /// The run's counts and each sequence's; run_tracking() writes each sequence's rows to its file as soon as
  /// they are final and keeps none of them (SequenceTracks::objects empty).
  TrackRunResult result;
  std::string preset;                ///< the preset's name (the config's path for a config)
  std::vector<ClassConfig> classes;  ///< the classes tracked, in order
  int threads = 1;
  double total_seconds = 0.0;         ///< read, track and write, wall time
  std::vector<std::string> warnings;  ///< setting_warnings of the run

  [[nodiscard]] double fps() const noexcept;     ///< frames tracked per second of tracking alone
  [[nodiscard]] std::string class_list() const;  ///< "Car,Pedestrian"
  [[nodiscard]] std::string to_json() const;     ///< sequences, frames, tracks, tracking_seconds, fps,
                                                 ///< total_seconds, preset, classes, threads
};

/// A run's summary before it tracks: the preset's name, its classes selected (select_classes), each
/// class's association set when `association` is given, and the thread count (std::invalid_argument when
/// below 1).
[[nodiscard]] TrackSummary start_summary(const Preset& preset,
                                         const std::vector<std::string>& classes,
                                         const std::optional<Association>& association,
                                         int threads);

/// A dataset's run (nuScenes, Waymo): the preset named (default_preset when neither a name nor a config is
/// given) or the config, which must be over `dataset`; std::invalid_argument naming both otherwise.
[[nodiscard]] Preset resolve_dataset_preset(const std::optional<std::string>& preset_name,
                                            const std::optional<std::filesystem::path>& config,
                                            const Dataset& dataset,
                                            std::string_view default_preset,
                                            std::string_view dataset_title);

/// Resolves, selects, reads, tracks and writes: each sequence read, tracked and written aside in turn (on
/// `threads` workers), and every file put in place once all are tracked, so a bad input replaces no file.
[[nodiscard]] TrackSummary run_tracking(const TrackRequest& request);

}  // namespace mot3d
