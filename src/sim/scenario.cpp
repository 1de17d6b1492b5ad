#include "mot3d/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Geometry>

#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/limits.hpp"
#include "mot3d/io/poses.hpp"

namespace mot3d::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kImageWidth = 1242.0;
constexpr double kImageHeight = 375.0;
constexpr double kTileSpacing = 80.0;  // metres between tiles along x: a tile spans x in about [-30, 30]
constexpr double kGroundY = 1.65;      // camera height above the road, metres (y points down)

enum class Kind { kCar, kPedestrian, kCyclist };

struct Agent {
  Kind kind;
  bool van = false;
  int id = 0;
  int birth = 0;  // first frame
  double l = 0, w = 0, h = 0;
  double x = 0, z = 0;    // position at birth
  double vx = 0, vz = 0;  // metres per frame
  double turn = 0;        // heading change per frame, radians
  double parked_yaw = 0;  // the yaw of a car standing still
};

int class_id(Kind k) { return k == Kind::kPedestrian ? 1 : k == Kind::kCar ? 2 : 3; }
/// The ground-truth type word: the dataset's name of the class id (KITTI: Pedestrian, Car, Cyclist;
/// nuScenes: Pedestrian, Car, Bicycle); some cars are labelled Van.
std::string class_name(const Agent& a, const Dataset& dataset) {
  if (a.kind == Kind::kCar && a.van) return "Van";
  return std::string(dataset.find(class_id(a.kind))->name);
}

/// Image box of a 3D box, clipped to the image, and the fraction of the unclipped box outside it.
std::optional<std::pair<std::array<double, 4>, double>> project(const Box3D& b) {
  const auto& p = camera_p2();
  double x1 = 1e18, y1 = 1e18, x2 = -1e18, y2 = -1e18;
  for (const Eigen::Vector3d& c : corners_3d(b)) {
    const double u = p[0] * c.x() + p[1] * c.y() + p[2] * c.z() + p[3];
    const double v = p[4] * c.x() + p[5] * c.y() + p[6] * c.z() + p[7];
    const double s = p[8] * c.x() + p[9] * c.y() + p[10] * c.z() + p[11];
    if (s < 0.5) return std::nullopt;  // a corner behind or at the camera
    x1 = std::min(x1, u / s);
    x2 = std::max(x2, u / s);
    y1 = std::min(y1, v / s);
    y2 = std::max(y2, v / s);
  }
  const double area = (x2 - x1) * (y2 - y1);
  const std::array<double, 4> clipped{std::clamp(x1, 0.0, kImageWidth - 1), std::clamp(y1, 0.0, kImageHeight - 1),
                                      std::clamp(x2, 0.0, kImageWidth - 1), std::clamp(y2, 0.0, kImageHeight - 1)};
  const double inside = (clipped[2] - clipped[0]) * (clipped[3] - clipped[1]);
  if (inside <= 1.0) return std::nullopt;
  return std::make_pair(clipped, area > 0 ? std::clamp(1.0 - inside / area, 0.0, 1.0) : 0.0);
}

class Generator {
 public:
  Generator(const ScenarioOptions& o, std::uint64_t seed) : o_(o), rng_(seed), velocity_rng_(seed ^ 0x5DEECE66DULL) {}

  SimulatedSequence run(const std::string& name) {
    SimulatedSequence seq{name, {}, {}, o_.frame_period_s, {}};
    make_agents();
    const bool ego_moves = o_.ego_speed_mps != 0.0 || o_.ego_yaw_rate != 0.0;
    RigidTransform world_from_camera;
    double heading = 0.0;  // the ego's yaw about the camera y axis, positive to the left (towards -x)
    for (int f = 0; f < o_.frames; ++f) {
      if (ego_moves) {
        if (f > 0) {
          // One frame of driving along the heading at its midpoint (exact for a straight run).
          const double mid = heading + 0.5 * o_.ego_yaw_rate * o_.frame_period_s;
          const double d = o_.ego_speed_mps * o_.frame_period_s;
          world_from_camera.translation += Eigen::Vector3d(-std::sin(mid) * d, 0.0, std::cos(mid) * d);
          heading += o_.ego_yaw_rate * o_.frame_period_s;
          world_from_camera.rotation =
              Eigen::AngleAxisd(-heading, Eigen::Vector3d::UnitY()).toRotationMatrix();  // +y down: -heading
        }
        seq.poses.push_back(world_from_camera);
        camera_from_world_ = world_from_camera.inverse();
      }
      for (const Agent& a : agents_) emit(a, f, seq);
      emit_false_positives(f, seq);
    }
    return seq;
  }

