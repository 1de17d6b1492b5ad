#pragma once
// What `mot3d tune` searches on, whatever the dataset: a set of sequences read once, each candidate
// configuration tracked on them and scored with the evaluation `mot3d eval` runs for that format, in
// memory. KITTI scores sAMOTA and HOTA (tune_kitti.cpp), Waymo its MOTA at LEVEL_2 and HOTA
// (tune_waymo.cpp). Implementations are read-only after construction: score() is called from several
// threads at once.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mot3d/pipeline/tune.hpp"

namespace mot3d::detail {

class TuneData {
 public:
  virtual ~TuneData() = default;
  /// The sequences' names, in the order folds split them.
  [[nodiscard]] virtual std::vector<std::string> names() const = 0;
  /// Every `step`-th sequence from the `first`-th.
  [[nodiscard]] virtual std::unique_ptr<TuneData> pick(std::size_t first, std::size_t step) const = 0;
  /// The figures of one class (TuneScore::primary and hota, percent; objective left 0) with sequence i
  /// tracked by config_of_sequence[i] (one entry a sequence, all of the same class), every sequence
  /// evaluated together. A set holds at least one sequence (the readers refuse an empty one).
  [[nodiscard]] virtual TuneScore score(std::span<const ClassConfig* const> config_of_sequence) const = 0;

  /// The figures with every sequence tracked by `cc`.
  [[nodiscard]] TuneScore score(const ClassConfig& cc) const {
    const std::vector<const ClassConfig*> each(names().size(), &cc);
    return score(each);
  }
};

/// The seqmap's sequences of KITTI-format detection folders and labels (KittiSubset), poses attached.
[[nodiscard]] std::unique_ptr<TuneData> kitti_tune_data(const TuneRequest& request, const Preset& preset);

/// The contexts of a Waymo detections file and its ground truth (TuneRequest::format kWaymo).
[[nodiscard]] std::unique_ptr<TuneData> waymo_tune_data(const TuneRequest& request);

/// Sequence indices grouped by the config that tracks them (configs compared by address), in first-use order.
[[nodiscard]] std::vector<std::pair<const ClassConfig*, std::vector<std::size_t>>> group_by_config(
    std::span<const ClassConfig* const> config_of_sequence);

}  // namespace mot3d::detail
