#include "mot3d/track/presets.hpp"

#include <algorithm>
#include <array>

namespace mot3d {
namespace {

constexpr std::array<ObjectClass, 3> kKittiClasses{{{1, "Pedestrian"}, {2, "Car"}, {3, "Cyclist"}}};
constexpr std::array<ObjectClass, 7> kNuscenesClasses{
    {{1, "Pedestrian"}, {2, "Car"}, {3, "Bicycle"}, {4, "Motorcycle"}, {5, "Bus"}, {6, "Trailer"}, {7, "Truck"}}};
// Label.Type's numbers (waymo_open_dataset/label.proto).
constexpr std::array<ObjectClass, 4> kWaymoClasses{{{1, "Vehicle"}, {2, "Pedestrian"}, {3, "Sign"}, {4, "Cyclist"}}};
const Dataset kKitti{"kitti", kKittiClasses};
const Dataset kNuscenes{"nuscenes", kNuscenesClasses};
const Dataset kWaymo{"waymo", kWaymoClasses};

TrackerConfig make(AffinityMetric metric, double threshold, MatchAlgorithm algorithm, int min_hits, int max_age) {
  TrackerConfig c;
  c.metric = metric;
  c.threshold = threshold;
  c.algorithm = algorithm;
  c.min_hits = min_hits;
  c.max_age = max_age;
  return c;
}

ClassConfig entry(const Dataset& d, std::string_view name, const TrackerConfig& config) {
  return ClassConfig{*d.find(name), config, {}};
}

std::vector<Preset> make_presets() {
  using M = AffinityMetric;
  constexpr MatchAlgorithm kH = MatchAlgorithm::kHungarian;
  constexpr MatchAlgorithm kG = MatchAlgorithm::kGreedy;
  std::vector<Preset> out;
  {
    const TrackerConfig c = make(M::kIou3d, 0.01, kH, 3, 2);
    out.push_back({"kitti-2020",
                   "AB3DMOT 2020 release (the paper's published numbers): iou_3d 0.01 for every class",
                   &kKitti,
                   {entry(kKitti, "Pedestrian", c), entry(kKitti, "Car", c), entry(kKitti, "Cyclist", c)},
                   ""});
  }
  out.push_back({"kitti-paper",
                 "AB3DMOT paper text: Car iou_3d 0.01, Pedestrian dist_3d 1 m, Cyclist dist_3d 6 m",
                 &kKitti,
                 {entry(kKitti, "Pedestrian", make(M::kDist3d, 1.0, kH, 3, 2)),
                  entry(kKitti, "Car", make(M::kIou3d, 0.01, kH, 3, 2)),
                  entry(kKitti, "Cyclist", make(M::kDist3d, 6.0, kH, 3, 2))},
                 ""});
  out.push_back({"kitti-2022",
                 "AB3DMOT 2022 release: GIoU / distance per class, greedy for pedestrians",
                 &kKitti,
                 {entry(kKitti, "Pedestrian", make(M::kGiou3d, -0.4, kG, 1, 4)),
                  entry(kKitti, "Car", make(M::kGiou3d, -0.2, kH, 3, 2)),
                  entry(kKitti, "Cyclist", make(M::kDist3d, 2.0, kH, 3, 4))},
                 ""});
  {
    // kitti-2022's settings with the confidence rules mot3d adds, the values from `mot3d tune` on KITTI
    // val (docs/presets-and-tuning.md: A tracker past AB3DMOT, for the commands and the out-of-fold figures).
    TrackerConfig ped = make(M::kGiou3d, -0.4, kG, 1, 4);
    ped.score_decay = 2.0;
    ped.min_report_score = 0.0;
    ped.two_stage_score = 1.0;
    TrackerConfig car = make(M::kGiou3d, -0.2, kH, 3, 2);
    car.two_stage_score = 2.0;
    TrackerConfig cyc = make(M::kDist3d, 2.0, kH, 3, 2);
    cyc.score_decay = 2.0;
    cyc.two_stage_score = 2.0;
    out.push_back({"kitti-mot3d",
                   "kitti-2022 with two-stage association and the confidence life cycle, tuned by mot3d tune",
                   &kKitti,
                   {entry(kKitti, "Pedestrian", ped), entry(kKitti, "Car", car), entry(kKitti, "Cyclist", cyc)},
                   "PointRCNN's scores (unbounded, most in -5..10): its two_stage_score 1-2 and min_report_score 0 "
                   "are in those units, not in [0, 1]"});
    // The same fields tuned with the real ego motion (the KITTI oxts), the objective the margin over
    // kitti-2022 with the same poses on the worse of sAMOTA and HOTA (docs/presets-and-tuning.md: With the
    // real ego motion). Cars report from their first match; pedestrians' coasting score falls more slowly.
    car.min_hits = 1;
    ped.score_decay = 0.5;
    out.push_back({"kitti-mot3d-ego",
                   "kitti-mot3d tuned with the ego's motion (--oxts or --poses): beats the AB3DMOT 2022 release with "
                   "its poses",
                   &kKitti,
                   {entry(kKitti, "Pedestrian", ped), entry(kKitti, "Car", car), entry(kKitti, "Cyclist", cyc)},
                   "PointRCNN's scores (unbounded, most in -5..10): its two_stage_score 1-2 and min_report_score 0 "
                   "are in those units, not in [0, 1]"});
  }
  out.push_back({"nuscenes-2022",
                 "AB3DMOT 2022 release for nuScenes Megvii detections (greedy)",
                 &kNuscenes,
                 {entry(kNuscenes, "Pedestrian", make(M::kDist3d, 2.0, kG, 1, 2)),
                  entry(kNuscenes, "Car", make(M::kGiou3d, -0.5, kG, 1, 2)),
                  entry(kNuscenes, "Bicycle", make(M::kGiou3d, -0.6, kG, 3, 2)),
                  entry(kNuscenes, "Motorcycle", make(M::kGiou3d, -0.8, kG, 3, 2)),
                  entry(kNuscenes, "Bus", make(M::kGiou3d, -0.2, kG, 1, 2)),
                  entry(kNuscenes, "Trailer", make(M::kGiou3d, -0.2, kG, 3, 2)),
                  entry(kNuscenes, "Truck", make(M::kGiou3d, -0.2, kG, 1, 2))},
                 ""});
  {
    // CenterPoint's tracker (Yin et al., CVPR 2021) matches greedily on centre distance with per-class
    // limits for a 0.5 s step, after moving each detection by its own velocity. Here the Kalman filter
    // takes the detector's velocity (at birth and at every update) and predicts by the real time between
    // key frames, so the same limits apply to the prediction.
    const auto centerpoint = [](double limit) {
      TrackerConfig c = make(M::kDistBev, limit, kG, 1, 3);
      c.frame_period = 0.5;
      c.time_aware = true;
      c.detection_velocity = true;
      c.velocity_variance = 0.25;
      return c;
    };
    out.push_back({"nuscenes-centerpoint",
                   "nuScenes detections with velocities (CenterPoint-style): dist_bev limits per class, greedy, the "
                   "detector's velocity fused, time-aware prediction",
                   &kNuscenes,
                   {entry(kNuscenes, "Pedestrian", centerpoint(1.0)), entry(kNuscenes, "Car", centerpoint(4.0)),
                    entry(kNuscenes, "Bicycle", centerpoint(3.0)), entry(kNuscenes, "Motorcycle", centerpoint(13.0)),
                    entry(kNuscenes, "Bus", centerpoint(5.5)), entry(kNuscenes, "Trailer", centerpoint(3.0)),
                    entry(kNuscenes, "Truck", centerpoint(4.0))},
                   ""});
  }
  {
    // SimpleTrack's Waymo settings (Pang et al., ECCV-W 2022; configs/waymo_configs/{vc,pd}_kf_giou.yaml):
    // 3D GIoU above -0.5 (its "1.5" is 1 - GIoU), the Hungarian method, birth after 3 hits, death after 2
    // misses, NMS of the detections at IoU 0.25, detections below 0.1 dropped, and two stages: vehicles
    // scoring below 0.7 (the others below 0.5) only extend tracks.
    const auto simpletrack = [](double two_stage) {
      TrackerConfig c = make(M::kGiou3d, -0.5, MatchAlgorithm::kHungarian, 3, 2);
      c.nms_threshold = 0.25;
      c.score_floor = 0.1;
      c.two_stage_score = two_stage;
      return c;
    };
    out.push_back({"waymo",
                   "Waymo Open Dataset detections (SimpleTrack's settings): giou_3d -0.5, hungarian 3/2, NMS 0.25, "
                   "two stages at 0.7 (vehicles) and 0.5",
                   &kWaymo,
                   {entry(kWaymo, "Vehicle", simpletrack(0.7)), entry(kWaymo, "Pedestrian", simpletrack(0.5)),
                    entry(kWaymo, "Sign", simpletrack(0.5)), entry(kWaymo, "Cyclist", simpletrack(0.5))},
                   "scores in [0, 1] (its score_floor 0.1 and two_stage_score 0.7 / 0.5)"});
    // The same fields tuned by `mot3d tune --format waymo` on a simulated validation-like set, the objective
    // the margin over waymo on the worse of MOTA/L2 and HOTA, two rounds (docs/presets-and-tuning.md: On the
    // Waymo Open Dataset, for the commands, the out-of-fold figures and the check on waymo_synth).
    const auto tuned = [&](double threshold, int min_hits, int max_age, double two_stage, double floor) {
      TrackerConfig c = simpletrack(two_stage);
      c.threshold = threshold;
      c.min_hits = min_hits;
      c.max_age = max_age;
      c.score_floor = floor;
      return c;
    };
    out.push_back(
        {"waymo-mot3d",
         "waymo tuned by mot3d tune --format waymo (simulated data): longer memory, looser GIoU, two "
         "stages from 0.3, per-type score floors",
         &kWaymo,
         {entry(kWaymo, "Vehicle", tuned(-0.1, 3, 5, 0.3, 0.5)),
          entry(kWaymo, "Pedestrian", tuned(-0.1, 2, 4, 0.3, 0.2)), entry(kWaymo, "Sign", tuned(-0.4, 2, 4, 0.3, 0.3)),
          entry(kWaymo, "Cyclist", tuned(-0.3, 3, 5, 0.4, 0.1))},
         "scores in [0, 1] (score_floor 0.1-0.5 and two_stage_score 0.3 / 0.4 in those units); tuned on "
         "simulated detections: re-tune on your detector's with mot3d tune --format waymo"});
  }
  return out;
}

}  // namespace

bool iequals(std::string_view a, std::string_view b) noexcept {
  const auto lower = [](char ch) { return (ch >= 'A' && ch <= 'Z') ? static_cast<char>(ch - 'A' + 'a') : ch; };
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [&](char x, char y) { return lower(x) == lower(y); });
}

