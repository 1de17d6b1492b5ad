// mot3d presets: lists the built-in presets and their per-class settings.

#include <fmt/format.h>

#include "commands.hpp"
#include "mot3d/io/config_yaml.hpp"

namespace mot3d::cli {

Preset resolve_preset(const std::string& preset_name, const std::string& config_path) {
  if (!config_path.empty()) return io::read_tracker_config(config_path);
  const Preset* p = find_preset(preset_name);
  if (p == nullptr) {
    std::string known;
    for (const Preset& k : builtin_presets()) known += fmt::format("{}{}", known.empty() ? "" : ", ", k.name);
    throw std::invalid_argument(fmt::format("unknown preset \"{}\" (known: {})", preset_name, known));
  }
  return *p;
}

Action add_presets_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("presets", "List the built-in tracker presets and their per-class settings");
  (void)cmd;
  return [] {
    for (const Preset& p : builtin_presets()) {
      fmt::print("{}  ({}): {}\n", p.name, p.dataset->name, p.description);
      for (const ClassConfig& c : p.classes) {
        const TrackerConfig& k = c.config;
        fmt::print("  {:<11} {:<8} {:>6} {:<9} min_hits {} max_age {}\n", c.object_class.name, to_string(k.metric),
                   k.threshold, to_string(k.algorithm), k.min_hits, k.max_age);
      }
    }
    return 0;
  };
}

}  // namespace mot3d::cli
