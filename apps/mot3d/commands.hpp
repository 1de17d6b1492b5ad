#pragma once
// The subcommands of the mot3d CLI: each file registers one on the app and runs it.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace mot3d::cli {

/// A registered subcommand: its CLI11 node and the action to run when it was chosen.
using Action = std::function<int()>;

/// --poses DIR, or --oxts DIR with --calib DIR: the ego's poses, one file a sequence (track and tune).
inline void add_pose_options(CLI::App& cmd, std::string& poses, std::string& oxts, std::string& calib) {
  auto* p = cmd.add_option("--poses", poses,
                           "Ego poses for ego-motion compensation: a folder of <seq>.txt, one line a frame, "
                           "`frame` then the 3x4 world_from_camera matrix row by row (docs/ego-motion.md); with "
                           "--format waymo a folder of <context>.txt, `timestamp_micros` then world_from_vehicle")
                ->check(CLI::ExistingDirectory);
  auto* o = cmd.add_option("--oxts", oxts, "Ego poses from KITTI oxts files (<seq>.txt); needs --calib")
                ->check(CLI::ExistingDirectory)
                ->excludes(p);
  cmd.add_option("--calib", calib, "KITTI calibration folder (<seq>.txt) for --oxts")
      ->check(CLI::ExistingDirectory)
      ->needs(o);
  o->needs("--calib");
}

Action add_track_command(CLI::App& app);
Action add_simulate_command(CLI::App& app);
Action add_demo_command(CLI::App& app);
Action add_presets_command(CLI::App& app);
Action add_eval_command(CLI::App& app);
Action add_render_command(CLI::App& app);
Action add_tune_command(CLI::App& app);
Action add_paper_command(CLI::App& app);
Action add_convert_command(CLI::App& app);

}  // namespace mot3d::cli