const ObjectClass* Dataset::find(int id) const noexcept {
  for (const ObjectClass& c : classes) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

const ObjectClass* Dataset::find(std::string_view class_name) const noexcept {
  for (const ObjectClass& c : classes) {
    if (iequals(c.name, class_name)) return &c;
  }
  return nullptr;
}

const Dataset& kitti_dataset() noexcept { return kKitti; }
const Dataset& nuscenes_dataset() noexcept { return kNuscenes; }
const Dataset& waymo_dataset() noexcept { return kWaymo; }

const Dataset* find_dataset(std::string_view name) noexcept {
  if (iequals(name, "kitti")) return &kKitti;
  if (iequals(name, "nuscenes")) return &kNuscenes;
  if (iequals(name, "waymo")) return &kWaymo;
  return nullptr;
}

const ClassConfig* Preset::find(std::string_view class_name) const noexcept {
  for (const ClassConfig& c : classes) {
    if (iequals(c.object_class.name, class_name)) return &c;
  }
  return nullptr;
}

ClassConfig* Preset::find(std::string_view class_name) noexcept {
  for (ClassConfig& c : classes) {
    if (iequals(c.object_class.name, class_name)) return &c;
  }
  return nullptr;
}

std::span<const Preset> builtin_presets() {
  static const std::vector<Preset> kPresets = make_presets();
  return kPresets;
}

const Preset* find_preset(std::string_view name) noexcept {
  for (const Preset& p : builtin_presets()) {
    if (iequals(p.name, name)) return &p;
  }
  return nullptr;
}

}  // namespace mot3d
