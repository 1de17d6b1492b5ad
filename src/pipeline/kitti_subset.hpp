#pragma once
// Sequences of KITTI-format data held in memory for repeated tracking and evaluation (mot3d tune, mot3d
// paper): their detections and ground truth read once, each configuration tracked and evaluated without
// touching the disk, with the figures `mot3d eval` prints for the same tracks.

#include <filesystem>
#include <string>
#include <vector>

#include "mot3d/eval/kitti_eval.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/track_sequences.hpp"

namespace mot3d::detail {

/// A set of sequences: their detections and their ground truth (no tracks), index for index.
struct KittiSubset {
  std::vector<SequenceDetections> detections;
  std::vector<eval::EvalSequence> truth;
  [[nodiscard]] std::vector<std::string> names() const;
  /// Every `step`-th sequence from the `first`-th.
  [[nodiscard]] KittiSubset pick(std::size_t first, std::size_t step) const;
};

/// The seqmap's sequences, in its order: the detections of `folders` and the labels `gt_dir/<seq>.txt`,
/// each sequence's frame count as the devkit counts it. io::ParseError for bad files.
[[nodiscard]] KittiSubset read_kitti_subset(const std::vector<std::filesystem::path>& folders,
                                            const Dataset& dataset,
                                            const std::filesystem::path& gt_dir,
                                            const std::vector<io::SeqmapEntry>& seqmap,
                                            int threads);

/// The tracks of every sequence of `subset` with `cc`, as `mot3d track` writes and `mot3d eval` reads them
/// (the text's six decimals included, so the figures are the CLI's).
[[nodiscard]] std::vector<std::vector<io::KittiObject>> track_rows(const ClassConfig& cc, const KittiSubset& subset);

/// The subset's ground truth with `rows` as its tracks, index for index.
[[nodiscard]] std::vector<eval::EvalSequence> with_tracks(std::vector<eval::EvalSequence> truth,
                                                          std::vector<std::vector<io::KittiObject>> rows);

}  // namespace mot3d::detail
