#pragma once
/// \file
/// The frame viewer of `mot3d eval --report`: a page a sequence to step through its frames in bird's-eye
/// view (tracks, ground truth, the evaluation's errors), with per-frame counts and a timeline of the frames
/// that hold errors. Plain HTML and a little JavaScript, no external resources: it works offline.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mot3d/eval/kitti_eval.hpp"

namespace mot3d::report {

/// A box as the viewer draws it: BEV footprint (x, z, l, w, yaw) and its ID and class.
struct ViewerBox {
  std::int64_t id = 0;
  double x = 0, z = 0, l = 0, w = 0, yaw = 0;
  std::string cls;
};

struct ViewerError {
  eval::ErrorKind kind = eval::ErrorKind::kMiss;
  ViewerBox box;
};

struct ViewerFrame {
  int frame = 0;
  std::vector<ViewerBox> tracks, ground_truth, detections;
  std::vector<ViewerError> errors;
};

/// One sequence's frames, every frame of its range (empty ones included).
struct SequenceView {
  std::string name;
  /// What the view shows, as HTML for the page's note (empty: a KITTI sequence's, x to the right and z
  /// forward, errors at each class's best-MOTA threshold).
  std::string about;
  bool has_detections = false;  ///< the detections layer was given (see add_detections)
  std::vector<ViewerFrame> frames;
};

/// The sequences' views from the evaluated data: the tracks and ground truth of the evaluated classes,
/// and each class's located errors (eval::locate_errors, as the table counts them), frame by frame.
[[nodiscard]] std::vector<SequenceView> build_views(const std::vector<eval::EvalSequence>& sequences,
                                                    const std::vector<eval::EvalClass>& classes,
                                                    const std::vector<eval::LocatedErrors>& errors);

/// Adds each sequence's AB3DMOT detections of the classes (`dir/<seq>.txt`, a missing file is a sequence
/// without detections) as the viewer's detections layer. io::ParseError for a bad file.
void add_detections(std::vector<SequenceView>& views,
                    const std::filesystem::path& dir,
                    const std::vector<eval::EvalClass>& classes);

/// The viewer page of one sequence (a whole HTML document). `title` heads it; `index` is the link back.
[[nodiscard]] std::string viewer_page(const SequenceView& view, const std::string& title, const std::string& index);

/// Writes `dir/sequences/<name>.html` for every view, atomically; returns their paths relative to `dir`.
std::vector<std::string> write_viewer_pages(const std::vector<SequenceView>& views,
                                            const std::filesystem::path& dir,
                                            const std::string& title);

}  // namespace mot3d::report
