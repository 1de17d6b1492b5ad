#pragma once
/// \file
/// The nuScenes tracking evaluation as the official devkit computes it (nuscenes-devkit's
/// eval/tracking, config tracking_nips_2019, with py-motmetrics 1.4.0 and scipy's assignment):
///  - GT from the dataset: the tracking classes of the categories, instance tokens as IDs, and every box
///    the devkit drops: beyond the class range from the ego pose of the sample's key-frame LIDAR_TOP
///    (car, truck, bus, trailer 50 m; pedestrian, motorcycle, bicycle 40 m), with no lidar and no radar
///    point, and bicycles and motorcycles whose centre lies in a bicycle rack. Predictions pass the same
///    range and rack filters (and the point filter when they carry num_pts);
///  - each predicted track's score replaced by its mean (numpy's pairwise sum), then gaps in GT and
///    predicted tracks filled by linear interpolation, boxes filtered out mid-track included;
///  - per class, score thresholds at 40 recalls from 0.1 to 1 (np.interp over the TPs' scores), and at
///    each threshold py-motmetrics' accumulator over every scene: last frame's pairs kept while within
///    2 m, the rest by scipy's assignment on centre distances as sklearn computes them, MATCH / SWITCH /
///    MISS / FP events; MOTAR, MOTA, MOTP, recall, FAF, MT, ML, FP, FN, IDS, FRAG, TID, LGD from them;
///  - AMOTA / AMOTP as the means over the 40 points (unreached ones at their worst value), the other
///    figures at the point of best MOTA, classes averaged (NaN classes dropped; counts summed).
///
/// The devkit's interpolation swaps its weights (nuscenes-devkit issue #1141): a box filled into a gap
/// of two or more key frames lands mirrored about the gap's middle. `compat_interpolation` keeps that;
/// by default the weights are the right way round.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mot3d/io/nuscenes.hpp"

namespace mot3d::eval {

struct NuscenesDevkitOptions {
  bool compat_interpolation = false;  ///< the devkit's swapped interpolation weights (issue #1141)
  double distance_threshold_m = 2.0;  ///< dist_th_tp, metres; also the worst MOTP (an unreached recall point's)
  double min_recall = 0.1;
  int num_thresholds = 40;
  /// The tracking classes to evaluate, by the devkit's names (bicycle, bus, car, motorcycle, pedestrian,
  /// trailer, truck), reported in the devkit's order; empty: all seven, as the devkit. An unknown or
  /// repeated name: std::invalid_argument.
  std::vector<std::string> classes;
  /// Worker threads evaluating classes side by side (>= 1; 0 or less counts as 1); the figures do not
  /// depend on it.
  int threads = 1;
};

/// The figures the devkit keeps per recall point (metrics_details.json), in its order of keys.
inline constexpr std::array<const char*, 17> kNuscenesDetailMetrics{
    "confidence", "recall_hypo", "faf",   "fn",  "fp",     "tp", "tid",  "gt", "mota",
    "ml",         "frag",        "motar", "ids", "recall", "mt", "motp", "lgd"};

/// The figures of metrics_summary.json, in the devkit's order (TRACKING_METRICS).
inline constexpr std::array<const char*, 17> kNuscenesSummaryMetrics{"amota", "amotp", "recall", "motar", "gt", "mota",
                                                                     "motp",  "mt",    "ml",     "faf",   "tp", "fp",
                                                                     "fn",    "ids",   "frag",   "tid",   "lgd"};

/// One class: every detail metric at the 40 points (index k: the k-th entry of the devkit's lists, from
/// recall 1 down to 0.1; NaN where the devkit writes NaN) and the label metrics of the summary.
struct NuscenesClassResult {
  std::string name;
  std::array<std::vector<double>, kNuscenesDetailMetrics.size()> details;  ///< by kNuscenesDetailMetrics
  std::array<double, kNuscenesSummaryMetrics.size()> label{};              ///< by kNuscenesSummaryMetrics

  /// What the devkit does not give, on the same GT and tracks (filtered and gap-filled, every predicted
  /// box whatever its score): HOTA, DetA, AssA, LocA (means over alpha 0.05..0.95) and IDF1, IDR, IDP,
  /// TrackEval's definitions with the similarity 1 - d / 2 m of the BEV centre distance d. NaN when
  /// undefined (no GT).
  double HOTA = 0, DetA = 0, AssA = 0, LocA = 0, IDF1 = 0, IDR = 0, IDP = 0;

  [[nodiscard]] const std::vector<double>& detail(std::string_view metric) const;
  [[nodiscard]] double label_metric(std::string_view metric) const;
};

struct NuscenesTrackingResult {
  std::vector<NuscenesClassResult> classes;  ///< the seven tracking classes, in the devkit's order
  std::string meta_json;                     ///< the submission's meta block