 private:
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  double normal(double sd) { return sd > 0 ? std::normal_distribution<double>(0.0, sd)(rng_) : 0.0; }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  int birth_frame() { return static_cast<int>(uniform(-0.3, 0.8) * o_.frames); }

  void size(Agent& a) {
    switch (a.kind) {
      case Kind::kCar:
        a.l = uniform(3.6, 4.8) * (a.van ? 1.15 : 1.0);
        a.w = uniform(1.55, 1.85);
        a.h = uniform(1.4, 1.6) * (a.van ? 1.4 : 1.0);
        break;
      case Kind::kPedestrian:
        a.l = uniform(0.5, 0.9);
        a.w = uniform(0.5, 0.7);
        a.h = uniform(1.5, 1.9);
        break;
      case Kind::kCyclist:
        a.l = uniform(1.6, 1.9);
        a.w = uniform(0.5, 0.7);
        a.h = uniform(1.6, 1.8);
        break;
    }
  }

  void make_agents() {
    agents_.clear();
    int next_id = 0;
    const auto add = [&](Agent a) {
      a.id = next_id++;
      size(a);
      agents_.push_back(a);
    };
    for (int i = 0; i < o_.cars; ++i) {
      Agent a{Kind::kCar};
      a.van = chance(o_.van_fraction);
      a.birth = birth_frame();
      const int lane = static_cast<int>(uniform(0, 5));
      const double speed = uniform(0.6, 1.4);  // 6..14 m/s
      if (lane < 4) {                          // the road ahead: lanes at x = -5.5, -2, 2, 5.5; near lanes oncoming
        const double xs[4] = {-5.5, -2.0, 2.0, 5.5};
        a.x = xs[lane] + normal(0.2);
        const bool away = lane >= 2;
        a.z = away ? uniform(4, 20) : uniform(40, o_.max_range_m);
        a.vz = away ? speed : -speed;
        a.turn = chance(0.2) ? normal(0.01) : 0.0;
      } else {  // the cross street at z ~ 30
        const bool right = chance(0.5);
        a.x = right ? -30 : 30;
        a.z = 30 + uniform(-2, 2);
        a.vx = right ? speed : -speed;
      }
      add(a);
    }
    const int pairs = std::min(o_.crossing_pairs, o_.pedestrians / 2);  // crossing pairs count as pedestrians
    for (int i = 0; i < o_.pedestrians - 2 * pairs; ++i) {
      Agent a{Kind::kPedestrian};
      a.birth = birth_frame();
      const bool left = chance(0.5);
      a.x = (left ? -9.0 : 9.0) + normal(0.5);
      a.z = uniform(5, 45);
      a.vz = (chance(0.5) ? 1 : -1) * uniform(0.08, 0.16);
      a.vx = normal(0.01);
      add(a);
    }
    for (int i = 0; i < pairs; ++i) {  // two pedestrians meeting head-on on one line
      const int birth = birth_frame();
      const double z = uniform(8, 25);
      const double speed = uniform(0.1, 0.15);
      const double meet_after = uniform(20, 40);
      for (int side = 0; side < 2; ++side) {
        Agent a{Kind::kPedestrian};
        a.birth = birth;
        a.vx = side == 0 ? speed : -speed;
        a.x = -a.vx * meet_after + (side == 0 ? 0.0 : 0.3);
        a.z = z + (side == 0 ? 0.0 : 0.4);
        add(a);
      }
    }
    for (int i = 0; i < o_.cyclists; ++i) {
      Agent a{Kind::kCyclist};
      a.birth = birth_frame();
      a.x = (chance(0.5) ? -7.5 : 7.5) + normal(0.3);
      a.z = uniform(5, 40);
      a.vz = (chance(0.5) ? 1 : -1) * uniform(0.3, 0.6);
      a.turn = chance(0.3) ? normal(0.01) : 0.0;
      add(a);
    }
    for (int i = 0; i < o_.parked_cars; ++i) {  // standing along the kerbs, there from the start
      Agent a{Kind::kCar};
      a.birth = 0;
      a.x = (chance(0.5) ? -9.0 : 9.0) + normal(0.2);
      a.z = uniform(5, o_.max_range_m);
      a.parked_yaw = chance(0.5) ? -kPi / 2 : kPi / 2;
      add(a);
    }
  }

