// mot3d convert: a dataset's released files into the formats mot3d and the official metrics read.

#include <memory>

#include <fmt/format.h>

#include "commands.hpp"
#include "mot3d/pipeline/waymo_convert.hpp"

namespace mot3d::cli {
namespace {

struct ConvertArgs {
  std::string format;
  std::vector<std::string> inputs;
  std::string out, poses;
  bool quiet = false;
};

int run_convert_command(const ConvertArgs& a) {
  WaymoConvertRequest r;
  for (const std::string& p : a.inputs) r.tfrecords.emplace_back(p);
  r.out = a.out;
  if (!a.poses.empty()) r.poses = a.poses;
  const WaymoConvertSummary s = convert_waymo_tfrecords(r);
  if (!a.quiet) {
    fmt::print("mot3d convert: {} file{}, {} contexts, {} frames, {} ground-truth boxes -> {}{}\n", s.files,
               s.files == 1 ? "" : "s", s.contexts, s.frames, s.boxes, a.out,
               a.poses.empty() ? "" : fmt::format(", poses in {}", a.poses));
  }
  return 0;
}

}  // namespace

Action add_convert_command(CLI::App& app) {
  auto a = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand(
      "convert",
      "Convert a dataset's released files: --format waymo reads Waymo Open Dataset segments (TFRecord files of "
      "Frame records; no TensorFlow) into a ground-truth Objects file, as the official metrics read it, and "
      "one ego-pose file a context");
  cmd->add_option("--format", a->format, "The dataset: waymo")->required()->check(CLI::IsMember({"waymo"}));
  cmd->add_option("inputs", a->inputs, "Segment files (*.tfrecord)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", a->out, "The ground truth to write: one serialized waymo.open_dataset.Objects")->required();
  cmd->add_option("--poses", a->poses,
                  "A folder for the ego poses: <context_name>.txt, one line a frame, its timestamp (us) then the 3x4 "
                  "world-from-vehicle matrix row by row");
  cmd->add_flag("-q,--quiet", a->quiet, "Print nothing on success");
  return [a] { return run_convert_command(*a); };
}

}  // namespace mot3d::cli
