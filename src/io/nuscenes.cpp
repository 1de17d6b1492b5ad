#include "mot3d/io/nuscenes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <unordered_set>

#include <fmt/format.h>

#include "json_input.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d::io {

// ---- splits (nuscenes_splits.cpp) ------------------------------------------------------------------
namespace detail {
std::span<const std::uint16_t> nuscenes_split_numbers(std::string_view split) noexcept;
}  // namespace detail

namespace {

using detail::JsonFile;
using simdjson::ondemand::object;
using simdjson::ondemand::value;

/// The value of `key` in a record when it has one. A lookup that fails otherwise than by the field's
/// absence leaves simdjson's iterator unusable, so it ends the read.
bool optional_field(JsonFile& file, object& record, std::size_t k, std::string_view key, value& out) {
  const auto error = record.find_field_unordered(key).get(out);
  if (error == simdjson::SUCCESS) return true;
  if (error != simdjson::NO_SUCH_FIELD) {
    file.fail(fmt::format("record {}: reading '{}': {}", k, key, simdjson::error_message(error)));
  }
  return false;
}

/// The value of `key` in a record; ParseError naming the record and the field when it is missing.
value field(JsonFile& file, object& record, std::size_t k, std::string_view key) {
  value v;
  if (!optional_field(file, record, k, key, v)) file.fail(fmt::format("record {}: missing field '{}'", k, key));
  return v;
}

// Readers of a value already found (read_fields hands them out).
std::string_view string_value(JsonFile& file, value v, std::size_t k, std::string_view key) {
  std::string_view s;
  if (v.get_string().get(s) != simdjson::SUCCESS) file.fail(fmt::format("record {}: '{}' must be a string", k, key));
  return s;
}

std::int64_t int_value(JsonFile& file, value v, std::size_t k, std::string_view key) {
  std::int64_t x = 0;
  if (v.get_int64().get(x) != simdjson::SUCCESS) file.fail(fmt::format("record {}: '{}' must be an integer", k, key));
  return x;
}

/// A quaternion (w, x, y, z) within `tolerance` of unit length, normalised.
Eigen::Quaterniond quaternion_value(JsonFile& file, value v, std::size_t k, std::string_view key, double tolerance) {
  const auto q = detail::number_array<4>(file, v, {"record", k, key});
  const Eigen::Quaterniond out(q[0], q[1], q[2], q[3]);
  const double norm = out.norm();
  if (!(std::abs(norm - 1.0) <= tolerance)) {
    file.fail(fmt::format("record {}: '{}' is not a unit quaternion (norm {})", k, key, norm));
  }
  return out.normalized();
}

Eigen::Vector3d vector3_value(JsonFile& file, value v, std::size_t k, std::string_view key) {
  const auto a = detail::number_array<3>(file, v, {"record", k, key});
  return {a[0], a[1], a[2]};
}

Eigen::Vector3d size_value(JsonFile& file, value v, std::size_t k, std::string_view key) {
  const Eigen::Vector3d s = vector3_value(file, v, k, key);
  if ((s.array() < 0.0).any()) file.fail(fmt::format("record {}: '{}' has a negative size", k, key));
  return s;
}

std::string string_field(JsonFile& file, object& record, std::size_t k, std::string_view key) {
  return std::string(string_value(file, field(file, record, k, key), k, key));
}

std::int64_t int_field(JsonFile& file, object& record, std::size_t k, std::string_view key) {
  return int_value(file, field(file, record, k, key), k, key);
}

bool bool_field(JsonFile& file, object& record, std::size_t k, std::string_view key) {
  value v = field(file, record, k, key);
  bool x = false;
  if (v.get_bool().get(x) != simdjson::SUCCESS) file.fail(fmt::format("record {}: '{}' must be true or false", k, key));
  return x;
}

Eigen::Quaterniond quaternion_field(
    JsonFile& file, object& record, std::size_t k, std::string_view key, double tolerance) {
  return quaternion_value(file, field(file, record, k, key), k, key, tolerance);
}

Eigen::Vector3d vector3_field(JsonFile& file, object& record, std::size_t k, std::string_view key) {
  return vector3_value(file, field(file, record, k, key), k, key);
}

/// ParseError naming the first of `keys` whose bit is not in `given`.
void require_fields(JsonFile& file,
                    std::span<const std::string_view> keys,
                    std::uint64_t required,
                    std::uint64_t given,
                    std::string_view kind,
                    std::size_t k) {
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if ((required >> i & 1U) != 0 && (given >> i & 1U) == 0) {
      file.fail(fmt::format("{} {}: missing field '{}'", kind, k, keys[i]));
    }
  }
}

