// mot3d track: runs the tracker over folders of AB3DMOT detection files.

#include <filesystem>

#include <fmt/format.h>

#include "commands.hpp"
#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/nuscenes.hpp"
#include "mot3d/pipeline/nuscenes_track.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "mot3d/pipeline/waymo_track.hpp"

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
  std::string association;
  std::string format = "kitti";
  std::string dataroot;
  std::string version = "v1.0-trainval";
  std::string split = "val";
  bool preset_given = false;
  std::string poses, oxts, calib, compat;
  CLI::App* command = nullptr;
};

void print_warnings(const TrackSummary& s) {
  for (const std::string& w : s.warnings) fmt::print(stderr, "mot3d track: warning: {}\n", w);
}

void print_summary(const TrackSummary& s, const std::string& results) {
  fmt::print("mot3d track: preset {}, classes {}, {} thread{}\n", s.preset, s.class_list(), s.threads,
             s.threads == 1 ? "" : "s");
  fmt::print("  sequences  {}\n  frames     {}\n  tracks     {}\n", s.result.sequences.size(), s.result.frames,
             s.result.tracks);
  fmt::print("  tracking   {:.4f} s, {:.0f} frames/s (tracking alone, no file I/O)\n", s.result.tracking_seconds,
             s.fps());
  fmt::print("  total      {:.4f} s (read, track, write)\n", s.total_seconds);
  fmt::print("  results    {}\n", results);
}

/// Every file and folder the run reads, so that --json cannot name one of them.
std::vector<std::filesystem::path> inputs_of(const TrackArgs& a) {
  std::vector<std::filesystem::path> out(a.detections.begin(), a.detections.end());
  for (const std::string* p : {&a.config, &a.seqmap, &a.poses, &a.oxts, &a.calib, &a.dataroot}) {
    if (!p->empty()) out.emplace_back(*p);
  }
  if (!a.dataroot.empty()) {
    for (auto& t : io::nuscenes_table_paths(a.dataroot, a.version)) out.push_back(std::move(t));
  }
  out.emplace_back(a.out);
  return out;
}

/// The fields every dataset's request shares (a preset only when given: each dataset has its default).
template <typename Request>
void set_shared_fields(Request& r, const TrackArgs& a) {
  r.out = a.out;
  if (!a.config.empty()) {
    r.config = a.config;
  } else if (a.preset_given) {
    r.preset = a.preset;
  }
  r.classes = a.classes;
  r.threads = a.threads;
  if (!a.association.empty()) r.association = parse_association(a.association);
}

/// Warnings, the summary (unless --quiet) and --json.
int report(const TrackSummary& s, const TrackArgs& a, const std::string& results) {
  print_warnings(s);
  if (!a.quiet) print_summary(s, results);
  if (!a.json.empty()) io::write_file_atomic(a.json, s.to_json());
  return 0;
}

int run_nuscenes_track(const TrackArgs& a) {
  if (a.dataroot.empty()) throw std::invalid_argument("--format nuscenes needs --dataroot");
  if (!a.poses.empty() || !a.oxts.empty()) {
    throw std::invalid_argument("--format nuscenes tracks in the global frame: --poses and --oxts do not apply");
  }
  if (a.detections.size() != 1) {
    throw std::invalid_argument("--format nuscenes takes one detection submission (results_nusc.json)");
  }
  if (!a.seqmap.empty())
    throw std::invalid_argument("--seqmap is for --format kitti (--split chooses nuScenes scenes)");
  if (!a.compat.empty()) throw std::invalid_argument("--compat ab3dmot-2022 is for --format kitti");
  NuscenesTrackRequest r;
  r.dataroot = a.dataroot;
  r.version = a.version;
  r.split = a.split;
  r.detections = a.detections.front();
  set_shared_fields(r, a);
  return report(run_nuscenes_tracking(r), a, a.out);
}

int run_waymo_track(const TrackArgs& a) {
  for (const char* unused : {"--dataroot", "--version", "--split", "--seqmap", "--oxts", "--calib", "--compat"}) {
    if (a.command->count(unused) > 0) throw std::invalid_argument(fmt::format("{} is not for --format waymo", unused));
  }
  if (a.detections.size() != 1) {
    throw std::invalid_argument("--format waymo takes one detection file (a serialized Objects)");
  }
  WaymoTrackRequest r;
  r.detections = a.detections.front();
  if (!a.poses.empty()) r.poses = a.poses;
  set_shared_fields(r, a);
  return report(run_waymo_tracking(r), a, a.out);
}

