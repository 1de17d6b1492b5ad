#pragma once
/// \file
/// nuScenes: a dataset root's tables (`DATAROOT/<version>/*.json`), the official scene splits, the
/// detection and tracking submission files, and the conversion of nuScenes' global boxes into mot3d's
/// convention. The only place that knows nuScenes' frames (DESIGN.md: conversions at the io boundary).
///
/// nuScenes boxes are global: x, y on the ground plane, z up, the translation the box's centre, the size
/// (w, l, h), the rotation a unit quaternion (w, x, y, z) whose yaw about z turns the x axis onto the box's
/// heading. mot3d's Box3D is KITTI's camera convention (x right, y down, z forward, (x, y, z) the bottom
/// centre, yaw about y with the length axis along (cos yaw, -sin yaw) in the x-z plane). The map between
/// them is the proper rotation (x, y, z)_global -> (x, -z, y)_box: BEV (x, z) is global (x, y), the yaw is
/// minus nuScenes' heading, and the bottom centre is at y = -(z - h / 2).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mot3d/geometry/box3d.hpp"

namespace mot3d::io {

/// A rigid pose in the global frame (ego_pose, calibrated_sensor): translation and unit quaternion.
struct NuscenesPose {
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

/// One annotated box of the dataset (sample_annotation), with what its instance and attributes say.
struct NuscenesAnnotation {
  std::string token;
  std::string instance_token;                             ///< the object's identity across samples
  std::string category;                                   ///< the category's name, e.g. "vehicle.car"
  std::vector<std::string> attributes;                    ///< attribute names, e.g. "vehicle.moving"
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< centre, global frame
  Eigen::Vector3d size = Eigen::Vector3d::Zero();         ///< w, l, h
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  int num_lidar_pts = 0;
  int num_radar_pts = 0;
};

/// A key frame (sample): its time, the ego pose of its key-frame LIDAR_TOP sample_data (the pose the devkit
/// measures class ranges from) and its annotations, annotations[first, first + count) of the dataset.
struct NuscenesSample {
  std::string token;
  std::int64_t timestamp_us = 0;
  NuscenesPose ego;
  std::size_t first_annotation = 0;
  std::size_t annotation_count = 0;
};

/// A scene: its samples in time order (first_sample_token, then next).
struct NuscenesScene {
  std::string token;
  std::string name;  ///< e.g. "scene-0103"
  std::vector<NuscenesSample> samples;
};

/// Where a sample is: scenes[scene].samples[index].
struct NuscenesSampleRef {
  std::size_t scene = 0;
  std::size_t index = 0;
};

/// What mot3d reads of a dataset root: the scenes in table order, each sample's ego pose and annotations.
struct NuscenesDataset {
  std::string version;  ///< e.g. "v1.0-trainval"
  std::vector<NuscenesScene> scenes;
  std::vector<NuscenesAnnotation> annotations;  ///< grouped by sample, in scene and sample order
  std::unordered_map<std::string, NuscenesSampleRef> sample_index;