/// Calls fn(record, k) for every record of a table (a JSON array of objects). simdjson's own errors
/// (malformed JSON, a wrong type) come out as ParseError at the parser's position.
template <bool check_keys = true, typename Fn>
void for_each_record(JsonFile& file, Fn&& fn) {
  std::size_t k = 0;
  try {
    const auto records_of = [&](simdjson::ondemand::document& doc) {
      simdjson::ondemand::array records;
      if (const auto error = doc.get_array().get(records); error != simdjson::SUCCESS) {
        file.fail(fmt::format("not a JSON array of records: {}", simdjson::error_message(error)));
      }
      for (auto element : records) {
        object record;
        if (element.get_object().get(record) != simdjson::SUCCESS)
          file.fail(fmt::format("record {}: expected an object", k));
        if constexpr (check_keys) detail::check_unique_keys(file, record, {"record", k, {}});
        fn(record, k);
        ++k;
      }
      file.expect_end();
    };
    // A large table in pieces of whole records (memory for one piece, not the table), a small one whole.
    const std::vector<JsonFile::Piece> pieces = file.array_pieces();
    if (pieces.empty()) records_of(file.document());
    for (const JsonFile::Piece& piece : pieces) records_of(file.parse_piece(piece, '[', ']'));
  } catch (const simdjson::simdjson_error& e) {
    file.fail(fmt::format("record {}: {}", k, e.what()));
  }
}

template <typename Map>
std::size_t index_of(JsonFile& file, const Map& map, const std::string& token, std::size_t k, std::string_view what) {
  const auto it = map.find(token);
  if (it == map.end()) file.fail(fmt::format("record {}: {} '{}' is not in the dataset", k, what, token));
  return it->second;
}

/// Where the tables come from: files under a version folder, or texts in memory.
class TableSource {
 public:
  TableSource(std::filesystem::path dir, std::string_view version) : dir_(std::move(dir)), version_(version) {}
  TableSource(const std::unordered_map<std::string, std::string>& texts, std::string_view version)
      : texts_(&texts), version_(version) {}

  [[nodiscard]] std::unique_ptr<JsonFile> open(std::string_view table) const {
    std::string name = fmt::format("{}/{}.json", version_, table);
    if (texts_ == nullptr) return std::make_unique<JsonFile>(dir_ / fmt::format("{}.json", table), std::move(name));
    const auto it = texts_->find(std::string(table));
    if (it == texts_->end()) throw ParseError(name, 0, 0, "no such file");
    return std::make_unique<JsonFile>(std::string_view(it->second), std::move(name));
  }

 private:
  std::filesystem::path dir_;
  const std::unordered_map<std::string, std::string>* texts_ = nullptr;
  std::string version_;
};

NuscenesDataset read_tables(const TableSource& tables, std::string_view version);

}  // namespace

std::vector<std::filesystem::path> nuscenes_table_paths(const std::filesystem::path& dataroot,
                                                        std::string_view version) {
  std::vector<std::filesystem::path> out;
  for (const char* table : {"category", "attribute", "sensor", "calibrated_sensor", "instance", "ego_pose",
                            "sample_data", "sample", "scene", "sample_annotation"}) {
    out.push_back(dataroot / std::string(version) / fmt::format("{}.json", table));
  }
  return out;
}

NuscenesDataset read_nuscenes_dataset(const std::filesystem::path& dataroot, std::string_view version) {
  const std::filesystem::path dir = dataroot / std::string(version);
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw ParseError(dir.string(), 0, 0, fmt::format("no such directory: the dataset root must hold {}/", version));
  }
  return read_tables(TableSource(dir, version), version);
}

NuscenesDataset parse_nuscenes_dataset(const std::unordered_map<std::string, std::string>& tables,
                                       std::string_view version) {
  return read_tables(TableSource(tables, version), version);
}

