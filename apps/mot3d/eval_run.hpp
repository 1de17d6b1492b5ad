#pragma once
// The evaluation settings shared by `mot3d eval` and `mot3d demo`.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "mot3d/eval/evaluation.hpp"

namespace mot3d::cli {

struct EvalArgs {
  std::string gt, results, seqmap;
  std::vector<std::string> classes{"car", "pedestrian", "cyclist"};
  std::string mode = "3d";
  double threshold = 0.0;  // 0: the mode's default
  std::string compat;
  std::string json, curves, plots, ab3dmot_text, report;
  bool verbose = false;
  bool per_sequence = false;
  std::string protocol = "kitti";
};

void add_eval_options(CLI::App& cmd, EvalArgs& a);
eval::EvalOptions eval_options(const EvalArgs& a);
std::vector<eval::ClassEvaluation> run_evaluation(const EvalArgs& a, std::size_t* sequences);
void write_eval_outputs(const EvalArgs& a, const std::vector<eval::ClassEvaluation>& results, std::size_t sequences);

}  // namespace mot3d::cli