  [[nodiscard]] const NuscenesSample* find_sample(std::string_view token) const;
  [[nodiscard]] const NuscenesScene* find_scene(std::string_view name) const;
  [[nodiscard]] std::span<const NuscenesAnnotation> annotations_of(const NuscenesSample& sample) const;
};

/// The table files read_nuscenes_dataset reads (`dataroot/version/<table>.json`), so that a command can
/// refuse to write over them.
[[nodiscard]] std::vector<std::filesystem::path> nuscenes_table_paths(const std::filesystem::path& dataroot,
                                                                      std::string_view version);

/// Reads `dataroot/version/{scene,sample,sample_data,ego_pose,calibrated_sensor,sensor,sample_annotation,
/// instance,category,attribute}.json`. ParseError naming the file (and its line and column where one
/// applies) for a missing table, malformed JSON, a missing or mistyped field, a token that points nowhere,
/// a scene whose sample chain breaks, loops or disagrees with nbr_samples, a sample without a key-frame
/// LIDAR_TOP sample_data, a non-finite or non-unit (|q| off 1 by more than 1e-6) quaternion, non-finite
/// or negative sizes.
[[nodiscard]] NuscenesDataset read_nuscenes_dataset(const std::filesystem::path& dataroot, std::string_view version);

/// The same from tables in memory (table name without ".json" -> its text), for callers that hold them
/// and for the fuzz target; a table missing from the map is a missing file.
[[nodiscard]] NuscenesDataset parse_nuscenes_dataset(const std::unordered_map<std::string, std::string>& tables,
                                                     std::string_view version);

/// The official splits as the devkit defines them: "train" (700 scenes), "val" (150), "test" (150),
/// "mini_train" (8), "mini_val" (2), "train_detect" and "train_track" (the two halves of train). Scene
/// names in the devkit's order. std::invalid_argument for another name.
[[nodiscard]] std::vector<std::string> nuscenes_split_scenes(std::string_view split);

/// The versions a split belongs to: train, val and their halves to v1.0-trainval, test to v1.0-test,
/// mini_* to v1.0-mini.
[[nodiscard]] bool nuscenes_split_fits_version(std::string_view split, std::string_view version);

/// The dataset's scenes in the split, in the dataset's order. std::invalid_argument for an unknown split
/// or one of another version; scenes of the split missing from the dataset are left out (a synthetic
/// or partial root has only some), but none at all is an error.
[[nodiscard]] std::vector<const NuscenesScene*> scenes_in_split(const NuscenesDataset& dataset, std::string_view split);

/// The ten detection classes and the seven tracking classes of the nuScenes benchmarks.
[[nodiscard]] std::span<const std::string_view> nuscenes_detection_classes() noexcept;
[[nodiscard]] std::span<const std::string_view> nuscenes_tracking_classes() noexcept;

/// The tracking class of a dataset category as the devkit maps it ("vehicle.bus.rigid" -> "bus",
/// "human.pedestrian.police_officer" -> "pedestrian", ...), or empty for categories it does not track
/// (static objects, animals, construction vehicles, barriers, traffic cones, ...).
[[nodiscard]] std::string_view nuscenes_tracking_class(std::string_view category) noexcept;

/// A box of a submission: every field of the detection format, and of the tracking format (name and
/// score are the detection_* or tracking_* fields).
struct NuscenesBox {
  std::string sample_token;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< w, l, h
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< vx, vy (NaN when the detector gives none)
  std::string name;                                    ///< detection_name or tracking_name
  double score = 0.0;                                  ///< detection_score or tracking_score
  std::string attribute;                               ///< attribute_name (detection format; may be empty)
  std::string tracking_id;                             ///< tracking format only
  int num_pts = -1;  ///< optional "num_pts" (the devkit drops boxes with 0); -1 when absent
};

enum class NuscenesSubmissionKind { kDetection, kTracking };

/// A submission file: its meta block as JSON text and its boxes grouped by sample, in file order.
struct NuscenesSubmission {
  NuscenesSubmissionKind kind = NuscenesSubmissionKind::kDetection;
  std::string meta_json;  ///< the "meta" object as written
  std::vector<NuscenesBox> boxes;
  /// sample token -> boxes[first, first + count)
  std::unordered_map<std::string, std::pair<std::size_t, std::size_t>> samples;

  [[nodiscard]] std::span<const NuscenesBox> boxes_of(std::string_view sample_token) const;
};

/// The devkit's limit of boxes a sample.
inline constexpr std::size_t kNuscenesMaxBoxesPerSample = 500;

/// Reads a detection or tracking submission (`{"meta": {...}, "results": {sample_token: [box, ...]}}`).
/// ParseError with line and column for malformed JSON, a missing "meta" or "results", a missing or
/// mistyped field, a name outside the kind's classes, a sample listed twice or with more than 500 boxes,
/// a non-finite or non-unit (|q| off 1 by more than 1e-3) quaternion, non-finite or negative sizes, a
/// non-finite position or score. Velocities may be NaN (the format allows it) but not infinite.
[[nodiscard]] NuscenesSubmission read_nuscenes_submission(const std::filesystem::path& path,
                                                          NuscenesSubmissionKind kind);
/// The same from text in memory, named `name` in messages.
[[nodiscard]] NuscenesSubmission parse_nuscenes_submission(std::string_view text,
                                                           const std::string& name,
                                                           NuscenesSubmissionKind kind);

/// Checks a submission against a dataset's split as the devkit does before evaluating: every sample of
/// the submission must be a sample of the dataset, and the submission must cover exactly the split's
/// samples. ParseError naming the file with the first unknown token, or with the count of samples of the
/// split that are missing (and the first of them).
void check_submission_covers(const NuscenesSubmission& submission,
                             const std::filesystem::path& file,
                             const NuscenesDataset& dataset,
                             std::span<const NuscenesScene* const> scenes);

/// Yaw of a nuScenes rotation as the devkit computes it: the heading of the rotated x axis in the x-y
/// plane, atan2(v_y, v_x).
[[nodiscard]] double nuscenes_yaw(const Eigen::Quaterniond& q) noexcept;

/// A nuScenes box (centre, size w l h, heading about z) as a Box3D in mot3d's convention, and back.
[[nodiscard]] Box3D box_from_nuscenes(const Eigen::Vector3d& centre,
                                      const Eigen::Vector3d& size_wlh,
                                      double yaw) noexcept;
struct NuscenesGeometry {
  Eigen::Vector3d centre;
  Eigen::Vector3d size_wlh;
  Eigen::Quaterniond rotation;  ///< the yaw about z as a quaternion
};
[[nodiscard]] NuscenesGeometry nuscenes_from_box(const Box3D& box) noexcept;

}  // namespace mot3d::io
