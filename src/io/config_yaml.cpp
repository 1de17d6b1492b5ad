#include "mot3d/io/config_yaml.hpp"

#include <stdexcept>
#include <vector>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "mot3d/io/parse_error.hpp"
#include "mot3d/track/config_fields.hpp"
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

/// Sets every field of `map` through the config field table; a nested map (noise) sets its fields under
/// its name (`noise.process_variance`).
void apply_fields(const std::string& file, const YAML::Node& map, TrackerConfig& c, std::string_view prefix = {}) {
  if (!map.IsMap()) {
    fail_at(file, map,
            prefix.empty() ? "a class entry must be a map of fields"
                           : fmt::format("{} must be a map", prefix.substr(0, prefix.size() - 1)));
  }
  for (const auto& kv : map) {
    const std::string key = key_of(file, kv.first);
    const YAML::Node& v = kv.second;
    const std::string name = fmt::format("{}{}", prefix, key);
    if (prefix.empty() && key == "noise") {
      apply_fields(file, v, c, "noise.");
      continue;
    }
    if (find_config_field(name) == nullptr) {
      fail_at(
          file, kv.first,
          prefix.empty() ? fmt::format("unknown field \"{}\"", key) : fmt::format("unknown noise field \"{}\"", key));
    }
    if (!v.IsScalar()) {
      fail_at(file, v, fmt::format("{} must be {}", key, find_config_field(name)->type));
    }
    const std::string error = set_config_field(c, name, v.Scalar());
    if (!error.empty()) fail_at(file, v, prefix.empty() ? error : error.substr(prefix.size()));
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
    out.score_scale = base->score_scale;
  }
  if (const YAML::Node d = root["dataset"]) {
    const Dataset* ds = find_dataset(scalar<std::string>(file_name, d, "dataset", "kitti, nuscenes or waymo"));
    if (ds == nullptr) {
      fail_at(file_name, d, fmt::format("unknown dataset \"{}\" (kitti, nuscenes, waymo)", d.Scalar()));
    }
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
