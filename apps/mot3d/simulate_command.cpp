// mot3d simulate: writes a synthetic scenario (ground truth and noisy detections).

#include <fmt/format.h>

#include "commands.hpp"
#include "mot3d/sim/nuscenes_scenario.hpp"
#include "mot3d/sim/scenario.hpp"
#include "mot3d/sim/waymo_scenario.hpp"

namespace mot3d::cli {

void add_scenario_options(CLI::App& cmd, sim::ScenarioOptions& o) {
  cmd.add_option("--seed", o.seed, "Random seed")->capture_default_str();
  cmd.add_option("--sequences", o.sequences, "Number of sequences")->check(CLI::Range(1, 10000))->capture_default_str();
  cmd.add_option("--frames", o.frames, "Frames per sequence (10 Hz)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd.add_option("--cars", o.cars, "Cars per sequence")->check(CLI::Range(0, 10000))->capture_default_str();
  cmd.add_option("--pedestrians", o.pedestrians, "Pedestrians per sequence (the crossing pairs' included)")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  cmd.add_option("--crossing-pairs", o.crossing_pairs,
                 "Pairs of pedestrians walking through each other (ID-switch traps), at most pedestrians / 2")
      ->check(CLI::Range(0, 5000))
      ->capture_default_str();
  cmd.add_option("--cyclists", o.cyclists, "Cyclists per sequence")->check(CLI::Range(0, 10000))->capture_default_str();
  cmd.add_option("--miss-rate", o.miss_rate, "Probability of missing a visible object")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd.add_option("--false-positives", o.false_positives_per_frame, "Mean false positives per frame")
      ->check(CLI::Range(0.0, 999.0))
      ->capture_default_str();
  cmd.add_option("--tiles", o.tiles,
                 "Copies of the road side by side (80 m apart in x) sharing the objects: scale --cars with it "
                 "to grow a scene at constant density")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
}

Action add_simulate_command(CLI::App& app) {
  auto opts = std::make_shared<sim::ScenarioOptions>();
  auto nusc = std::make_shared<sim::NuscenesScenarioOptions>();
  auto out = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("kitti");
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Generate a seeded synthetic scenario: KITTI labels and AB3DMOT detections, or a nuScenes dataset root");
  cmd->add_option("--out,-o", *out,
                  "Output folder (kitti: label_02/, detection/, seqmap.txt; nuscenes: v1.0-trainval/, maps/, "
                  "results_det.json; waymo: gt.bin, pred.bin, poses/)")
      ->required();
  cmd->add_option("--format", *format,
                  "kitti, or nuscenes: a dataset root in the official layout (the val split's scene names, at most "
                  "150 sequences, 40 key frames each unless --frames says) with its detections as a submission; or "
                  "waymo: contexts of Waymo Open Dataset labels (gt.bin), a simulated tracker's output (pred.bin) "
                  "and the ego poses (poses/), 40 frames each unless --frames says")
      ->check(CLI::IsMember({"kitti", "nuscenes", "waymo"}))
      ->capture_default_str();
  auto ego_speed = std::make_shared<double>(0.0);
  cmd->add_option("--ego-speed", *ego_speed,
                  "The ego's speed, m/s (kitti: default 0, a standing sensor; with a moving ego, poses/<seq>.txt "
                  "is written; nuscenes: along the road, default 1.5)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--ego-yaw-rate", opts->ego_yaw_rate, "kitti: the ego's yaw rate, rad/s, positive to the left")
      ->check(CLI::Range(-3.0, 3.0))
      ->capture_default_str();
  cmd->add_option("--parked-cars", opts->parked_cars, "Cars standing still along the kerbs, per sequence")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  add_scenario_options(*cmd, *opts);
  auto waymo = std::make_shared<sim::WaymoScenarioOptions>();
  cmd->add_option("--signs", waymo->signs, "waymo: signs per context")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  cmd->add_option("--id-switch-rate", waymo->id_switch_rate,
                  "waymo: the probability a frame that a simulated track takes a new ID")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--duplicate-rate", waymo->duplicate_rate,
                  "waymo: the probability that a box is output twice under its track ID")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--ghost-rate", waymo->ghost_rate,
                  "waymo: the probability that a box is output a second time nearby under another track ID")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--nlz-rate", waymo->nlz_rate, "waymo: the share of false positives inside no-label zones")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--level2-rate", waymo->level2_rate,
                  "waymo: the probability that a label is LEVEL_2 (at least one half beyond 50 m)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  return [opts, nusc, waymo, out, format, cmd, ego_speed] {
    if (*format == "waymo") {
      sim::WaymoScenarioOptions& w = *waymo;
      if (cmd->count("--seed") > 0) w.seed = opts->seed;
      if (cmd->count("--sequences") > 0) w.contexts = opts->sequences;
      if (cmd->count("--frames") > 0) w.frames = opts->frames;
      if (cmd->count("--cars") > 0) w.vehicles = opts->cars;
      if (cmd->count("--pedestrians") > 0) w.pedestrians = opts->pedestrians;
      if (cmd->count("--cyclists") > 0) w.cyclists = opts->cyclists;
      if (cmd->count("--miss-rate") > 0) w.miss_rate = opts->miss_rate;
      if (cmd->count("--false-positives") > 0) w.false_positives_per_frame = opts->false_positives_per_frame;
      if (cmd->count("--ego-speed") > 0) w.ego_speed_mps = *ego_speed;
      if (cmd->count("--ego-yaw-rate") > 0) w.ego_yaw_rate = opts->ego_yaw_rate;
      for (const char* unused : {"--crossing-pairs", "--tiles", "--parked-cars"}) {
        if (cmd->count(unused) > 0) throw std::invalid_argument(fmt::format("{} is not for --format waymo", unused));
      }
      const sim::WaymoScenarioSummary s = sim::write_waymo_scenario(w, *out);
      fmt::print("mot3d simulate: {} contexts, {} frames, {} labels, {} predicted boxes -> {}\n", s.contexts, s.frames,
                 s.ground_truth_boxes, s.prediction_boxes, *out);
      return 0;
    }
    for (const char* unused :
         {"--signs", "--id-switch-rate", "--duplicate-rate", "--ghost-rate", "--nlz-rate", "--level2-rate"}) {
      if (cmd->count(unused) > 0) throw std::invalid_argument(fmt::format("{} is for --format waymo", unused));
    }
    const bool nuscenes = *format == "nuscenes";
    if (nuscenes && cmd->count("--frames") == 0) opts->frames = 40;
    if (nuscenes && cmd->count("--ego-yaw-rate") > 0)
      throw std::invalid_argument("--ego-yaw-rate is for --format kitti (the nuScenes ego drives straight)");
    if (cmd->count("--ego-speed") > 0) (nuscenes ? nusc->ego_speed_mps : opts->ego_speed_mps) = *ego_speed;
    const std::vector<sim::SimulatedSequence> seqs = sim::simulate(*opts);
    if (nuscenes) {
      sim::write_nuscenes_scenario(seqs, *out, *nusc);
    } else {
      sim::write_scenario(seqs, *out);
    }
    std::size_t gt = 0, dets = 0;
    for (const auto& s : seqs) {
      gt += s.ground_truth.size();
      dets += s.detections.size();
    }
    fmt::print("mot3d simulate: {} {}, {} labelled objects, {} detections -> {}\n", seqs.size(),
               nuscenes ? "scenes" : "sequences", gt, dets, *out);
    return 0;
  };
}

}  // namespace mot3d::cli
