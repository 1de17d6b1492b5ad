#include "mot3d/io/config_yaml.hpp"

#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "mot3d/io/parse_error.hpp"
#include "text_reader.hpp"

namespace mot3d::io {
namespace {

[[noreturn]] void fail_at(const std::string& file, const YAML::Node& node, const std::string& message) {
  const YAML::Mark m = node.Mark();
  throw ParseError(file, m.line >= 0 ? m.line + 1 : 0, m.column >= 0 ? m.column + 1 : 0, message);
}

template <typename T>
T scalar(const std::string& file, const YAML::Node& node, std::string_view key, std::string_view type) {
  if (!node.IsScalar()) fail_at(file, node, fmt::format("{} must be {}", key, type));
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    fail_at(file, node, fmt::format("{} must be {}, got \"{}\"", key, type, node.Scalar()));
  }
}

void apply_noise(const std::string& file, const YAML::Node& map, MotionNoise& n) {
  if (!map.IsMap()) fail_at(file, map, "noise must be a map");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    double* field = key == "initial_variance"            ? &n.initial_variance
                    : key == "initial_velocity_variance" ? &n.initial_velocity_variance
                    : key == "process_variance"          ? &n.process_variance
                    : key == "process_velocity_variance" ? &n.process_velocity_variance
                    : key == "measurement_variance"      ? &n.measurement_variance
                                                         : nullptr;
    if (field == nullptr) fail_at(file, kv.first, fmt::format("unknown noise field \"{}\"", key));
    *field = scalar<double>(file, kv.second, key, "a number");
  }
}

void apply_fields(const std::string& file, const YAML::Node& map, TrackerConfig& c) {
  if (!map.IsMap()) fail_at(file, map, "a class entry must be a map of fields");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (key == "metric") {
      const auto m = parse_affinity_metric(scalar<std::string>(file, v, key, "a metric name"));
      if (!m)
        fail_at(
            file, v,
            fmt::format("unknown metric \"{}\" (iou_3d, giou_3d, iou_bev, giou_bev, dist_3d, dist_bev, mahalanobis)",
                        v.Scalar()));
      c.metric = *m;
    } else if (key == "threshold") {
      c.threshold = scalar<double>(file, v, key, "a number");
    } else if (key == "algorithm") {
      const auto a = parse_match_algorithm(scalar<std::string>(file, v, key, "hungarian or greedy"));
      if (!a) fail_at(file, v, fmt::format("unknown algorithm \"{}\" (hungarian, greedy)", v.Scalar()));
      c.algorithm = *a;
    } else if (key == "min_hits") {
      c.min_hits = scalar<int>(file, v, key, "an integer");
    } else if (key == "max_age") {
      c.max_age = scalar<int>(file, v, key, "an integer");
    } else if (key == "orientation_correction") {
      c.orientation_correction = scalar<bool>(file, v, key, "true or false");
    } else if (key == "angular_velocity") {
      c.angular_velocity = scalar<bool>(file, v, key, "true or false");
    } else if (key == "noise") {
      apply_noise(file, v, c.noise);
    } else {
      fail_at(file, kv.first, fmt::format("unknown field \"{}\"", key));
    }
  }
}

}  // namespace

Preset parse_tracker_config(std::string_view yaml_text, const std::string& file_name) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw ParseError(file_name, e.mark.line + 1, e.mark.column + 1, e.msg);
  }
  if (!root.IsMap()) throw ParseError(file_name, 0, 0, "a tracker config must be a YAML map");
  Preset out;
  out.name = file_name;
  out.description = fmt::format("config {}", file_name);
  if (const YAML::Node p = root["preset"]) {
    const Preset* base = find_preset(scalar<std::string>(file_name, p, "preset", "a preset name"));
    if (base == nullptr) fail_at(file_name, p, fmt::format("unknown preset \"{}\"", p.Scalar()));
    out.dataset = base->dataset;
    out.classes = base->classes;
  }
  if (const YAML::Node d = root["dataset"]) {
    const Dataset* ds = find_dataset(scalar<std::string>(file_name, d, "dataset", "kitti or nuscenes"));
    if (ds == nullptr) fail_at(file_name, d, fmt::format("unknown dataset \"{}\" (kitti, nuscenes)", d.Scalar()));
    if (out.dataset != nullptr && out.dataset != ds) fail_at(file_name, d, "dataset differs from the preset's");
    out.dataset = ds;
  }
  if (out.dataset == nullptr) throw ParseError(file_name, 0, 0, "needs a preset or a dataset");
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key != "preset" && key != "dataset" && key != "default" && key != "classes") {
      fail_at(file_name, kv.first, fmt::format("unknown key \"{}\" (preset, dataset, default, classes)", key));
    }
  }
  const YAML::Node defaults = root["default"];
  const YAML::Node classes = root["classes"];
  if (classes && !classes.IsMap()) fail_at(file_name, classes, "classes must be a map from class name to fields");
  if (classes) {
    for (const auto& kv : classes) {
      const std::string name = kv.first.as<std::string>();
      const ObjectClass* oc = out.dataset->find(name);
      if (oc == nullptr)
        fail_at(file_name, kv.first, fmt::format("unknown class \"{}\" for dataset {}", name, out.dataset->name));
      if (out.find(name) == nullptr) out.classes.push_back(ClassConfig{*oc, TrackerConfig{}});
    }
  }
  for (ClassConfig& cc : out.classes) {
    if (defaults) apply_fields(file_name, defaults, cc.config);
    if (classes) {
      for (const auto& kv : classes) {
        if (iequals(kv.first.as<std::string>(), cc.object_class.name)) {
          apply_fields(file_name, kv.second, cc.config);
          try {
            validate(cc.config);
          } catch (const std::invalid_argument& e) {
            fail_at(file_name, kv.second, fmt::format("class {}: {}", cc.object_class.name, e.what()));
          }
        }
      }
    }
    try {
      validate(cc.config);
    } catch (const std::invalid_argument& e) {
      throw ParseError(file_name, 0, 0, fmt::format("class {}: {}", cc.object_class.name, e.what()));
    }
  }
  if (out.classes.empty()) throw ParseError(file_name, 0, 0, "configures no class");
  return out;
}

Preset read_tracker_config(const std::string& path) { return parse_tracker_config(detail::read_file(path), path); }

}  // namespace mot3d::io
