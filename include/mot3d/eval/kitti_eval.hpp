#pragma once
/// \file
/// KITTI-style 3D MOT evaluation: CLEAR MOT metrics at every score threshold of a recall grid and the
/// integral metrics sAMOTA, AMOTA and AMOTP of Weng et al. (IROS 2020), following AB3DMOT's
/// `evaluate_kitti3dmot.py` (which extends the KITTI tracking devkit).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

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

/// The object class evaluated, with the GT types that count as it and its neighbouring class (matched
/// but never counted as FN or FP).
struct EvalClass {
  std::string name;       ///< car, pedestrian or cyclist (lower case, as printed)
  std::string type;       ///< the KITTI type word of the class, lower case
  std::string neighbour;  ///< lower-case neighbouring type (van, person_sitting) or empty
};

/// The KITTI classes: car (Van neighbouring), pedestrian (Person_sitting), cyclist. Case-insensitive;
/// throws std::invalid_argument for another name.
[[nodiscard]] EvalClass kitti_eval_class(std::string_view name);

struct EvalOptions {
  MatchMode mode = MatchMode::kIou3d;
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

/// CLEAR MOT and related figures of one pass (one score threshold). Rates are fractions, as the
/// reference prints them.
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
  double sAMOTA = 0, AMOTA = 0, AMOTP = 0;
  bool evaluated = false;  ///< false when the results hold no trajectory of the class
};

/// Evaluates one class over the sequences. Throws io::ParseError for duplicate (frame, id) rows in the
/// results, a frame outside a sequence's range, or an unknown type word; std::invalid_argument for a bad
/// option. Deterministic; never allocates per pass more than the frame's scratch.
[[nodiscard]] ClassResult evaluate_class(const std::vector<EvalSequence>& sequences,
                                         const EvalClass& cls,
                                         const EvalOptions& options);

/// The recall-grid thresholds (AB3DMOT's getThresholds): `scores` are the confidences of the true
/// positives at no threshold, `num_gt` = TP + FN there. Returns (threshold, nominal recall) pairs, the
/// zero-recall point dropped, the last true positive always taken.
[[nodiscard]] std::vector<std::pair<double, double>> recall_thresholds(std::vector<double> scores,
                                                                       std::int64_t num_gt,
                                                                       int recall_points);

}  // namespace mot3d::eval