namespace {

NuscenesDataset read_tables(const TableSource& source, std::string_view version) {
  NuscenesDataset out;
  out.version = std::string(version);

  // Names of the small tables by token.
  auto names = [&](std::string_view table, std::string_view name_key) {
    std::unordered_map<std::string, std::string> map;
    const std::unique_ptr<JsonFile> opened = source.open(table);
    JsonFile& file = *opened;
    for_each_record(file, [&](object& r, std::size_t k) {
      std::string token = string_field(file, r, k, "token");
      map[std::move(token)] = string_field(file, r, k, name_key);
    });
    return map;
  };
  const auto categories = names("category", "name");
  const auto attributes = names("attribute", "name");
  const auto sensors = names("sensor", "channel");

  // Token -> the name its link points at (a calibration's sensor channel, an instance's category).
  auto linked_names = [&](std::string_view table, std::string_view link_key,
                          const std::unordered_map<std::string, std::string>& targets) {
    std::unordered_map<std::string, std::string> map;
    const std::unique_ptr<JsonFile> opened = source.open(table);
    JsonFile& file = *opened;
    for_each_record(file, [&](object& r, std::size_t k) {
      std::string token = string_field(file, r, k, "token");
      const std::string link = string_field(file, r, k, link_key);
      const auto it = targets.find(link);
      if (it == targets.end()) file.fail(fmt::format("record {}: {} '{}' is not in the dataset", k, link_key, link));
      map[std::move(token)] = it->second;
    });
    return map;
  };
  const auto sensor_of_calibration = linked_names("calibrated_sensor", "sensor_token", sensors);
  const auto category_of_instance = linked_names("instance", "category_token", categories);
  std::unordered_map<std::string, NuscenesPose> poses;
  {
    const std::unique_ptr<JsonFile> opened = source.open("ego_pose");
    JsonFile& file = *opened;
    for_each_record(file, [&](object& r, std::size_t k) {
      std::string token = string_field(file, r, k, "token");
      NuscenesPose pose;
      pose.translation = vector3_field(file, r, k, "translation");
      pose.rotation = quaternion_field(file, r, k, "rotation", 1e-6);
      poses[std::move(token)] = pose;
    });
  }
  // The key-frame LIDAR_TOP sample_data of every sample: its ego pose.
  std::unordered_map<std::string, std::string> lidar_pose_of_sample;
  {
    const std::unique_ptr<JsonFile> opened = source.open("sample_data");
    JsonFile& file = *opened;
    for_each_record(file, [&](object& r, std::size_t k) {
      if (!bool_field(file, r, k, "is_key_frame")) return;
      const std::string calibration = string_field(file, r, k, "calibrated_sensor_token");
      const auto it = sensor_of_calibration.find(calibration);
      if (it == sensor_of_calibration.end()) {
        file.fail(fmt::format("record {}: calibrated_sensor_token '{}' is not in the dataset", k, calibration));
      }
      if (it->second != "LIDAR_TOP") return;
      std::string sample = string_field(file, r, k, "sample_token");
      std::string pose = string_field(file, r, k, "ego_pose_token");
      if (!poses.contains(pose))
        file.fail(fmt::format("record {}: ego_pose_token '{}' is not in the dataset", k, pose));
      lidar_pose_of_sample[std::move(sample)] = std::move(pose);
    });
  }

  // Samples, then scenes walking their chains.
  struct SampleRecord {
    std::string scene_token, next;
    std::int64_t timestamp = 0;
    bool used = false;
  };
  std::unordered_map<std::string, SampleRecord> samples;
  {
    const std::unique_ptr<JsonFile> opened = source.open("sample");
    JsonFile& file = *opened;
    for_each_record(file, [&](object& r, std::size_t k) {
      std::string token = string_field(file, r, k, "token");
      SampleRecord s;
      s.timestamp = int_field(file, r, k, "timestamp");
      s.scene_token = string_field(file, r, k, "scene_token");
      s.next = string_field(file, r, k, "next");
      if (!samples.emplace(std::move(token), std::move(s)).second)
        file.fail(fmt::format("record {}: token given twice", k));
    });
  }
  {
    const std::unique_ptr<JsonFile> opened = source.open("scene");
    JsonFile& file = *opened;
    for_each_record(file, [&](object& r, std::size_t k) {
      NuscenesScene scene;
      scene.token = string_field(file, r, k, "token");
      scene.name = string_field(file, r, k, "name");
      const std::int64_t count = int_field(file, r, k, "nbr_samples");
      std::string cur = string_field(file, r, k, "first_sample_token");
      while (!cur.empty()) {
        const auto it = samples.find(cur);
        if (it == samples.end())
          file.fail(fmt::format("record {}: {}'s sample '{}' is not in the dataset", k, scene.name, cur));
        SampleRecord& s = it->second;
        if (s.used) file.fail(fmt::format("record {}: {}'s samples loop back to '{}'", k, scene.name, cur));
        if (s.scene_token != scene.token) {
          file.fail(
              fmt::format("record {}: {}'s sample '{}' belongs to scene '{}'", k, scene.name, cur, s.scene_token));
        }
        if (!scene.samples.empty() && s.timestamp <= scene.samples.back().timestamp_us) {
          file.fail(fmt::format("record {}: {}'s sample '{}' is not later than the one before it", k, scene.name, cur));
        }
        s.used = true;
        const auto pose = lidar_pose_of_sample.find(cur);
        if (pose == lidar_pose_of_sample.end()) {
          file.fail(
              fmt::format("record {}: {}'s sample '{}' has no key-frame LIDAR_TOP sample_data", k, scene.name, cur));
        }
        NuscenesSample sample;
        sample.token = cur;
        sample.timestamp_us = s.timestamp;
        sample.ego = poses.at(pose->second);
        scene.samples.push_back(std::move(sample));
        cur = s.next;
      }
      if (static_cast<std::int64_t>(scene.samples.size()) != count) {
        file.fail(fmt::format("record {}: {} has {} samples in its chain but nbr_samples {}", k, scene.name,
                              scene.samples.size(), count));
      }
      out.scenes.push_back(std::move(scene));
    });
  }
  for (std::size_t s = 0; s < out.scenes.size(); ++s) {
    for (std::size_t i = 0; i < out.scenes[s].samples.size(); ++i) {
      out.sample_index.emplace(out.scenes[s].samples[i].token, NuscenesSampleRef{s, i});
    }
  }

  // Annotations, grouped by sample in scene order (table order within a sample, as the devkit's 'anns'):
  // read in table order, then each moved to its place (no second copy of the table).
  std::vector<NuscenesAnnotation> annotations;
  std::vector<NuscenesSampleRef> located;
  {
    const std::unique_ptr<JsonFile> opened = source.open("sample_annotation");
    JsonFile& file = *opened;
    static constexpr std::array<std::string_view, 9> kKeys{
        "token", "sample_token", "instance_token", "attribute_tokens", "translation",
        "size",  "rotation",     "num_lidar_pts",  "num_radar_pts"};
    for_each_record<false>(file, [&](object& r, std::size_t k) {
      NuscenesAnnotation n;
      NuscenesSampleRef at;
      const std::uint64_t given = detail::read_fields(file, r, {"record", k, {}}, kKeys, [&](std::size_t i, value v) {
        switch (i) {
          case 0:
            n.token = string_value(file, v, k, kKeys[i]);
            break;
          case 1: {
            const std::string_view sample = string_value(file, v, k, kKeys[i]);
            const auto it = out.sample_index.find(std::string(sample));
            if (it == out.sample_index.end()) {
              file.fail(fmt::format("record {}: sample_token '{}' is not a sample of any scene", k, sample));
            }
            at = it->second;
            break;
          }
          case 2: {
            n.instance_token = string_value(file, v, k, kKeys[i]);
            const auto category = category_of_instance.find(n.instance_token);
            if (category == category_of_instance.end()) {
              file.fail(fmt::format("record {}: instance_token '{}' is not in the dataset", k, n.instance_token));
            }
            n.category = category->second;
            break;
          }
          case 3: {
            simdjson::ondemand::array tokens;
            if (v.get_array().get(tokens) != simdjson::SUCCESS) {
              file.fail(fmt::format("record {}: 'attribute_tokens' must be an array", k));
            }
            for (value t : tokens) {
              const std::string token = detail::string_of(t);
              const auto name = attributes.find(token);
              if (name == attributes.end())
                file.fail(fmt::format("record {}: attribute token '{}' is not in the dataset", k, token));
              n.attributes.push_back(name->second);
            }
            break;
          }
          case 4:
            n.translation = vector3_value(file, v, k, kKeys[i]);
            break;
          case 5:
            n.size = size_value(file, v, k, kKeys[i]);
            break;
          case 6:
            n.rotation = quaternion_value(file, v, k, kKeys[i], 1e-6);
            break;
          default: {
            const std::int64_t points = int_value(file, v, k, kKeys[i]);
            if (points < 0 || points > INT32_MAX)
              file.fail(fmt::format("record {}: point counts must be in [0, 2^31)", k));
            (i == 7 ? n.num_lidar_pts : n.num_radar_pts) = static_cast<int>(points);
          }
        }
      });
      require_fields(file, kKeys, (std::uint64_t{1} << kKeys.size()) - 1, given, "record", k);
      annotations.push_back(std::move(n));
      located.push_back(at);
    });
  }
  // Each sample's first place: samples in scene order, counted.
  for (const NuscenesSampleRef& at : located) ++out.scenes[at.scene].samples[at.index].annotation_count;
  std::size_t next = 0;
  for (NuscenesScene& scene : out.scenes) {
    for (NuscenesSample& sample : scene.samples) {
      sample.first_annotation = sample.annotation_count == 0 ? 0 : next;
      next += sample.annotation_count;
    }
  }
  // Record i's place (table order kept within a sample), then the records moved there cycle by cycle.
  std::vector<std::size_t> place(located.size());
  {
    std::vector<std::size_t> first_of_scene(out.scenes.size() + 1, 0);
    for (std::size_t s = 0; s < out.scenes.size(); ++s)
      first_of_scene[s + 1] = first_of_scene[s] + out.scenes[s].samples.size();
    std::vector<std::size_t> cursor(first_of_scene.back());
    for (std::size_t s = 0; s < out.scenes.size(); ++s) {
      for (std::size_t i = 0; i < out.scenes[s].samples.size(); ++i) {
        cursor[first_of_scene[s] + i] = out.scenes[s].samples[i].first_annotation;
      }
    }
    for (std::size_t r = 0; r < located.size(); ++r)
      place[r] = cursor[first_of_scene[located[r].scene] + located[r].index]++;
  }
  for (std::size_t r = 0; r < place.size(); ++r) {
    while (place[r] != r) {
      std::swap(annotations[r], annotations[place[r]]);
      std::swap(place[r], place[place[r]]);
    }
  }
  out.annotations = std::move(annotations);
  return out;
}

}  // namespace

