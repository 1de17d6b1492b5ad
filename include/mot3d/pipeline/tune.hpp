#pragma once
/// \file
/// Parameter search for the tracker: `mot3d tune`. Each candidate configuration is tracked and evaluated in
/// memory, by grid or coordinate search over any config fields (track/config_fields), per class, with folds
/// over the sequences so the figures reported on a sequence come from parameters that never saw it. On
/// KITTI-format data the figures are sAMOTA at 3D IoU 0.25 and HOTA, as `mot3d eval` prints them; on the
/// Waymo Open Dataset the type's MOTA at LEVEL_2 (its leaderboard's figure) and HOTA in 3D, as `mot3d eval
/// --format waymo --table` prints them.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mot3d/track/presets.hpp"

namespace mot3d {

/// A field of TrackerConfig (config_fields name) and the values to try, in their text form.
struct TuneParameter {
  std::string field;
  std::vector<std::string> values;
};

/// Parses `field=v1,v2,...` (the CLI's --param). std::invalid_argument for an unknown field, no value, or a
/// value the field cannot take (set_config_field's message).
[[nodiscard]] TuneParameter parse_tune_parameter(std::string_view text);

enum class TuneSearch {
  kGrid,       ///< every combination of the values
  kCoordinate  ///< one field at a time from the base config, best value kept, rounds until nothing changes
};

enum class TuneFormat {
  kKitti,  ///< AB3DMOT detection folders, KITTI labels and a seqmap
  kWaymo   ///< a Waymo detections `Objects` file and its ground truth; every context is a sequence
};

struct TuneRequest {
  TuneFormat format = TuneFormat::kKitti;
  /// KITTI: folders of AB3DMOT detection files. Waymo: one serialized `Objects` of detections.
  std::vector<std::filesystem::path> detections;
  /// KITTI: the label folder (<seq>.txt). Waymo: the ground truth, one serialized `Objects`; every context
  /// of the detections must be in it.
  std::filesystem::path ground_truth;
  std::filesystem::path seqmap;       ///< KITTI: the sequences to tune on (and to fold); Waymo: none
  std::optional<std::string> preset;  ///< the base configs (exclusive with config; neither: kitti-2020 or waymo)
  std::optional<std::filesystem::path> config;
  std::vector<std::string> classes;  ///< empty: every class of the preset; each is tuned on its own
  std::vector<TuneParameter> parameters;
  TuneSearch search = TuneSearch::kCoordinate;
  int rounds = 3;  ///< coordinate search: at most this many passes over the fields
  /// The objective: primary_weight * primary + (1 - primary_weight) * HOTA, the primary figure being sAMOTA
  /// (KITTI) or MOTA at LEVEL_2 (Waymo); 1: the primary figure alone, 0: HOTA alone.
  double primary_weight = 0.5;
  /// With a baseline preset the objective is the margin over it instead: min(primary - its primary, HOTA -
  /// its HOTA), the baseline's class config tracked and evaluated on the same sequences (and poses) as each
  /// candidate, so a configuration scores by how far it beats the baseline on the worse of the two figures.
  std::optional<std::string> baseline;
  /// 1: tune on every sequence. 2: also tune on each half of the sequences (the seqmap's even and odd
  /// entries; Waymo's contexts in name order) and score the other half with it (out of fold).
  int folds = 1;
  int threads = 1;                    ///< configurations evaluated side by side
  std::optional<std::string> compat;  ///< KITTI: the evaluation's compat mode ("ab3dmot-2020"), as `mot3d eval`
  /// Ego poses for ego-motion compensation, as TrackRequest's: a folder of pose files, or of KITTI oxts
  /// files with `calib`, one file a sequence. Waymo: `poses` only, a folder of `<context_name>.txt` as
  /// WaymoTrackRequest::poses.
  std::optional<std::filesystem::path> poses;
  std::optional<std::filesystem::path> oxts;
  std::optional<std::filesystem::path> calib;
  /// Called once for each evaluation, from the calling thread, in order (after the batch it ran in): for
  /// progress on the terminal.
  std::function<void(const std::string& line)> progress;
};

/// The primary figure (sAMOTA, or Waymo's MOTA at LEVEL_2) and HOTA in percent, and the objective's value.
struct TuneScore {
  double primary = 0.0, hota = 0.0, objective = 0.0;
};

struct TunedClass {
  std::string name;
  std::optional<TuneScore> baseline;  ///< with TuneRequest::baseline: its figures on these sequences
  TrackerConfig config;               ///< the base with the chosen values
  std::vector<std::pair<std::string, std::string>> chosen;  ///< field, value: the searched fields
  TuneScore score;                                          ///< on the sequences it was tuned on
};

struct TuneFold {
  std::vector<std::string> tuned_on, reported_on;  ///< sequence names
  std::vector<TunedClass> classes;
};

/// The most configurations a grid search takes a class (the product of the parameters' value counts):
/// each costs a tracking and an evaluation of the seqmap, 0.05-0.5 s on KITTI val, so 10^4 are about an
/// hour a class. A larger grid is refused before anything is read.
inline constexpr std::int64_t kMaxGridConfigurations = 10'000;

struct TuneResult {
  std::string dataset = "kitti";    ///< the preset's dataset, written into the config
  std::string primary = "sAMOTA";   ///< the primary figure's name: "sAMOTA" or "MOTA/L2"
  std::vector<TunedClass> classes;  ///< tuned on every sequence of the seqmap
  std::vector<TuneFold> folds;      ///< with folds = 2
  /// With folds = 2, per class: each half tracked with the parameters tuned on the other, the two halves
  /// evaluated together.
  std::vector<TuneScore> out_of_fold;
  /// With folds = 2 and a baseline, per class: the baseline on every sequence (its out-of-fold figures,
  /// since nothing of it is tuned).
  std::vector<TuneScore> baseline;
  std::int64_t evaluations = 0;  ///< configurations tracked and evaluated (each once)
  double seconds = 0.0;
  /// A tracker config (YAML) holding every field of each tuned class, usable with `mot3d track --config`.
  [[nodiscard]] std::string yaml(const std::string& comment) const;
};

/// Reads the detections and labels once, then searches. std::invalid_argument for a bad request (no
/// parameter, folds not 1 or 2, too few sequences to fold, threads < 1, a weight outside [0, 1], a grid of
/// more than kMaxGridConfigurations, a baseline preset that is unknown, of another dataset or without a
/// tuned class, an option of the other format, a preset of another dataset, a Waymo context missing from
/// the ground truth); io::ParseError for bad files. Folds split the sequences in the seqmap's order, or
/// Waymo's contexts in name order (the 1st, 3rd, ... and the 2nd, 4th, ...).
[[nodiscard]] TuneResult run_tuning(const TuneRequest& request);

}  // namespace mot3d
