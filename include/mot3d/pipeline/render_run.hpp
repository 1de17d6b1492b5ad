#pragma once
/// \file
/// `mot3d render`: tracking results drawn frame by frame, in bird's-eye view always and on the camera image
/// where there is one, as PNG frames and a video.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mot3d/eval/kitti_eval.hpp"
#include "mot3d/render/projection.hpp"

namespace mot3d {

struct RenderRequest {
  std::filesystem::path results;                    ///< KITTI tracking results <seq>.txt (or a `mot3d track --out`)
  std::filesystem::path out;                        ///< OUT/<seq>/{bev,camera,combined}/<frame>.png, OUT/<seq>/bev.mp4
  std::optional<std::filesystem::path> gt;          ///< KITTI labels <seq>.txt: drawn in dashed outline
  std::optional<std::filesystem::path> calib;       ///< KITTI calib <seq>.txt (P2): needed for the camera view
  std::optional<std::filesystem::path> images;      ///< <seq>/<frame, 6 digits>.png camera images
  std::optional<std::filesystem::path> detections;  ///< AB3DMOT detection files <seq>.txt: drawn thin
  std::optional<std::filesystem::path> seqmap;      ///< sequences and frame ranges to draw
  std::vector<std::string> sequences;               ///< only these (default: every results file)
  std::vector<std::string> classes;                 ///< only these classes (default: all), any case
  render::BevView view;                             ///< the bird's-eye view's extent and size
  int max_frames = 0;                               ///< at most this many frames a sequence, from its first (0: all)
  int trail = 20;                                   ///< frames of each track's trail
  int fps = 10;                                     ///< video frame rate
  bool video = true;                                ///< encode OUT/<seq>/bev.mp4 when ffmpeg is installed
  /// With `gt`: mark the errors `mot3d eval` counts (eval::locate_errors, these options) at `score_threshold`,
  /// by default each class's best-MOTA threshold, as the evaluation table reports.
  bool errors = true;
  eval::EvalOptions eval;
  std::optional<double> score_threshold;
  int threads = 1;  ///< sequences drawn side by side
  /// Called after each frame drawn (frames done, frames in all), from the drawing threads, serialised.
  std::function<void(std::size_t, std::size_t)> progress;
};

/// The most frames one sequence's render draws when no max_frames is given: it draws every frame of its
/// span, empty ones too, so a results file with frames 0 and 10^8 would otherwise write 10^8 pictures.
inline constexpr int kMaxRenderedFrames = 100'000;

struct RenderSummary {
  std::size_t sequences = 0;
  std::size_t frames = 0;         ///< bird's-eye-view frames written
  std::size_t camera_frames = 0;  ///< camera (and side-by-side) frames written
  std::size_t videos = 0;
  std::string video_note;  ///< why no video was made, when none was (empty otherwise)
  /// Errors marked on the frames drawn, by kind (FP, FN, IDS, FRAG), and per class the evaluation's own
  /// counts over the same sequences (equal when every frame is drawn).
  std::array<std::int64_t, 4> errors_drawn{};
  std::vector<std::pair<std::string, eval::ClearMetrics>> evaluated;
  double seconds = 0.0;
};

/// Reads, checks and draws. io::ParseError for bad input files (naming file and line), std::invalid_argument
/// for inconsistent options (images without calib, a sequence not in the results), before anything is drawn.
RenderSummary run_render(const RenderRequest& request);

}  // namespace mot3d
