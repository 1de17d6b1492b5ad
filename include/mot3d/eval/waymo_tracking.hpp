#pragma once
/// \file
/// The Waymo Open Dataset's 3D tracking metrics, as its official tool computes them
/// (`compute_tracking_metrics_main`, `src/waymo_open_dataset/metrics/` of waymo-research/waymo-open-dataset):
/// MOTA, MOTP, Miss, Mismatch and FP for each object type and for each type's three range bins, at LEVEL_1
/// and LEVEL_2, each at the score cutoff (of 101, 0.00 ... 1.00) of highest MOTA.
///
/// The official procedure, per context (sequence), breakdown shard and score cutoff, frame by frame in
/// time order:
/// - boxes of the shard: the type's (TYPE_UNKNOWN is in none); a range shard takes the boxes whose centre
///   lies at [0, 30), [30, 50) or [50, inf) m from the origin of their frame (ground truth and predictions
///   each by its own centre); predictions with a score at or above the cutoff; of predictions sharing a
///   track ID in a frame the first (in file order) is kept and the others are dropped (not counted);
/// - a pair can match when both have the same type and their 3D IoU (rotated boxes; 0 for a size of 1 cm
///   or less) is at least 0.7 (vehicles) or 0.5 (pedestrians, signs, cyclists), compared in float;
/// - last frame's pairs that still can match are kept; the rest are matched by maximum total weight, a
///   pair's weight being round(IoU x 1e6) (the Hungarian method);
/// - a match whose ground truth was last matched to another track, and a match whose track was last matched
///   to a ground-truth object absent from this frame, is a mismatch each;
/// - an unmatched prediction is a false positive unless it overlaps a no-label zone; an unmatched ground-truth
///   box is a miss when its tracking difficulty is at most the level scored, and is not counted at all
///   otherwise;
/// - MOTA = 1 - (misses + FPs + mismatches) / gt, MOTP = the mean of 1 - IoU over matches; figures in
///   float, the cutoff of highest MOTA taken (the lowest on a tie), and none (every figure 0) when no
///   cutoff has a MOTA above 0.
///
/// Where the official tool's answer depends on its hash tables' iteration order (two assignments of exactly
/// the same total weight), this one takes the assignment its solver finds; the figures are otherwise the
/// official tool's to the bit of their float.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "mot3d/eval/hota.hpp"
#include "mot3d/eval/identity.hpp"
#include "mot3d/io/waymo.hpp"

namespace mot3d::eval {

inline constexpr int kWaymoScoreCutoffs = 101;
/// 4 object-type lines and 12 range lines, each at LEVEL_1 and LEVEL_2, in the official tool's order.
inline constexpr int kWaymoBreakdowns = 32;

/// Cutoff i of the official config: i * 0.01 as a float (1.0 for i = 100).
[[nodiscard]] float waymo_score_cutoff(int i) noexcept;

/// One box as the metrics read it. IDs are numbered within their context, ground truth and predictions
/// apart (WaymoContext keeps the strings).
struct WaymoEvalBox {
  double center_x = 0, center_y = 0, center_z = 0;
  double length = 0, width = 0, height = 0, heading = 0;
  float score = 1.0f;
  std::int32_t id = 0;
  io::WaymoType type = io::WaymoType::kUnknown;
  std::int8_t tracking_difficulty = 0;  ///< 0 unset, 1 LEVEL_1, 2 LEVEL_2
  bool overlap_with_nlz = false;

  /// The box, score, type, difficulty and zone flag of `o` (its ID, a string, left to the caller).
  [[nodiscard]] static WaymoEvalBox of(const io::WaymoObject& o) noexcept;
};

struct WaymoEvalFrame {
  std::int64_t timestamp_micros = 0;
  std::vector<WaymoEvalBox> ground_truth;  ///< in file order
  std::vector<WaymoEvalBox> predictions;   ///< in file order
};

struct WaymoContext {
  std::string name;
  std::vector<WaymoEvalFrame> frames;  ///< every timestamp of either side, ascending
  std::vector<std::string> ground_truth_ids, prediction_ids;
  std::int64_t ground_truth_boxes = 0, prediction_boxes = 0;
};

/// Gathers boxes as a reader streams them (any order: the frames are grouped by context and timestamp, as
/// the official tool groups them), keeping a compact copy and each ID once.
class WaymoEvalInput {
 public:
  void add_ground_truth(const io::WaymoObject& box);
  void add_prediction(const io::WaymoObject& box);
  /// The contexts by name, their frames by time.
  [[nodiscard]] std::vector<WaymoContext> finish() &&;

