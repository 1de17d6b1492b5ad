#pragma once
/// \file
/// KITTI-style 3D MOT evaluation: CLEAR MOT metrics at every score threshold of a recall grid and the
/// integral metrics sAMOTA, AMOTA and AMOTP of Weng et al. (IROS 2020), following AB3DMOT's
/// `evaluate_kitti3dmot.py` (which extends the KITTI tracking devkit).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mot3d/eval/eval_class.hpp"
#include "mot3d/io/kitti_tracking.hpp"

namespace mot3d::eval {

/// How ground truth and tracker boxes are compared within a frame.
enum class MatchMode {
  kIou3d,     ///< 3D IoU, a match needs IoU >= threshold (KITTI 3D MOT: 0.25)
  kIou2d,     ///< image-box IoU, a match needs IoU >= threshold (KITTI 2D MOT: 0.5)
  kDistance,  ///< BEV centre distance, a match needs distance < threshold (metres); similarity 1 - d / T
};

/// Reproduction of a reference implementation's arithmetic, defects included.
enum class Compat {
  kNone,         ///< correct: each trajectory's mean score computed once from its raw scores
  kAb3dmot2020,  ///< AB3DMOT 2020: scores re-averaged on every pass (drift), match flags kept across passes
};

struct EvalOptions {
  MatchMode mode = MatchMode::kIou3d;
  /// IoU modes: in (0, 1]; distance mode: positive metres. validate() checks it.
  double threshold = 0.25;  ///< IoU (unitless) or distance (metres), see MatchMode
  Compat compat = Compat::kNone;
  int max_truncation = 0;    ///< GT truncated more than this is ignored
  int max_occlusion = 2;     ///< GT occluded more than this is ignored
  double min_height = 25.0;  ///< unmatched tracker boxes with a 2D height <= this (pixels) are ignored
  int recall_points = 40;    ///< the recall grid 1/K .. 1
};

/// The default threshold of a mode: 0.25 (3D IoU), 0.5 (2D IoU), 2 m (distance).
[[nodiscard]] double default_threshold(MatchMode mode) noexcept;

/// One sequence: ground truth and tracker rows (already parsed), and its frame count as the devkit counts
/// it (`last_frame_plus_one - first_frame + 1` of the seqmap). Rows of other classes are filtered here.
struct EvalSequence {
  std::string name;
  std::string gt_file;       ///< for error messages
  std::string results_file;  ///< for error messages
  int first_frame = 0;
  int n_frames = 0;
  std::vector<io::KittiObject> ground_truth;
  std::vector<io::KittiObject> tracks;
};

/// Throws std::invalid_argument naming the field when `options` cannot be evaluated: a threshold that is
/// not finite, not positive, or above 1 for an IoU mode; recall_points < 1; negative ignore limits.
void validate(const EvalOptions& options);

/// CLEAR MOT and related figures of one pass (one score threshold). Rates are fractions, as the
/// reference prints them. A figure that is undefined for the data is NaN (the reports print n/a, JSON
/// null): MOTA, MODA, MOTAL, sMOTA and recall without ground truth (no non-ignored GT box); MOTP and MODP
/// without a true positive; precision without a tracker box; F1 when recall or precision is undefined;
/// MT, PT, ML without a counted GT trajectory; FAR without frames.
struct ClearMetrics {
  double threshold = 0.0;     ///< trajectories whose confidence is below it were dropped
  double recall_point = 1.0;  ///< the nominal recall r of this pass (sMOTA's r)
  double MOTA = 0, MOTP = 0, MODA = 0, MODP = 0, MOTAL = 0, sMOTA = 0;
  double recall = 0, precision = 0, F1 = 0, FAR = 0;
  double MT = 0, PT = 0, ML = 0;  ///< fractions of the non-ignored GT trajectories
  std::int64_t TP = 0;            ///< true positives, ignored ones included
  std::int64_t ITP = 0;           ///< ignored true positives
  std::int64_t FP = 0, FN = 0;
  std::int64_t IFN = 0;  ///< ignored false negatives
  std::int64_t IDS = 0, FRAG = 0;
  std::int64_t num_gt = 0;      ///< TP + FN
  std::int64_t gt_objects = 0;  ///< every GT box of the class (ignored ones included)
  std::int64_t ignored_gt = 0;
  std::int64_t gt_trajectories = 0;
  std::int64_t tracker_objects = 0;
  std::int64_t ignored_tracker = 0;
  std::int64_t tracker_trajectories = 0;
  std::int64_t frames = 0;
};

/// The evaluation of one class.
struct ClassResult {
  EvalClass cls;
  std::vector<ClearMetrics> curve;  ///< one pass per recall point reached, recall ascending
  ClearMetrics best;                ///< the pass at the sampled threshold with the best MOTA
  /// Sums over the recall points / recall_points (unreached points count 0); NaN without ground truth.
  /// A class with ground truth and no tracks scores 0 with every GT box a miss.
  double sAMOTA = 0, AMOTA = 0, AMOTP = 0;
  bool has_ground_truth = false;  ///< some GT box of the class is not ignored (the figures are defined)
  bool has_tracks = false;        ///< the results hold a trajectory of the class
};

/// Evaluates one class over the sequences. Every pass keeps the trajectories whose confidence (mean score)
/// is at least the pass's threshold; the first pass keeps all of them (threshold minus infinity, so any
/// finite score counts; compat ab3dmot-2020 keeps the reference's sentinel -10000). Throws io::ParseError
/// for duplicate (frame, id) rows in the results, a frame outside a sequence's range, or an unknown type
/// word (see is_known_type); std::invalid_argument for bad options (see validate). Deterministic; never allocates per
/// pass more than the frame's scratch.
[[nodiscard]] ClassResult evaluate_class(const std::vector<EvalSequence>& sequences,
                                         const EvalClass& cls,
                                         const EvalOptions& options);

/// The kinds of error a CLEAR pass counts.
enum class ErrorKind { kFalsePositive, kMiss, kIdSwitch, kFragmentation };

/// One counted error: a false positive is a tracker row; a miss, an ID switch or a fragmentation is the GT
/// row of the frame where the devkit's rules count it (the frame a trajectory's match changes or resumes).
struct ErrorEvent {
  ErrorKind kind = ErrorKind::kMiss;
  std::size_t sequence = 0;  ///< index into the sequences evaluated
  int frame = 0;
  std::int64_t id = 0;  ///< the row's track ID (tracker or GT)
  Box3D box;
  const io::KittiObject* row = nullptr;  ///< the row itself, in the sequences given (valid while they live)
};

/// The errors of one pass, box by box, and the pass's figures.
struct LocatedErrors {
  ClearMetrics metrics;
  std::vector<ErrorEvent> events;  ///< per kind, as many as metrics counts: FP, FN, IDS, FRAG
};

/// Where the errors are: the very passes of evaluate_class (its counting code, in its order, so compat
/// ab3dmot-2020's state carried from pass to pass is the same), the last one at `threshold`, by default the
/// best-MOTA threshold that evaluate_class reports as `best`, recording every false positive, miss, ID switch
/// and fragmentation it counts. Throws as evaluate_class does.
[[nodiscard]] LocatedErrors locate_errors(const std::vector<EvalSequence>& sequences,
                                          const EvalClass& cls,
                                          const EvalOptions& options,
                                          std::optional<double> threshold = std::nullopt);

/// Checks every row's type word (is_known_type; DontCare is not a result type). Throws io::ParseError
/// naming the file and line of the first bad one. Every protocol calls it on its input.
void check_type_words(const EvalSequence& sequence);

/// The recall-grid thresholds (AB3DMOT's getThresholds): `scores` are the confidences of the true
/// positives at no threshold, `num_gt` = TP + FN there. Returns (threshold, nominal recall) pairs, the
/// zero-recall point dropped, the last true positive always taken.
[[nodiscard]] std::vector<std::pair<double, double>> recall_thresholds(std::vector<double> scores,
                                                                       std::int64_t num_gt,
                                                                       int recall_points);

}  // namespace mot3d::eval
