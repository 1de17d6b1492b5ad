// mot3d: 3D multi-object tracking and evaluation from the command line.

#include <cstdio>
#include <exception>
#include <stdexcept>

#include <fmt/format.h>

#include "commands.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d::cli {

std::vector<ClassConfig> select_classes(const Preset& preset, const std::vector<std::string>& names) {
  if (names.empty()) return preset.classes;
  std::vector<ClassConfig> out;
  for (const std::string& n : names) {
    const ClassConfig* c = preset.find(n);
    if (c == nullptr) {
      std::string known;
      for (const ClassConfig& k : preset.classes)
        known += fmt::format("{}{}", known.empty() ? "" : ", ", k.object_class.name);
      throw std::invalid_argument(
          fmt::format("class \"{}\" is not configured by {} (it has: {})", n, preset.name, known));
    }
    for (const ClassConfig& o : out) {
      if (o.object_class.id == c->object_class.id)
        throw std::invalid_argument(fmt::format("class \"{}\" given twice", n));
    }
    out.push_back(*c);
  }
  return out;
}

}  // namespace mot3d::cli

int main(int argc, char** argv) {
  using namespace mot3d;
  CLI::App app{"mot3d: real-time 3D multi-object tracking (AB3DMOT) and 3D MOT evaluation", "mot3d"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mot3d 0.1.0");
  const cli::Action track = cli::add_track_command(app);
  const cli::Action simulate = cli::add_simulate_command(app);
  const cli::Action demo = cli::add_demo_command(app);
  const cli::Action presets = cli::add_presets_command(app);
  const cli::Action evaluate = cli::add_eval_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (app.got_subcommand("track")) return track();
    if (app.got_subcommand("simulate")) return simulate();
    if (app.got_subcommand("demo")) return demo();
    if (app.got_subcommand("presets")) return presets();
    if (app.got_subcommand("eval")) return evaluate();
  } catch (const io::ParseError& e) {
    fmt::print(stderr, "mot3d: error: {}\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "mot3d: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "mot3d: error: {}\n", e.what());
    return 1;
  }
  return 2;
}
