#pragma once
/// \file
/// A sequence prepared for identity-aware metrics (HOTA, CLEAR MOT, Identity): per timestep the GT and
/// tracker IDs that take part and their similarity matrix, after TrackEval's KITTI preprocessing.

#include <cstdint>
#include <string>
#include <vector>

#include "mot3d/eval/kitti_eval.hpp"

namespace mot3d::eval {

/// One timestep's GT x tracker similarities, sparse: row i (GT i of the timestep) lists the tracker columns
/// of positive similarity, ascending; every other entry is 0. Memory follows the pairs that overlap, not
/// GT x tracker boxes.
struct SparseSimilarity {
  int rows = 0;
  int cols = 0;
  std::vector<int> row_begin{0};  ///< rows + 1 offsets into col and value
  std::vector<int> col;
  std::vector<double> value;  ///< in (0, 1]

  /// Entry (i, j): its value, or 0.
  [[nodiscard]] double operator()(int i, int j) const noexcept;
  /// Index of entry (i, j) in col/value, or -1 when it is 0.
  [[nodiscard]] int find(int i, int j) const noexcept;
  /// From a dense row-major rows x cols matrix (entries <= 0 dropped).
  [[nodiscard]] static SparseSimilarity from_dense(int rows, int cols, const std::vector<double>& dense);
};

/// One sequence after preprocessing. IDs are relabelled 0..num_gt_ids-1 and 0..num_tracker_ids-1.
/// Invariant: similarity[t] has gt_ids[t].size() rows and tracker_ids[t].size() columns, values in (0, 1].
struct MatchedSequence {
  std::string name;
  int num_timesteps = 0;
  int num_gt_ids = 0;
  int num_tracker_ids = 0;
  std::int64_t num_gt_dets = 0;
  std::int64_t num_tracker_dets = 0;
  std::vector<std::vector<int>> gt_ids;
  std::vector<std::vector<int>> tracker_ids;
  std::vector<SparseSimilarity> similarity;  ///< gt x tracker per timestep
};

/// TrackEval's distractor class for a KITTI class: van for car, person for pedestrian, none for cyclist.
[[nodiscard]] std::string trackeval_distractor(const EvalClass& cls);

/// The similarity threshold a mode's match uses: the IoU threshold, or (distance mode, where the similarity
/// is 1 - d / T) any positive similarity.
[[nodiscard]] double similarity_threshold(const EvalOptions& options) noexcept;

/// TrackEval's KITTI preprocessing (trackeval/datasets/kitti_2d_box.py), with the similarity of the mode
/// (image IoU, 3D IoU, or 1 - BEV distance / T): GT of the class and its distractor class, tracker rows of
/// the class only; tracker boxes matched (optimally, similarity >= the match threshold) to a distractor,
/// truncated (> 0) or occluded (> 2) GT are removed, as are unmatched ones 25 px tall or less or more than
/// half inside a DontCare region; then the distractor, truncated and occluded GT are removed. Timesteps run
/// over the seqmap's frames. Throws io::ParseError for duplicate IDs in one frame or frames out of range.
[[nodiscard]] MatchedSequence preprocess_kitti(const EvalSequence& seq,
                                               const EvalClass& cls,
                                               const EvalOptions& options);

}  // namespace mot3d::eval