 private:
  struct Builder {
    WaymoContext context;
    std::unordered_map<std::int64_t, std::size_t> frame_of;
    std::unordered_map<std::string, std::int32_t> gt_id, pred_id;
  };
  void add(const io::WaymoObject& box, bool ground_truth);
  std::unordered_map<std::string, std::size_t> context_of_;
  std::vector<Builder> builders_;
};

/// One TrackingMeasurement: the counts of a breakdown line at one score cutoff, summed over contexts.
struct WaymoCounts {
  std::int64_t num_objects_gt = 0;  ///< ground truth counted (unmatched boxes above the level excluded)
  std::int64_t num_matches = 0, num_misses = 0, num_fps = 0, num_mismatches = 0;
  double matching_cost = 0.0;  ///< the sum of 1 - IoU over matches
};

/// One line of the official printout.
struct WaymoBreakdown {
  std::string name;  ///< "OBJECT_TYPE_TYPE_VEHICLE_LEVEL_1", "RANGE_TYPE_CYCLIST_[50, +inf)_LEVEL_2", ...
  io::WaymoType type = io::WaymoType::kUnknown;
  int range = -1;  ///< -1 for an object-type line, else 0 [0, 30), 1 [30, 50), 2 [50, inf)
  int level = 1;   ///< 1 or 2
  std::array<WaymoCounts, kWaymoScoreCutoffs> per_cutoff{};
  /// The official figures, at `cutoff` (-1, and every figure 0, when no cutoff has a MOTA above 0).
  int cutoff = -1;
  float mota = 0, motp = 0, miss = 0, mismatch = 0, fp = 0, score_cutoff = 0;
};

struct WaymoTrackingOptions {
  int threads = 1;  ///< contexts side by side; the figures do not depend on it
};

/// Scores the predictions against the ground truth, context by context. std::invalid_argument when a frame
/// holds two ground-truth boxes of one type with the same ID (the official tool aborts there).
[[nodiscard]] std::vector<WaymoBreakdown> evaluate_waymo_tracking(std::span<const WaymoContext> contexts,
                                                                  const WaymoTrackingOptions& options = {});

/// HOTA and IDF1 of one object type: what the official metrics do not give, on their terms. The
/// predictions are those the type's LEVEL_2 line scores at its chosen cutoff (all of them when it has
/// none), the first box of a repeated track ID in a frame kept; a prediction overlapping a no-label zone is
/// left out unless it overlaps a ground-truth box of its type by the type's IoU threshold. The similarity
/// is the metrics' 3D IoU; IDF1 counts a pair as one object at the type's threshold (0.7 vehicles, 0.5 the
/// others), HOTA at its alphas. Every ground-truth box of the type counts (LEVEL_2).
struct WaymoIdentityFigures {
  io::WaymoType type = io::WaymoType::kUnknown;
  float score_cutoff = 0.0f;
  std::int64_t ground_truth_boxes = 0, prediction_boxes = 0;
  HotaResult hota;
  IdentityResult identity;
};

/// The four types' figures, in Label.Type order. `breakdowns` is evaluate_waymo_tracking's answer on the
/// same contexts.
[[nodiscard]] std::vector<WaymoIdentityFigures> waymo_hota_idf1(std::span<const WaymoContext> contexts,
                                                                std::span<const WaymoBreakdown> breakdowns,
                                                                const WaymoTrackingOptions& options = {});

enum class WaymoErrorKind { kMiss, kFalsePositive, kMismatch };

/// One error a type's LEVEL_2 line counts, in the frame it is counted in.
struct WaymoError {
  std::size_t frame = 0;  ///< index into the context's frames
  WaymoErrorKind kind = WaymoErrorKind::kMiss;
  const WaymoEvalBox* box = nullptr;  ///< the missed ground-truth box, or the prediction (in the context given)
};

/// Where each type's own LEVEL_2 line counts its misses, false positives and mismatches in `context`, at
/// the line's chosen cutoff in `breakdowns` (evaluate_waymo_tracking's answer; cutoff 0.00 for a line that
/// has none): one entry a counted error, so that the entries of every context add up to the line's counts
/// (a match that is a mismatch twice, taken from another track and by a track whose object left, is two).
[[nodiscard]] std::vector<WaymoError> locate_waymo_errors(const WaymoContext& context,
                                                          std::span<const WaymoBreakdown> breakdowns);

/// The official tool's printout: an empty line, then a line a breakdown
/// ("NAME: [MOTA m] [MOTP p] [Miss x] [Mismatch y] [FP z]", floats as an ostream prints them).
[[nodiscard]] std::string waymo_official_printout(std::span<const WaymoBreakdown> breakdowns);

/// A float as std::ostream prints it by default (6 significant digits, %g).
[[nodiscard]] std::string ostream_float(float v);

}  // namespace mot3d::eval