const NuscenesSample* NuscenesDataset::find_sample(std::string_view token) const {
  const auto it = sample_index.find(std::string(token));
  return it == sample_index.end() ? nullptr : &scenes[it->second.scene].samples[it->second.index];
}

const NuscenesScene* NuscenesDataset::find_scene(std::string_view name) const {
  for (const NuscenesScene& scene : scenes) {
    if (scene.name == name) return &scene;
  }
  return nullptr;
}

std::span<const NuscenesAnnotation> NuscenesDataset::annotations_of(const NuscenesSample& sample) const {
  if (sample.annotation_count == 0) return {};
  return std::span<const NuscenesAnnotation>(annotations).subspan(sample.first_annotation, sample.annotation_count);
}

// ---- splits -------------------------------------------------------------------------------------------

std::vector<std::string> nuscenes_split_scenes(std::string_view split) {
  const auto numbers = detail::nuscenes_split_numbers(split);
  if (numbers.empty()) {
    throw std::invalid_argument(fmt::format(
        "unknown nuScenes split '{}' (train, val, test, mini_train, mini_val, train_detect, train_track)", split));
  }
  std::vector<std::string> out;
  out.reserve(numbers.size());
  for (const std::uint16_t n : numbers) out.push_back(fmt::format("scene-{:04d}", n));
  return out;
}

