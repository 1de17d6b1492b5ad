#pragma once
/// \file
/// nuScenes-style AMOTA / AMOTP (Caesar et al., CVPR 2020) on any data mot3d reads: the nuScenes devkit's
/// tracking evaluation (eval/nuscenes_devkit.hpp, which this runs on) applied to KITTI-format GT and
/// tracks of one class, without the filters that need a nuScenes dataset (class ranges, point counts,
/// bike racks).
///
/// As the devkit: BEV centre distance below 2 m, last frame's pairs kept while valid (py-motmetrics);
/// each track's score its mean; gaps in GT and tracks filled by linear interpolation (the correct
/// weights); 40 recall points np.linspace(0.1, 1, 40), thresholds np.interp'd from the TPs' scores;
/// MOTAR with the measured recall; AMOTA averages MOTAR (unreached points 0), AMOTP the mean matched
/// distance in metres (unreached points 2 m). How it differs from the paper's AMOTA / sAMOTA
/// (kitti_eval.hpp): the matching (distance, not 3D IoU; no ignored GT or DontCare regions), the grid
/// (the paper's 40 points 1/40 .. 1), MOTAR's recall (the paper's sMOTA uses the point's nominal recall),
/// and AMOTP (the paper averages 3D IoU, higher is better).

#include <cstdint>
#include <vector>

#include "mot3d/eval/kitti_eval.hpp"

namespace mot3d::eval {

struct NuscenesOptions {
  double distance_threshold_m = 2.0;  ///< a match needs a BEV centre distance below this, metres
  int num_thresholds = 40;            ///< recall grid linspace(0, 1, num_thresholds)
  double min_recall = 0.1;            ///< grid points below this are dropped
};

struct NuscenesPoint {
  double recall_target = 0.0;  ///< the grid recall
  double threshold = 0.0;      ///< the interpolated score threshold (NaN when the recall is never reached)
  bool reached = false;
  double MOTAR = 0.0, MOTA = 0.0, MOTP_m = 0.0, recall = 0.0;
  std::int64_t matches = 0, switches = 0, FP = 0, FN = 0, num_objects = 0;
};

struct NuscenesResult {
  EvalClass cls;
  bool has_ground_truth = false;  ///< false without GT of the class (then every figure is undefined)
  std::vector<NuscenesPoint> points;
  double AMOTA = 0.0;
  double AMOTP_m = 0.0;  ///< metres, lower is better
  NuscenesPoint best;    ///< the point of highest MOTA as the devkit picks it (none reached: its worst values)
};

/// MOTAR of one pass: max(0, 1 - (misses + switches + FP - (1 - r) P) / (r P)) with r = matches / P;
/// NaN when r P = 0.
[[nodiscard]] double motar(std::int64_t matches,
                           std::int64_t misses,
                           std::int64_t switches,
                           std::int64_t fp,
                           std::int64_t num_objects) noexcept;

/// np.interp(x, xp, fp, right = right): linear interpolation on increasing xp, fp[0] left of xp[0], with
/// numpy's arithmetic.
[[nodiscard]] double interp(double x,
                            const std::vector<double>& xp,
                            const std::vector<double>& fp,
                            double right) noexcept;

/// The score thresholds of the recall grid from the TPs' scores (any order) and the GT count.
[[nodiscard]] std::vector<NuscenesPoint> nuscenes_recall_grid(std::vector<double> tp_scores,
                                                              std::int64_t gt_count,
                                                              const NuscenesOptions& options);

[[nodiscard]] NuscenesResult evaluate_nuscenes(const std::vector<EvalSequence>& sequences,
                                               const EvalClass& cls,
                                               const NuscenesOptions& options = {});

}  // namespace mot3d::eval
