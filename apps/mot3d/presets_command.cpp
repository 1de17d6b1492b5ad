// mot3d presets: lists the built-in presets, or one preset or config, with every per-class setting.

#include <fmt/format.h>

#include "commands.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "mot3d/track/config_fields.hpp"

namespace mot3d::cli {
namespace {

void print_preset(const Preset& p, bool full) {
  fmt::print("{}  ({}): {}\n", p.name, p.dataset->name, p.description);
  fmt::print("  scores: {}\n", p.score_scale.empty() ? "any scale (no score rule)" : p.score_scale);
  for (const ClassConfig& c : p.classes) {
    const TrackerConfig& k = c.config;
    fmt::print("  {:<11} {:<11} {:>6} {:<9} min_hits {} max_age {}", c.object_class.name, to_string(k.metric),
               k.threshold, to_string(k.algorithm), k.min_hits, k.max_age);
    if (full) {
      // Every field of the config table, four to a line.
      std::size_t n = 0;
      for (const ConfigField& f : config_fields()) {
        fmt::print("{}{} {}", n % 4 == 0 ? "\n             " : "  ", f.name, config_field_text(k, f.name));
        ++n;
      }
      try {
        validate(k);
      } catch (const std::invalid_argument& e) {
        fmt::print("\n              (not usable: {})", e.what());
      }
    }
    fmt::print("\n");
  }
}

}  // namespace

Action add_presets_command(CLI::App& app) {
  auto preset = std::make_shared<std::string>();
  auto config = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "presets", "List the built-in tracker presets, or print every setting of one preset or config file");
  auto* p = cmd->add_option("--preset", *preset, "Print every setting of this preset");
  cmd->add_option("--config", *config, "Print every setting of this YAML config, as `mot3d track` resolves it")
      ->check(CLI::ExistingFile)
      ->excludes(p);
  return [preset, config] {
    if (!preset->empty() || !config->empty()) {
      print_preset(resolve_preset(preset->empty() ? std::nullopt : std::optional<std::string>(*preset),
                                  config->empty() ? std::nullopt : std::optional<std::filesystem::path>(*config)),
                   true);
      return 0;
    }
    for (const Preset& k : builtin_presets()) print_preset(k, false);
    return 0;
  };
}

}  // namespace mot3d::cli
