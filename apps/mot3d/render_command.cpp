// mot3d render: tracking results drawn frame by frame (bird's-eye view, camera image), PNG frames and a video.

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "commands.hpp"
#include "mot3d/pipeline/render_run.hpp"

namespace mot3d::cli {
namespace {

struct RenderArgs {
  std::string results, out, gt, calib, images, detections, seqmap;
  std::vector<std::string> sequences, classes;
  int size = 800, trail = 20, fps = 10, threads = 1, max_frames = 0;
  double range = 40.0, behind = 10.0, ahead = 70.0;
  bool no_video = false, quiet = false, no_errors = false;
  std::string mode = "3d", compat;
  std::optional<double> threshold, score_threshold;
  CLI::App* command = nullptr;
};

/// A progress bar on the terminal (standard error, only when it is a terminal).
void progress_bar(std::size_t done, std::size_t total) {
  if (total == 0 || isatty(STDERR_FILENO) == 0) return;
  constexpr int kWidth = 32;
  const int filled = static_cast<int>(kWidth * done / total);
  std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu frames", filled, "################################", kWidth - filled, "",
               done, total);
  if (done == total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

int run_render_command(const RenderArgs& a) {
  if (a.gt.empty()) {
    // These choose how the evaluation's errors are marked, which needs the ground truth.
    for (const char* option : {"--mode", "--threshold", "--compat", "--score-threshold", "--no-errors"}) {
      if (a.command->count(option) > 0) {
        throw std::invalid_argument(
            fmt::format("{} sets how errors are marked against the ground truth: give --gt", option));
      }
    }
  }
  RenderRequest r;
  r.results = a.results;
  r.out = a.out;
  if (!a.gt.empty()) r.gt = a.gt;
  if (!a.calib.empty()) r.calib = a.calib;
  if (!a.images.empty()) r.images = a.images;
  if (!a.detections.empty()) r.detections = a.detections;
  if (!a.seqmap.empty()) r.seqmap = a.seqmap;
  r.sequences = a.sequences;
  r.classes = a.classes;
  // The longer side of the view gets `size` pixels, the other its share: a metre is as wide as it is tall.
  const double wide = 2 * a.range, deep = a.ahead + a.behind;
  const int w = wide >= deep ? a.size : std::max(1, static_cast<int>(std::lround(a.size * wide / deep)));
  const int h = deep >= wide ? a.size : std::max(1, static_cast<int>(std::lround(a.size * deep / wide)));
  r.view = render::BevView{-a.range, a.range, -a.behind, a.ahead, w, h};
  r.trail = a.trail;
  r.max_frames = a.max_frames;
  r.fps = a.fps;
  r.video = !a.no_video;
  r.threads = a.threads;
  r.errors = !a.no_errors;
  r.eval.mode = a.mode == "2d"     ? eval::MatchMode::kIou2d
                : a.mode == "dist" ? eval::MatchMode::kDistance
                                   : eval::MatchMode::kIou3d;
  r.eval.threshold = a.threshold.value_or(eval::default_threshold(r.eval.mode));
  if (a.compat == "ab3dmot-2020") r.eval.compat = eval::Compat::kAb3dmot2020;
  r.score_threshold = a.score_threshold;
  if (!a.quiet) r.progress = progress_bar;
  const RenderSummary s = run_render(r);
  if (!a.quiet) {
    fmt::print("mot3d render: {} sequences, {} bird's-eye-view frames, {} camera frames, {:.2f} s\n", s.sequences,
               s.frames, s.camera_frames, s.seconds);
    if (!s.evaluated.empty()) {
      fmt::print("  errors     FP {}, FN {}, IDS {}, FRAG {} marked\n", s.errors_drawn[0], s.errors_drawn[1],
                 s.errors_drawn[2], s.errors_drawn[3]);
      for (const auto& [cls, m] : s.evaluated) {
        // No finite threshold: the class's pass keeps every track (no ground truth, or no track at all).
        const std::string at = std::isfinite(m.threshold) ? fmt::format("at score threshold {:.4f}", m.threshold)
                                                          : std::string("keeping every track");
        fmt::print("             {}: the evaluation counts FP {}, FN {}, IDS {}, FRAG {} {}\n", cls, m.FP, m.FN, m.IDS,
                   m.FRAG, at);
      }
    }
    if (s.videos > 0) fmt::print("  videos     {} (OUT/<seq>/bev.mp4)\n", s.videos);
    if (!s.video_note.empty()) fmt::print("  video      {}\n", s.video_note);
    fmt::print("  frames     {}/<seq>/bev/<frame>.png{}\n", a.out,
               s.camera_frames > 0 ? ", camera/ and combined/ (camera and bird's-eye view side by side)" : "");
  }
  return 0;
}

}  // namespace

Action add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Draw tracking results: bird's-eye view and camera frames, and a video");
  args->command = cmd;
  cmd->add_option("--results", args->results,
                  "Folder of KITTI tracking results <seq>.txt (or what `mot3d track --out` wrote)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out,-o", args->out, "Output folder: OUT/<seq>/bev/<frame>.png, camera/, combined/, bev.mp4")
      ->required();
  cmd->add_option("--gt", args->gt, "KITTI labels <seq>.txt (label_02): ground truth in dashed outline")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--calib", args->calib, "KITTI calib folder <seq>.txt (P2): needed for the camera view")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--images", args->images, "Camera images <seq>/<frame>.png (image_02): boxes drawn on them")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--detections", args->detections, "AB3DMOT detection files <seq>.txt: drawn thin and grey")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--seqmap", args->seqmap, "KITTI seqmap: its sequences and frame ranges")->check(CLI::ExistingFile);
  cmd->add_option("--sequences", args->sequences, "Only these sequences, comma separated")->delimiter(',');
  cmd->add_option("--classes", args->classes, "Only these classes, comma separated (default: all)")->delimiter(',');
  cmd->add_option("--size", args->size, "Bird's-eye view size in pixels (its longer side)")
      ->check(CLI::Range(100, 4096))
      ->capture_default_str();
  cmd->add_option("--range", args->range, "Bird's-eye view half width, metres")
      ->check(CLI::Range(5.0, 500.0))
      ->capture_default_str();
  cmd->add_option("--ahead", args->ahead, "Bird's-eye view extent ahead of the ego, metres")
      ->check(CLI::Range(5.0, 500.0))
      ->capture_default_str();
  cmd->add_option("--behind", args->behind, "Bird's-eye view extent behind the ego, metres")
      ->check(CLI::Range(0.0, 500.0))
      ->capture_default_str();
  cmd->add_option("--trail", args->trail, "Frames of each track's trail in the bird's-eye view")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  cmd->add_option("--max-frames", args->max_frames, "At most this many frames a sequence, from its first (0: all)")
      ->check(CLI::Range(0, 100000000))
      ->capture_default_str();
  cmd->add_option("--fps", args->fps, "Video frame rate")->check(CLI::Range(1, 240))->capture_default_str();
  cmd->add_flag("--no-video", args->no_video, "Write the frames only");
  cmd->add_flag("--no-errors", args->no_errors, "With --gt: do not mark the evaluation's errors");
  cmd->add_option("--mode", args->mode, "Error marking: the evaluation's matching, 3d, 2d or dist (as mot3d eval)")
      ->check(CLI::IsMember({"3d", "2d", "dist"}))
      ->capture_default_str();
  cmd->add_option("--threshold", args->threshold, "Error marking: the match threshold (default: the mode's)");
  cmd->add_option("--compat", args->compat, "Error marking: ab3dmot-2020 counts as AB3DMOT's script does")
      ->check(CLI::IsMember({"ab3dmot-2020"}));
  cmd->add_option("--score-threshold", args->score_threshold,
                  "Error marking: drop tracks whose mean score is below this (default: the best-MOTA threshold)");
  cmd->add_option("--threads,-j", args->threads, "Sequences drawn side by side; output is identical for any count")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing on success (no progress bar)");
  return [args] { return run_render_command(*args); };
}

}  // namespace mot3d::cli