int run_track(const TrackArgs& a) {
  if (!a.json.empty()) io::refuse_overwriting_inputs("--json", a.json, inputs_of(a));
  if (a.format == "nuscenes") return run_nuscenes_track(a);
  if (a.format == "waymo") return run_waymo_track(a);
  for (const char* unused : {"--dataroot", "--version", "--split"}) {
    if (a.command->count(unused) > 0) throw std::invalid_argument(fmt::format("{} is for --format nuscenes", unused));
  }
  TrackRequest r;
  r.detections.assign(a.detections.begin(), a.detections.end());
  r.out = a.out;
  if (!a.config.empty()) {
    r.config = a.config;
  } else {
    r.preset = a.preset;
  }
  r.classes = a.classes;
  if (!a.seqmap.empty()) r.seqmap = a.seqmap;
  r.threads = a.threads;
  if (!a.association.empty()) r.association = parse_association(a.association);
  if (!a.poses.empty()) r.poses = a.poses;
  if (!a.oxts.empty()) r.oxts = a.oxts;
  if (!a.calib.empty()) r.calib = a.calib;
  if (!a.compat.empty()) r.compat = a.compat;
  return report(run_tracking(r), a, (std::filesystem::path(a.out) / "data").string());
}

}  // namespace

Action add_track_command(CLI::App& app) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* cmd = app.add_subcommand("track", "Track folders of AB3DMOT detection files; write KITTI tracking results");
  args->command = cmd;
  cmd->add_option("detections", args->detections,
                  "kitti: folder(s) of per-sequence detection files <seq>.txt (AB3DMOT format: frame,type,x1,y1,"
                  "x2,y2,score,h,w,l,x,y,z,rot_y,alpha); files of one sequence in several folders are merged. "
                  "nuscenes: the detection submission (results_nusc.json). waymo: the detections (a serialized "
                  "Objects, boxes in each frame's vehicle frame)")
      ->required();
  cmd->add_option("--out,-o", args->out,
                  "kitti: output folder, results go to OUT/data/<seq>.txt; nuscenes: the tracking submission (JSON); "
                  "waymo: the tracks (a serialized Objects with track IDs)")
      ->required();
  cmd->add_option("--format", args->format,
                  "kitti (AB3DMOT detection files in, KITTI results out), nuscenes (a dataset root and a "
                  "detection submission in, a tracking submission out) or waymo (Objects in and out; --poses: a "
                  "folder of <context>.txt, the tracks then follow the ego)")
      ->check(CLI::IsMember({"kitti", "nuscenes", "waymo"}))
      ->capture_default_str();
  cmd->add_option("--dataroot", args->dataroot, "nuscenes: the dataset root (holding VERSION/*.json)");
  cmd->add_option("--version", args->version, "nuscenes: the dataset version")->capture_default_str();
  cmd->add_option("--split", args->split, "nuscenes: the split to track (train, val, test, mini_train, mini_val)")
      ->capture_default_str();
  auto* preset = cmd->add_option("--preset", args->preset,
                                 "Tracker preset (see `mot3d presets`; default kitti-2020, nuscenes-2022 for nuscenes, "
                                 "waymo for waymo)")
                     ->capture_default_str();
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
  cmd->add_option("--association", args->association,
                  "sparse (default): candidate pairs from a BEV grid; dense: every detection against every track "
                  "(AB3DMOT's way, for comparison). Both give the same tracks")
      ->check(CLI::IsMember({"sparse", "dense"}));
  add_pose_options(*cmd, args->poses, args->oxts, args->calib);
  cmd->add_option("--compat", args->compat,
                  "ab3dmot-2022: the AB3DMOT 2022 release's frame range (every frame of the sequence), ID order "
                  "(class by class) and, with --oxts, its ego compensation (centre only, not rigid); "
                  "see docs/reproducing-ab3dmot.md")
      ->check(CLI::IsMember({"ab3dmot-2022"}));
  cmd->add_option("--json", args->json, "Write the run summary as JSON to this file");
  cmd->add_flag("--quiet,-q", args->quiet, "Print nothing on success");
  return [args, preset] {
    args->preset_given = preset->count() > 0;
    return run_track(*args);
  };
}

}  // namespace mot3d::cli
