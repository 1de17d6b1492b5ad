#include "mot3d/io/config_yaml.hpp"

#include <stdexcept>
#include <vector>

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

/// A map key as a string; keys must be plain scalars (a list or map as a key is bad input).
std::string key_of(const std::string& file, const YAML::Node& key) {
  if (!key.IsScalar()) fail_at(file, key, "a key must be a plain name, not a list or a map");
  return key.Scalar();
}

/// Refuses duplicate keys (YAML forbids them; yaml-cpp keeps both and which one wins differs by level)
/// and non-scalar keys, in every map of the document. `fold_case`: keys that differ only in case count as
/// the same (class names).
void check_keys(const std::string& file, const YAML::Node& node, bool fold_case = false) {
  if (node.IsMap()) {
    std::vector<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = key_of(file, kv.first);
      for (const std::string& s : seen) {
        if (fold_case ? iequals(s, key) : s == key) fail_at(file, kv.first, fmt::format("duplicate key \"{}\"", key));
      }
      seen.push_back(key);
      check_keys(file, kv.second, key == "classes");
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) check_keys(file, item);
  }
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
    const std::string key = key_of(file, kv.first);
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
    const std::string key = key_of(file, kv.first);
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

namespace {

ConfigSource source_of(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  return {file, m.line >= 0 ? m.line + 1 : 0, m.column >= 0 ? m.column + 1 : 0};
}

Preset parse_document(const YAML::Node& root, const std::string& file_name) {
  if (!root.IsMap()) throw ParseError(file_name, 0, 0, "a tracker config must be a YAML map");
  check_keys(file_name, root);
  Preset out;
  out.name = file_name;
  out.description = fmt::format("config {}", file_name);
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (key != "preset" && key != "dataset" && key != "default" && key != "classes") {
      fail_at(file_name, kv.first, fmt::format("unknown key \"{}\" (preset, dataset, default, classes)", key));
    }
  }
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
  const YAML::Node defaults = root["default"];
  const YAML::Node classes = root["classes"];
  if (classes && !classes.IsMap()) fail_at(file_name, classes, "classes must be a map from class name to fields");
  if (classes) {
    for (const auto& kv : classes) {
      const std::string name = kv.first.Scalar();
      const ObjectClass* oc = out.dataset->find(name);
      if (oc == nullptr)
        fail_at(file_name, kv.first, fmt::format("unknown class \"{}\" for dataset {}", name, out.dataset->name));
      if (out.find(name) == nullptr) out.classes.push_back(ClassConfig{*oc, TrackerConfig{}, {}});
    }
  }
  // Fields are applied now; each class is validated when it is used (pipeline/track_run.hpp), so a class a
  // run does not track cannot stop it. `source` remembers the entry that set the class last.
  for (ClassConfig& cc : out.classes) {
    if (defaults) {
      apply_fields(file_name, defaults, cc.config);
      cc.source = source_of(file_name, defaults);
    }
    if (classes) {
      for (const auto& kv : classes) {
        if (!iequals(kv.first.Scalar(), cc.object_class.name)) continue;
        apply_fields(file_name, kv.second, cc.config);
        cc.source = source_of(file_name, kv.second);
      }
    }
    if (cc.source.file.empty()) cc.source = {file_name, 0, 0};
  }
  if (out.classes.empty()) throw ParseError(file_name, 0, 0, "configures no class");
  return out;
}

}  // namespace

Preset parse_tracker_config(std::string_view yaml_text, const std::string& file_name) {
  try {
    return parse_document(YAML::Load(std::string(yaml_text)), file_name);
  } catch (const YAML::Exception& e) {  // yaml-cpp's own errors (syntax, conversions) with their position
    throw ParseError(file_name, e.mark.line >= 0 ? e.mark.line + 1 : 0, e.mark.column >= 0 ? e.mark.column + 1 : 0,
                     e.msg);
  }
}

Preset read_tracker_config(const std::string& path) { return parse_tracker_config(detail::read_file(path), path); }

}  // namespace mot3d::io