bool nuscenes_split_fits_version(std::string_view split, std::string_view version) {
  if (split == "train" || split == "val" || split == "train_detect" || split == "train_track") {
    return version.ends_with("trainval");
  }
  if (split == "test") return version.ends_with("test");
  if (split == "mini_train" || split == "mini_val") return version.ends_with("mini");
  return false;
}

std::vector<const NuscenesScene*> scenes_in_split(const NuscenesDataset& dataset, std::string_view split) {
  const std::vector<std::string> names = nuscenes_split_scenes(split);
  if (!nuscenes_split_fits_version(split, dataset.version)) {
    throw std::invalid_argument(fmt::format("the nuScenes split '{}' is not a split of {}", split, dataset.version));
  }
  const std::unordered_set<std::string> wanted(names.begin(), names.end());
  std::vector<const NuscenesScene*> out;
  for (const NuscenesScene& scene : dataset.scenes) {
    if (wanted.contains(scene.name)) out.push_back(&scene);
  }
  if (out.empty()) {
    throw std::invalid_argument(fmt::format("the dataset ({}) has no scene of the split '{}'", dataset.version, split));
  }
  return out;
}

namespace {

constexpr std::array<std::string_view, 10> kDetectionClasses{
    "car",        "truck",      "bus",     "trailer",      "construction_vehicle",
    "pedestrian", "motorcycle", "bicycle", "traffic_cone", "barrier"};
constexpr std::array<std::string_view, 7> kTrackingClasses{"bicycle",    "bus",     "car",  "motorcycle",
                                                           "pedestrian", "trailer", "truck"};

bool is_one_of(std::span<const std::string_view> names, std::string_view name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

std::span<const std::string_view> nuscenes_detection_classes() noexcept { return kDetectionClasses; }
std::span<const std::string_view> nuscenes_tracking_classes() noexcept { return kTrackingClasses; }

std::string_view nuscenes_tracking_class(std::string_view category) noexcept {
  struct Entry {
    std::string_view category, name;
  };
  static constexpr std::array<Entry, 11> kMap{{{"vehicle.bicycle", "bicycle"},
                                               {"vehicle.bus.bendy", "bus"},
                                               {"vehicle.bus.rigid", "bus"},
                                               {"vehicle.car", "car"},
                                               {"vehicle.motorcycle", "motorcycle"},
                                               {"human.pedestrian.adult", "pedestrian"},
                                               {"human.pedestrian.child", "pedestrian"},
                                               {"human.pedestrian.construction_worker", "pedestrian"},
                                               {"human.pedestrian.police_officer", "pedestrian"},
                                               {"vehicle.trailer", "trailer"},
                                               {"vehicle.truck", "truck"}}};
  for (const Entry& e : kMap) {
    if (e.category == category) return e.name;
  }
  return {};
}

// ---- submissions ----------------------------------------------------------------------------------

std::span<const NuscenesBox> NuscenesSubmission::boxes_of(std::string_view sample_token) const {
  const auto it = samples.find(std::string(sample_token));
  if (it == samples.end()) return {};
  return std::span<const NuscenesBox>(boxes).subspan(it->second.first, it->second.second);
}

namespace {

constexpr std::array<std::string_view, 9> kDetectionBoxKeys{"sample_token",    "translation", "size",
                                                            "rotation",        "velocity",    "detection_name",
                                                            "detection_score", "num_pts",     "attribute_name"};
constexpr std::array<std::string_view, 9> kTrackingBoxKeys{"sample_token",   "translation", "size",
                                                           "rotation",       "velocity",    "tracking_name",
                                                           "tracking_score", "num_pts",     "tracking_id"};

/// One box of a submission, its fields read in one pass.
NuscenesBox read_box(JsonFile& file, object& r, std::size_t k, NuscenesSubmissionKind kind) {
  NuscenesBox b;
  const bool detection = kind == NuscenesSubmissionKind::kDetection;
  const std::span<const std::string_view> keys = detection ? kDetectionBoxKeys : kTrackingBoxKeys;
  const std::uint64_t given = detail::read_fields(file, r, {"box", k, {}}, keys, [&](std::size_t i, value v) {
    const std::string_view key = keys[i];
    switch (i) {
      case 0:
        b.sample_token = string_value(file, v, k, key);
        break;
      case 1:
        b.translation = vector3_value(file, v, k, key);
        break;
      case 2:
        b.size = size_value(file, v, k, key);
        break;
      case 3:
        b.rotation = quaternion_value(file, v, k, key, 1e-3);
        break;
      case 4: {
        // Tracking never uses the velocity, and a submission made from ground truth has NaN ones (Python's
        // json writes them as NaN): a tracking submission may hold them. A detector's velocity may be
        // tracked with.
        const auto vel = detection ? detail::number_array<2>(file, v, {"box", k, key})
                                   : detail::number_array<2, true>(file, v, {"box", k, key});
        b.velocity = {vel[0], vel[1]};
        break;
      }
      case 5:
        b.name = string_value(file, v, k, key);
        if (!is_one_of(detection ? nuscenes_detection_classes() : nuscenes_tracking_classes(), b.name)) {
          file.fail(fmt::format("box {}: unknown {} '{}'", k, key, b.name));
        }
        break;
      case 6:
        b.score = detail::finite_number(file, v, {"box", k, key});
        break;
      case 7: {
        std::int64_t n = 0;
        if (v.get_int64().get(n) != simdjson::SUCCESS || n < -1 || n > INT32_MAX) {
          file.fail(fmt::format("box {}: 'num_pts' must be an integer >= -1", k));
        }
        b.num_pts = static_cast<int>(n);
        break;
      }
      default:
        if (detection) {
          std::string_view name;
          if (v.get_string().get(name) != simdjson::SUCCESS)
            file.fail(fmt::format("box {}: 'attribute_name' must be a string", k));
          b.attribute = std::string(name);
        } else {
          std::string_view id;
          std::int64_t n = 0;
          const auto as_string = v.get_string().get(id);
          if (as_string == simdjson::SUCCESS) {
            b.tracking_id = std::string(id);
          } else if (as_string == simdjson::INCORRECT_TYPE && v.get_int64().get(n) == simdjson::SUCCESS) {
            b.tracking_id = std::to_string(n);
          } else {
            file.fail(fmt::format("box {}: 'tracking_id' must be a string or an integer", k));
          }
        }
    }
  });
  // Required: all but num_pts, and attribute_name in the detection format.
  require_fields(file, keys, detection ? 0x7f : 0x17f, given, "record", k);
  return b;
}
NuscenesSubmission read_submission(JsonFile& file, NuscenesSubmissionKind kind);

}  // namespace

NuscenesSubmission read_nuscenes_submission(const std::filesystem::path& path, NuscenesSubmissionKind kind) {
  JsonFile file(path);
  return read_submission(file, kind);
}

NuscenesSubmission parse_nuscenes_submission(std::string_view text,
                                             const std::string& name,
                                             NuscenesSubmissionKind kind) {
  JsonFile file(text, name);
  return read_submission(file, kind);
}

namespace {

NuscenesSubmission read_submission(JsonFile& file, NuscenesSubmissionKind kind) {
  NuscenesSubmission out;
  out.kind = kind;
  bool have_meta = false, have_results = false;
  std::size_t k = 0;
  // The members of "results": sample token -> its boxes.
  const auto read_results = [&](object& results) {
    for (auto sample : results) {
      std::string token(std::string_view(sample.unescaped_key()));
      const std::size_t first = out.boxes.size();
      simdjson::ondemand::array boxes;
      if (sample.value().get_array().get(boxes) != simdjson::SUCCESS) {
        file.fail(fmt::format("sample '{}': expected an array of boxes", token));
      }
      for (auto element : boxes) {
        object box;
        if (element.get_object().get(box) != simdjson::SUCCESS) file.fail(fmt::format("box {}: expected an object", k));
        NuscenesBox b = read_box(file, box, k, kind);
        if (b.sample_token != token) {
          file.fail(fmt::format("box {}: sample_token '{}' under sample '{}'", k, b.sample_token, token));
        }
        out.boxes.push_back(std::move(b));
        ++k;
      }
      const std::size_t count = out.boxes.size() - first;
      if (count > kNuscenesMaxBoxesPerSample) {
        file.fail(fmt::format("sample '{}' has {} boxes; the devkit allows at most {}", token, count,
                              kNuscenesMaxBoxesPerSample));
      }
      if (!out.samples.emplace(token, std::pair{first, count}).second) {
        file.fail(fmt::format("sample '{}' is listed twice", token));
      }
    }
    have_results = true;
  };
  const auto read_meta = [&](value v) {
    std::string_view raw;
    if (simdjson::to_json_string(v).get(raw) != simdjson::SUCCESS) file.fail("'meta' is not valid JSON");
    out.meta_json = std::string(raw);
    have_meta = true;
  };
  try {
    // A large file in pieces: its outline gives the top-level members and "results" in pieces of whole
    // samples (memory for one piece, not the file); a small one, or one whose outline is not plain, whole.
    const JsonFile::ObjectOutline outline = file.object_outline("results");
    for (const JsonFile::ObjectOutline::Member& member : outline.members) {
      if (member.key == "meta") {
        simdjson::ondemand::document& doc = file.parse_piece({member.value_first, member.value_last});
        value v;
        if (doc.get_value().get(v) != simdjson::SUCCESS) file.fail("'meta' is not valid JSON");
        read_meta(v);
        file.expect_end();
      } else if (member.key == "results") {
        for (const JsonFile::Piece& piece : outline.inner_pieces) {
          object results;
          if (file.parse_piece(piece, '{', '}').get_object().get(results) != simdjson::SUCCESS) {
            file.fail("'results' must be an object of samples");
          }
          read_results(results);
          file.expect_end();
        }
        have_results = true;
      }
    }
    if (outline.members.empty()) {
      object top;
      if (file.document().get_object().get(top) != simdjson::SUCCESS) file.fail("expected a JSON object");
      for (auto member : top) {
        const std::string_view key = member.unescaped_key();
        value v = member.value();
        if ((key == "meta" && have_meta) || (key == "results" && have_results)) {
          file.fail(fmt::format("key '{}' is given twice", key));
        }
        if (key == "meta") {
          read_meta(v);
        } else if (key == "results") {
          object results;
          if (v.get_object().get(results) != simdjson::SUCCESS) file.fail("'results' must be an object of samples");
          read_results(results);
        }
      }
      file.expect_end();
    }
  } catch (const simdjson::simdjson_error& e) {
    file.fail(fmt::format("box {}: {}", k, e.what()));
  }
  if (!have_results) file.fail("no 'results' object");
  if (!have_meta) file.fail("no 'meta' object");
  return out;
}

}  // namespace

void check_submission_covers(const NuscenesSubmission& submission,
                             const std::filesystem::path& file,
                             const NuscenesDataset& dataset,
                             std::span<const NuscenesScene* const> scenes) {
  std::unordered_set<std::string> in_split;
  for (const NuscenesScene* scene : scenes) {
    for (const NuscenesSample& s : scene->samples) in_split.insert(s.token);
  }
  // The file's own order, so the first problem named is the first in the file.
  std::vector<std::pair<std::size_t, const std::string*>> order;
  order.reserve(submission.samples.size());
  for (const auto& [token, range] : submission.samples) order.emplace_back(range.first, &token);
  std::sort(order.begin(), order.end());
  for (const auto& [first, token] : order) {
    if (in_split.contains(*token)) continue;
    const NuscenesSample* sample = dataset.find_sample(*token);
    if (sample == nullptr)
      throw ParseError(file.string(), 0, 0, fmt::format("sample '{}' is not in the dataset", *token));
    const NuscenesScene& scene = dataset.scenes[dataset.sample_index.at(*token).scene];
    throw ParseError(file.string(), 0, 0,
                     fmt::format("sample '{}' of {} is not in the split being evaluated", *token, scene.name));
  }
  std::size_t missing = 0;
  const std::string* first_missing = nullptr;
  const NuscenesScene* first_scene = nullptr;
  for (const NuscenesScene* scene : scenes) {
    for (const NuscenesSample& s : scene->samples) {
      if (submission.samples.contains(s.token)) continue;
      if (missing++ == 0) {
        first_missing = &s.token;
        first_scene = scene;
      }
    }
  }
  if (missing > 0) {
    throw ParseError(file.string(), 0, 0,
                     fmt::format("the submission misses {} of the split's {} samples (the first: '{}' of {}); the "
                                 "devkit evaluates only a submission that covers the split",
                                 missing, in_split.size(), *first_missing, first_scene->name));
  }
}

// ---- frames ---------------------------------------------------------------------------------------

double nuscenes_yaw(const Eigen::Quaterniond& q) noexcept {
  const Eigen::Vector3d v = q.normalized().toRotationMatrix() * Eigen::Vector3d::UnitX();
  return std::atan2(v.y(), v.x());
}

Box3D box_from_nuscenes(const Eigen::Vector3d& centre, const Eigen::Vector3d& size_wlh, double yaw) noexcept {
  Box3D b;
  b.x = centre.x();
  b.z = centre.y();
  b.y = 0.5 * size_wlh.z() - centre.z();  // bottom face, y down
  b.yaw = wrap_angle(-yaw);
  b.w = size_wlh.x();
  b.l = size_wlh.y();
  b.h = size_wlh.z();
  return b;
}

NuscenesGeometry nuscenes_from_box(const Box3D& box) noexcept {
  NuscenesGeometry g;
  g.centre = {box.x, box.z, 0.5 * box.h - box.y};
  g.size_wlh = {box.w, box.l, box.h};
  g.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(-box.yaw, Eigen::Vector3d::UnitZ()));
  return g;
}

}  // namespace mot3d::io