  /// The agent's box at frame f, or nothing when it does not exist yet.
  std::optional<Box3D> box_at(const Agent& a, int f) const {
    const int t = f - a.birth;
    if (t < 0) return std::nullopt;
    // Constant speed with a constant turn rate: integrate the heading in closed form.
    double x = a.x, z = a.z;
    const double speed = std::hypot(a.vx, a.vz);
    const double h0 = std::atan2(a.vz, a.vx);  // direction of motion in (x, z)
    if (std::abs(a.turn) < 1e-9) {
      x += a.vx * t;
      z += a.vz * t;
    } else {
      x += speed / a.turn * (std::sin(h0 + a.turn * t) - std::sin(h0));
      z -= speed / a.turn * (std::cos(h0 + a.turn * t) - std::cos(h0));
    }
    const double heading = speed == 0.0 ? a.parked_yaw : h0 + a.turn * t;
    Box3D b;
    b.x = x;
    b.y = kGroundY;
    b.z = z;
    // Box3D's length axis is (cos yaw, -sin yaw) in (x, z): motion direction (cos h, sin h) gives yaw = -h.
    b.yaw = wrap_angle(-heading);
    b.l = a.l;
    b.w = a.w;
    b.h = a.h;
    return b;
  }

  /// The agent's velocity over the ground at frame f, (vx, vz) metres per frame in the world frame.
  static Eigen::Vector2d velocity_at(const Agent& a, int f) {
    const double speed = std::hypot(a.vx, a.vz);
    const double heading = std::atan2(a.vz, a.vx) + a.turn * (f - a.birth);
    return {speed * std::cos(heading), speed * std::sin(heading)};
  }

  /// A world-frame velocity (metres per frame) as a detector reports it: in the sensor's axes, per second,
  /// with noise.
  Eigen::Vector2d detected_velocity(const Eigen::Vector2d& world) {
    const Eigen::Vector3d v = camera_from_world_.rotation * Eigen::Vector3d(world.x(), 0.0, world.y());
    std::normal_distribution<double> noise(0.0, o_.velocity_noise_m > 0 ? o_.velocity_noise_m : 1e-300);
    const double nx = o_.velocity_noise_m > 0 ? noise(velocity_rng_) : 0.0;
    const double nz = o_.velocity_noise_m > 0 ? noise(velocity_rng_) : 0.0;
    return Eigen::Vector2d(v.x() + nx, v.z() + nz) / o_.frame_period_s;
  }

  void emit(const Agent& a, int f, SimulatedSequence& seq) {
    std::optional<Box3D> b = box_at(a, f);
    if (b && !seq.poses.empty()) b = transform_box(camera_from_world_, *b);  // into this frame's sensor frame
    if (!b || b->z > o_.max_range_m || b->z < 2.0) return;
    const auto proj = project(*b);
    if (!proj || proj->second > 0.8) return;
    const Eigen::Vector3d shift = tile_shift(tile_offset(a.id), seq);
    io::KittiObject gt;
    gt.frame = f;
    gt.track_id = a.id;
    gt.type = class_name(a, o_.dataset != nullptr ? *o_.dataset : kitti_dataset());
    // KITTI tracking's truncation levels: 0 (none), 1 (partly), 2 (largely) from the fraction outside the image.
    gt.truncated = proj->second < 0.05 ? 0.0 : proj->second < 0.4 ? 1.0 : 2.0;
    gt.occluded = 0;
    gt.alpha = wrap_angle(b->yaw - std::atan2(b->x, b->z));
    gt.bbox_2d = proj->first;
    gt.box = shifted(*b, shift);
    seq.ground_truth.push_back(gt);
    // Detection, with noise, misses and heading flips; farther objects are detected worse.
    const double range_factor = 1.0 + b->z / 40.0;
    if (chance(o_.miss_rate * range_factor)) return;
    io::FrameDetection det;
    det.frame = f;
    Detection& d = det.detection;
    d.class_id = class_id(a.kind);
    d.box = *b;
    d.box.x += normal(o_.position_noise_m * range_factor);
    d.box.z += normal(o_.position_noise_m * range_factor);
    d.box.y += normal(0.5 * o_.position_noise_m);
    d.box.l = std::max(0.2, d.box.l + normal(o_.size_noise_m));
    d.box.w = std::max(0.2, d.box.w + normal(o_.size_noise_m));
    d.box.h = std::max(0.2, d.box.h + normal(o_.size_noise_m));
    d.box.yaw = wrap_angle(d.box.yaw + normal(o_.yaw_noise_rad) + (chance(o_.yaw_flip_rate) ? kPi : 0.0));
    d.score = std::clamp(0.85 - 0.006 * b->z + normal(0.12), 0.0, 1.0);
    const auto dproj = project(d.box);
    d.bbox_2d = dproj ? dproj->first : proj->first;
    d.alpha = wrap_angle(d.box.yaw - std::atan2(d.box.x, d.box.z));
    d.box = shifted(d.box, shift);
    d.velocity = detected_velocity(velocity_at(a, f));
    seq.detections.push_back(det);
  }

