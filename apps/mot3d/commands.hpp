#pragma once
// The subcommands of the mot3d CLI: each file registers one on the app and runs it.

#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mot3d/track/presets.hpp"

namespace mot3d::cli {

/// A registered subcommand: its CLI11 node and the action to run when it was chosen.
using Action = std::function<int()>;

Action add_track_command(CLI::App& app);
Action add_simulate_command(CLI::App& app);
Action add_demo_command(CLI::App& app);
Action add_presets_command(CLI::App& app);
Action add_eval_command(CLI::App& app);

/// The classes to run: the preset's (or config's) classes, or the named subset in the named order.
/// Throws std::invalid_argument for a class the preset does not configure.
std::vector<ClassConfig> select_classes(const Preset& preset, const std::vector<std::string>& names);

/// The preset named by --preset, or the config read from --config (ParseError on a bad config).
Preset resolve_preset(const std::string& preset_name, const std::string& config_path);

}  // namespace mot3d::cli
