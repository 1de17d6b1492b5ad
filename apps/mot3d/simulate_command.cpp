// mot3d simulate: writes a synthetic scenario (ground truth and noisy detections).

#include <fmt/format.h>

#include "commands.hpp"
#include "mot3d/sim/scenario.hpp"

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
  auto out = std::make_shared<std::string>();
  CLI::App* cmd =
      app.add_subcommand("simulate", "Generate a seeded synthetic scenario: KITTI labels and AB3DMOT detections");
  cmd->add_option("--out,-o", *out, "Output folder (label_02/, detection/, seqmap.txt)")->required();
  add_scenario_options(*cmd, *opts);
  return [opts, out] {
    const std::vector<sim::SimulatedSequence> seqs = sim::simulate(*opts);
    sim::write_scenario(seqs, *out);
    std::size_t gt = 0, dets = 0;
    for (const auto& s : seqs) {
      gt += s.ground_truth.size();
      dets += s.detections.size();
    }
    fmt::print("mot3d simulate: {} sequences, {} labelled objects, {} detections -> {}\n", seqs.size(), gt, dets, *out);
    return 0;
  };
}

}  // namespace mot3d::cli