  /// Objects are dealt round the tiles by ID; tile k is the road seen from 80 k metres along x (camera
  /// quantities, 2D boxes and alpha, stay those of the tile's own view).
  [[nodiscard]] double tile_offset(int id) const noexcept { return kTileSpacing * (id % std::max(o_.tiles, 1)); }

  /// A tile's offset along the world's x axis in this frame's sensor axes: the tiles are copies of the road
  /// in the world, so with a turning ego they turn with the world, as the poses say, not with the sensor.
  [[nodiscard]] Eigen::Vector3d tile_shift(double offset, const SimulatedSequence& seq) const {
    if (seq.poses.empty() || offset == 0.0) return {offset, 0.0, 0.0};
    return camera_from_world_.rotation * Eigen::Vector3d(offset, 0.0, 0.0);
  }

  /// `b` moved by `shift`; an axis the shift leaves alone is not touched (adding 0.0 would turn a -0.0 into
  /// 0.0, and the files of scenes without a turning ego stay the same to the byte).
  static Box3D shifted(Box3D b, const Eigen::Vector3d& shift) noexcept {
    b.x += shift.x();
    if (shift.y() != 0.0) b.y += shift.y();
    if (shift.z() != 0.0) b.z += shift.z();
    return b;
  }

  void emit_false_positives(int f, SimulatedSequence& seq) {
    std::poisson_distribution<int> count(o_.false_positives_per_frame);
    const int n = o_.false_positives_per_frame > 0 ? count(rng_) : 0;
    for (int i = 0; i < n; ++i) {
      Agent a{chance(0.6) ? Kind::kCar : chance(0.5) ? Kind::kPedestrian : Kind::kCyclist};
      size(a);
      Box3D b{uniform(-15, 15), kGroundY + normal(0.1), uniform(5, o_.max_range_m), uniform(-kPi, kPi), a.l, a.w, a.h};
      const auto proj = project(b);
      if (!proj) continue;
      io::FrameDetection det;
      det.frame = f;
      det.detection.class_id = class_id(a.kind);
      det.detection.box = b;
      det.detection.score = std::clamp(0.3 + normal(0.15), 0.0, 1.0);
      det.detection.bbox_2d = proj->first;
      det.detection.alpha = wrap_angle(b.yaw - std::atan2(b.x, b.z));
      det.detection.velocity = detected_velocity(Eigen::Vector2d::Zero());
      if (o_.tiles > 1) {
        const double offset = kTileSpacing * static_cast<double>(rng_() % static_cast<unsigned>(o_.tiles));
        det.detection.box = shifted(det.detection.box, tile_shift(offset, seq));
      }
      seq.detections.push_back(det);
    }
  }

  const ScenarioOptions& o_;
  std::mt19937_64 rng_;
  std::mt19937_64 velocity_rng_;      // the detections' velocity noise: apart, so the scene does not depend on it
  RigidTransform camera_from_world_;  // this frame's, with a moving ego
  std::vector<Agent> agents_;
};

