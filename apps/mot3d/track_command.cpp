// mot3d track: runs the tracker over folders of AB3DMOT detection files.

#include <chrono>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/track_sequences.hpp"

namespace mot3d::cli {
namespace {

struct TrackArgs {
  std::vector<std::string> detections;
  std::string out;
  std::string preset = "kitti-2020";
  std::string config;
  std::vector<std::string> classes;
  std::string seqmap;
  int threads = 1;
  std::string json;
  bool quiet = false;
};

int run_track(const TrackArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const Preset preset = resolve_preset(a.preset, a.config);
  TrackRunOptions options;
  options.classes = select_classes(preset, a.classes);
  options.threads = a.threads;
  std::optional<std::vector<io::SeqmapEntry>> seqmap;
  if (!a.seqmap.empty()) seqmap = io::read_seqmap(a.seqmap);
  std::vector<std::filesystem::path> folders(a.detections.begin(), a.detections.end());
  const std::vector<SequenceDetections> sequences = read_detection_folders(folders, *preset.dataset, seqmap);

  const TrackRunResult result = track_sequences(sequences, options);
  write_kitti_results(result, options.classes, a.out);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double fps = result.tracking_seconds > 0 ? static_cast<double>(result.frames) / result.tracking_seconds : 0.0;

  std::string class_list;
  for (const ClassConfig& c : options.classes)
    class_list += fmt::format("{}{}", class_list.empty() ? "" : ",", c.object_class.name);
  if (!a.quiet) {
    fmt::print("mot3d track: preset {}, classes {}, {} thread{}\n", preset.name, class_list, a.threads,
               a.threads == 1 ? "" : "s");
    fmt::print("  sequences  {}\n  frames     {}\n  tracks     {}\n", result.sequences.size(), result.frames,
               result.tracks);
    fmt::print("  tracking   {:.4f} s, {:.0f} frames/s (tracking alone, no file I/O)\n", result.tracking_seconds, fps);
    fmt::print("  total      {:.4f} s (read, track, write)\n", total);
    fmt::print("  results    {}\n", (std::filesystem::path(a.out) / "data").string());
  }
  if (!a.json.empty()) {
    const nlohmann::json j = {{"sequences", result.sequences.size()},
                              {"frames", result.frames},
                              {"tracks", result.tracks},
                              {"tracking_seconds", result.tracking_seconds},
                              {"fps", fps},
                              {"total_seconds", total},
                              {"preset", preset.name},
                              {"classes", class_list},
                              {"threads", a.threads}};
    io::write_file_atomic(a.json, j.dump(2) + "\n");
  }
  return 0;
}

}  // namespace

Action add_track_command(CLI::App& app) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* cmd = app.add_subcommand("track", "Track folders of AB3DMOT detection files; write KITTI tracking results");
  cmd->add_option("detections", args->detections,
                  "Folder(s) of per-sequence detection files <seq>.txt (AB3DMOT format: frame,type,x1,y1,x2,y2,"
                  "score,h,w,l,x,y,z,rot_y,alpha); files of one sequence in several folders are merged")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out,-o", args->out, "Output folder: results go to OUT/data/<seq>.txt")->required();
  auto* preset =
      cmd->add_option("--preset", args->preset, "Tracker preset (see `mot3d presets`)")->capture_default_str();
  cmd->add_option("--config", args->config, "YAML tracker config (every field, per class)")
      ->check(CLI::ExistingFile)
      ->excludes(preset);
  cmd->add_option("--classes", args->classes, "Classes to track, comma separated (default: all of the preset)")
      ->delimiter(',');
  cmd->add_option("--seqmap", args->seqmap, "KITTI seqmap: track only its sequences, check frame ranges")
      ->check(CLI::ExistingFile);
  cmd->add_option("--threads,-j", args->threads, "Worker threads; output is identical for any count")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--json", args->json, "Write the run summary as JSON to this file");
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing on success");
  return [args] { return run_track(*args); };
}

}  // namespace mot3d::cli