  /// The summary figure over classes as the devkit computes it: summed for mt, ml, tp, fp, fn, ids and
  /// frag, else the mean of the classes that are not NaN (NaN when none is).
  [[nodiscard]] double mean(std::string_view metric) const;
  /// metrics_summary.json and metrics_details.json in the devkit's schema (NaN written as NaN, as
  /// Python's json module does). `eval_time` is the summary's eval_time.
  [[nodiscard]] std::string summary_json(double eval_time) const;
  [[nodiscard]] std::string details_json() const;
  /// HOTA and the identity figures per class, JSON (not a devkit file: metrics_hota_idf1.json).
  [[nodiscard]] std::string hota_idf1_json() const;
};

namespace nuscenes_detail {
/// A box as the evaluation sees it once loaded: its centre (x, y used), its track's ID, its class (an
/// index the caller chooses) and its score (-1 for GT).
struct FrameBox {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  std::string id;
  int cls = 0;
  double score = -1.0;
};
/// A scene's frames in time order (timestamps in microseconds).
struct Scene {
  std::vector<std::int64_t> timestamps;
  std::vector<std::vector<FrameBox>> frames;
};
}  // namespace nuscenes_detail

/// What the evaluation needs of a dataset and a submission, apart from both (which may then be freed):
/// each selected class's boxes scene by scene, filtered, scores averaged per track and gaps filled as the
/// devkit's create_tracks does.
struct NuscenesPreparedScenes {
  std::vector<std::size_t> classes;                           ///< indices into the tracking classes, in their order
  std::vector<std::vector<nuscenes_detail::Scene>> gt, pred;  ///< by entry of `classes`
  std::string meta_json;
  /// Each sample's bicycle racks (scene, then sample), which filter the submission's bicycles and
  /// motorcycles: what the tracks' step needs of the annotations.
  std::vector<std::vector<std::vector<io::NuscenesAnnotation>>> bicycle_racks;
};

/// The ground truth's step: the annotations of the scenes (the dataset's annotations may be freed after).
/// std::invalid_argument for an unknown class or one given twice in options.classes.
[[nodiscard]] NuscenesPreparedScenes prepare_nuscenes_ground_truth(const io::NuscenesDataset& dataset,
                                                                   std::span<const io::NuscenesScene* const> scenes,
                                                                   const NuscenesDevkitOptions& options = {});
/// The submission's step, on the same scenes (their samples are read, not their annotations).
void add_nuscenes_tracks(NuscenesPreparedScenes& prepared,
                         std::span<const io::NuscenesScene* const> scenes,
                         const io::NuscenesSubmission& tracks,
                         const NuscenesDevkitOptions& options = {});
/// Both steps: the first part of evaluate_nuscenes_tracking.
[[nodiscard]] NuscenesPreparedScenes prepare_nuscenes_scenes(const io::NuscenesDataset& dataset,
                                                             std::span<const io::NuscenesScene* const> scenes,
                                                             const io::NuscenesSubmission& tracks,
                                                             const NuscenesDevkitOptions& options = {});
/// The second: every figure of every prepared class (each class's boxes freed once it is done).
[[nodiscard]] NuscenesTrackingResult evaluate_nuscenes_tracking(NuscenesPreparedScenes prepared,
                                                                const NuscenesDevkitOptions& options = {});
/// Evaluates a tracking submission over the scenes of a split (the submission checked to cover them).
[[nodiscard]] NuscenesTrackingResult evaluate_nuscenes_tracking(const io::NuscenesDataset& dataset,
                                                                std::span<const io::NuscenesScene* const> scenes,
                                                                const io::NuscenesSubmission& tracks,
                                                                const NuscenesDevkitOptions& options = {});

namespace nuscenes_detail {
/// create_tracks' steps: each track's score replaced by its mean, and gaps filled (compat: the devkit's
/// swapped weights).
void average_track_scores(Scene& scene);
void fill_gaps(Scene& scene, bool compat);
/// The devkit's evaluation of one class (`cls`) on prepared scenes, named `name`; the other protocol
/// (`--protocol nuscenes` on KITTI-format data) runs on this.
[[nodiscard]] NuscenesClassResult evaluate_scenes(const std::vector<Scene>& gt,
                                                  const std::vector<Scene>& pred,
                                                  int cls,
                                                  std::string name,
                                                  const NuscenesDevkitOptions& options);

/// numpy's float64 sum of a 1-D array (np.add.reduce's pairwise summation: 8 running sums in blocks of
/// up to 128, halves beyond).
[[nodiscard]] double numpy_sum(std::span<const double> values) noexcept;
/// np.interp(x, xp, fp, right=right) for increasing xp, numpy's arithmetic.
[[nodiscard]] double numpy_interp(double x,
                                  std::span<const double> xp,
                                  std::span<const double> fp,
                                  double right) noexcept;
/// np.linspace(start, stop, n).round(12)
[[nodiscard]] std::vector<double> recall_grid(double start, double stop, int n);
}  // namespace nuscenes_detail

}  // namespace mot3d::eval