void check(const ScenarioOptions& o) {
  const auto prob = [](double p, const char* name) {
    if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument(fmt::format("{} must be in [0, 1], got {}", name, p));
  };
  const auto count = [](int n, const char* name) {
    if (n < 0) throw std::invalid_argument(fmt::format("{} must not be negative, got {}", name, n));
  };
  count(o.sequences, "sequences");
  count(o.frames, "frames");
  if (o.frames > io::kMaxFrame + 1) {
    throw std::invalid_argument(
        fmt::format("frames must be at most {} (the readers' limit), got {}", io::kMaxFrame + 1, o.frames));
  }
  count(o.cars, "cars");
  count(o.pedestrians, "pedestrians");
  count(o.cyclists, "cyclists");
  count(o.parked_cars, "parked_cars");
  if (!(o.frame_period_s > 0.0 && std::isfinite(o.frame_period_s)))
    throw std::invalid_argument(fmt::format("frame_period_s must be a positive number, got {}", o.frame_period_s));
  if (!(o.velocity_noise_m >= 0.0 && std::isfinite(o.velocity_noise_m)))
    throw std::invalid_argument(fmt::format("velocity_noise_m must not be negative, got {}", o.velocity_noise_m));
  if (!std::isfinite(o.ego_speed_mps) || !std::isfinite(o.ego_yaw_rate))
    throw std::invalid_argument("ego_speed_mps and ego_yaw_rate must be finite");
  count(o.crossing_pairs, "crossing_pairs");
  prob(o.van_fraction, "van_fraction");
  prob(o.miss_rate, "miss_rate");
  prob(o.yaw_flip_rate, "yaw_flip_rate");
  if (!(o.false_positives_per_frame >= 0.0 && o.false_positives_per_frame < 1000.0)) {
    throw std::invalid_argument("false_positives_per_frame must be in [0, 1000)");
  }
  for (double sd : {o.position_noise_m, o.size_noise_m, o.yaw_noise_rad}) {
    if (!(sd >= 0.0 && sd < 100.0)) throw std::invalid_argument("noise levels must be in [0, 100)");
  }
  if (o.tiles < 1 || o.tiles > 10000)
    throw std::invalid_argument(fmt::format("tiles must be in 1..10000, got {}", o.tiles));
  if (!(o.max_range_m > 2.0 && o.max_range_m < 1000.0)) throw std::invalid_argument("max_range_m must be in (2, 1000)");
}

}  // namespace

const std::array<double, 12>& camera_p2() noexcept {
  static constexpr std::array<double, 12> kP2{7.215377e+02, 0.0,          6.095593e+02, 4.485728e+01,
                                              0.0,          7.215377e+02, 1.728540e+02, 2.163791e-01,
                                              0.0,          0.0,          1.0,          2.745884e-03};
  return kP2;
}

std::vector<SimulatedSequence> simulate(const ScenarioOptions& options) {
  check(options);
  std::vector<SimulatedSequence> out;
  for (int s = 0; s < options.sequences; ++s) {
    Generator gen(options, options.seed * 1000003ULL + static_cast<std::uint64_t>(s));
    out.push_back(gen.run(fmt::format("{:04d}", s)));
  }
  return out;
}

void write_scenario(const std::vector<SimulatedSequence>& sequences, const std::filesystem::path& dir) {
  fmt::memory_buffer seqmap;
  for (const SimulatedSequence& s : sequences) {
    fmt::memory_buffer gt;
    for (const io::KittiObject& o : s.ground_truth) {
      fmt::format_to(
          std::back_inserter(gt),
          "{} {} {} {:.2f} {} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f}\n",
          o.frame, o.track_id, o.type, o.truncated, o.occluded, o.alpha, o.bbox_2d[0], o.bbox_2d[1], o.bbox_2d[2],
          o.bbox_2d[3], o.box.h, o.box.w, o.box.l, o.box.x, o.box.y, o.box.z, o.box.yaw);
    }
    fmt::memory_buffer det;
    for (const io::FrameDetection& fd : s.detections) {
      const Detection& d = fd.detection;
      fmt::format_to(
          std::back_inserter(det),
          "{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n",
          fd.frame, d.class_id, d.bbox_2d[0], d.bbox_2d[1], d.bbox_2d[2], d.bbox_2d[3], d.score, d.box.h, d.box.w,
          d.box.l, d.box.x, d.box.y, d.box.z, d.box.yaw, d.alpha);
    }
    io::write_file_atomic(dir / "label_02" / (s.name + ".txt"), fmt::to_string(gt));
    io::write_file_atomic(dir / "detection" / (s.name + ".txt"), fmt::to_string(det));
    if (!s.poses.empty()) io::write_poses(dir / "poses" / (s.name + ".txt"), s.poses);
    int last = 0;
    for (const io::KittiObject& o : s.ground_truth) last = std::max(last, o.frame);
    for (const io::FrameDetection& fd : s.detections) last = std::max(last, fd.frame);
    fmt::format_to(std::back_inserter(seqmap), "{} empty {:06d} {:06d}\n", s.name, 0, last + 1);
  }
  io::write_file_atomic(dir / "seqmap.txt", fmt::to_string(seqmap));
}

}  // namespace mot3d::sim
