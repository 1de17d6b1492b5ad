// mot3d tune: grid or coordinate search over tracker config fields on KITTI-format or Waymo data, with folds.

#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "mot3d/io/atomic_file.hpp"
#include "mot3d/pipeline/tune.hpp"

namespace mot3d::cli {
namespace {

struct TuneArgs {
  std::vector<std::string> detections;
  std::string format = "kitti", gt, seqmap, preset, config, out, search = "coordinate", objective = "mix", compat,
              baseline;
  std::vector<std::string> classes, params;
  double weight = 0.5;
  int rounds = 3, folds = 1, threads = 1;
  bool quiet = false;
  std::string poses, oxts, calib;
  CLI::App* command = nullptr;
};

std::string chosen_text(const TunedClass& c) {
  std::string s;
  for (const auto& [field, value] : c.chosen) s += fmt::format("{}{}={}", s.empty() ? "" : " ", field, value);
  return s;
}

int run_tune(const TuneArgs& a) {
  const bool waymo = a.format == "waymo";
  // What each format reads: KITTI folders, Waymo files.
  if (std::filesystem::is_directory(a.gt) == waymo) {
    throw std::invalid_argument(fmt::format("--gt {} must be {} with --format {}", a.gt,
                                            waymo ? "an Objects file" : "a label folder", a.format));
  }
  for (const std::string& d : a.detections) {
    if (std::filesystem::is_directory(d) == waymo) {
      throw std::invalid_argument(fmt::format("{} must be {} with --format {}", d,
                                              waymo ? "a detections Objects file" : "a detection folder", a.format));
    }
  }
  if (waymo) {
    for (const char* unused : {"--seqmap", "--oxts", "--calib", "--compat"}) {
      if (a.command->count(unused) > 0)
        throw std::invalid_argument(fmt::format("{} is not for --format waymo", unused));
    }
    if (a.objective == "samota") throw std::invalid_argument("--objective samota is for KITTI: Waymo's is mota");
  } else {
    if (a.seqmap.empty()) throw std::invalid_argument("--seqmap is required (the sequences to tune on)");
    if (a.objective == "mota") throw std::invalid_argument("--objective mota is for --format waymo: KITTI's is samota");
  }
  if (a.command->count("--weight") > 0 && a.objective != "mix") {
    throw std::invalid_argument(fmt::format("--weight weighs the mix objective; --objective {} has none", a.objective));
  }
  if ((a.objective == "margin") != !a.baseline.empty()) {
    throw std::invalid_argument(a.baseline.empty() ? "--objective margin is the margin over a baseline: give --baseline"
                                                   : "--baseline is the reference of --objective margin");
  }
  if (a.command->count("--rounds") > 0 && a.search == "grid") {
    throw std::invalid_argument("--rounds counts the coordinate search's passes; --search grid makes one");
  }
  {
    std::vector<std::filesystem::path> inputs(a.detections.begin(), a.detections.end());
    for (const std::string* p : {&a.gt, &a.seqmap, &a.config, &a.poses, &a.oxts, &a.calib}) {
      if (!p->empty()) inputs.emplace_back(*p);
    }
    io::refuse_overwriting_inputs("--out", a.out, inputs);
  }
  TuneRequest r;
  r.format = waymo ? TuneFormat::kWaymo : TuneFormat::kKitti;
  if (!a.poses.empty()) r.poses = a.poses;
  if (!a.oxts.empty()) r.oxts = a.oxts;
  if (!a.calib.empty()) r.calib = a.calib;
  r.detections.assign(a.detections.begin(), a.detections.end());
  r.ground_truth = a.gt;
  r.seqmap = a.seqmap;
  if (!a.config.empty()) {
    r.config = a.config;
  } else if (!a.preset.empty()) {
    r.preset = a.preset;
  }
  r.classes = a.classes;
  for (const std::string& p : a.params) r.parameters.push_back(parse_tune_parameter(p));
  r.search = a.search == "grid" ? TuneSearch::kGrid : TuneSearch::kCoordinate;
  r.rounds = a.rounds;
  r.primary_weight = a.objective == "samota" || a.objective == "mota" ? 1.0 : a.objective == "hota" ? 0.0 : a.weight;
  if (!a.baseline.empty()) r.baseline = a.baseline;
  r.folds = a.folds;
  r.threads = a.threads;
  if (!a.compat.empty()) r.compat = a.compat;
  if (!a.quiet) r.progress = [](const std::string& line) { fmt::print(stderr, "{}\n", line); };
  const TuneResult result = run_tuning(r);
  const std::string& primary = result.primary;
  const std::string objective =
      r.baseline ? fmt::format("the margin over {} on the worse of {} and HOTA", *r.baseline, primary)
                 : fmt::format("{:.2f} {} + {:.2f} HOTA", r.primary_weight, primary, 1.0 - r.primary_weight);
  const std::string scoring = waymo ? std::string("the official metrics' matching, HOTA in 3D")
                                    : fmt::format("3D IoU 0.25{}", r.compat ? ", compat " + *r.compat : "");
  std::string comment = fmt::format("mot3d tune: {} search, objective {} ({}), {} configurations in {:.1f} s", a.search,
                                    objective, scoring, result.evaluations, result.seconds);
  const auto figures = [&](const TuneScore& s) {
    return fmt::format("{} {:.2f} HOTA {:.2f}", primary, s.primary, s.hota);
  };
  for (const TunedClass& c : result.classes) {
    comment += fmt::format("\n{} on every sequence: {}  {}", c.name, chosen_text(c), figures(c.score));
    if (c.baseline) comment += fmt::format(" (baseline {}: {})", *r.baseline, figures(*c.baseline));
  }
  for (std::size_t f = 0; f < result.folds.size(); ++f) {
    for (const TunedClass& c : result.folds[f].classes) {
      comment += fmt::format("\n{} fold {} (tuned on {} sequences): {}  in fold {}", c.name, f + 1,
                             result.folds[f].tuned_on.size(), chosen_text(c), figures(c.score));
    }
  }
  for (std::size_t c = 0; c < result.out_of_fold.size(); ++c) {
    comment += fmt::format("\n{} out of fold (each half with the other half's parameters): {}", result.classes[c].name,
                           figures(result.out_of_fold[c]));
    if (c < result.baseline.size()) {
      comment += fmt::format(" (baseline {}: {})", *r.baseline, figures(result.baseline[c]));
    }
  }
  io::write_file_atomic(a.out, result.yaml(comment));
  if (!a.quiet) fmt::print("{}\n-> {}\n", comment, a.out);
  return 0;
}

}  // namespace

Action add_tune_command(CLI::App& app) {
  auto a = std::make_shared<TuneArgs>();
  CLI::App* cmd = app.add_subcommand(
      "tune",
      "Search tracker config fields for the best sAMOTA / HOTA on KITTI-format data (MOTA/L2 / HOTA on Waymo "
      "data), with folds over sequences");
  a->command = cmd;
  cmd->add_option("--format", a->format,
                  "kitti: AB3DMOT detection folders, a label folder and a seqmap; waymo: a detections Objects file, "
                  "the ground-truth Objects and every context")
      ->check(CLI::IsMember({"kitti", "waymo"}))
      ->capture_default_str();
  cmd->add_option("detections", a->detections,
                  "Detection folders (AB3DMOT format, <seq>.txt), or with --format waymo one serialized Objects")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--gt", a->gt, "KITTI label folder (<seq>.txt), or with --format waymo the ground-truth Objects")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--seqmap", a->seqmap,
                  "The sequences to tune on (folds split its even and odd entries); required for --format kitti")
      ->check(CLI::ExistingFile);
  auto* preset = cmd->add_option("--preset", a->preset, "Base preset (default kitti-2020, or waymo)");
  cmd->add_option("--config", a->config, "Base YAML config")->check(CLI::ExistingFile)->excludes(preset);
  cmd->add_option("--classes", a->classes, "Classes to tune, each on its own (default: all of the preset)")
      ->delimiter(',');
  cmd->add_option("--param,-p", a->params, "field=v1,v2,... (repeatable): a config field and the values to try")
      ->required();
  cmd->add_option("--search", a->search,
                  "coordinate: one field at a time, rounds until nothing changes; grid: "
                  "every combination")
      ->check(CLI::IsMember({"coordinate", "grid"}))
      ->capture_default_str();
  cmd->add_option("--rounds", a->rounds, "Coordinate search: passes over the fields at most")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--objective", a->objective,
                  "samota (mota with --format waymo), hota, mix: W sAMOTA + (1 - W) HOTA, or margin: the smaller of "
                  "sAMOTA and HOTA less the --baseline's on the same sequences")
      ->check(CLI::IsMember({"samota", "mota", "hota", "mix", "margin"}))
      ->capture_default_str();
  cmd->add_option("--baseline", a->baseline,
                  "The preset --objective margin is measured against (its config of each tuned class)");
  cmd->add_option("--weight", a->weight, "W of the mix objective")->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--folds", a->folds, "1, or 2: also tune on each half and score the other half (out of fold)")
      ->check(CLI::IsMember({1, 2}))
      ->capture_default_str();
  cmd->add_option("--threads,-j", a->threads, "Configurations evaluated side by side")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_option("--compat", a->compat, "Evaluate as ab3dmot-2020 does (see mot3d eval)")
      ->check(CLI::IsMember({"ab3dmot-2020"}));
  cmd->add_option("--out,-o", a->out, "The best config, as YAML for mot3d track --config")->required();
  add_pose_options(*cmd, a->poses, a->oxts, a->calib);
  cmd->add_flag("--quiet,-q", a->quiet, "Print nothing on success");
  return [a] { return run_tune(*a); };
}

}  // namespace mot3d::cli
