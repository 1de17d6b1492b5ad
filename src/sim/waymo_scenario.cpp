#include "mot3d/sim/waymo_scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/waymo.hpp"

namespace mot3d::sim {
namespace {

using io::WaymoType;

struct Agent {
  WaymoType type = WaymoType::kVehicle;
  double x = 0, y = 0, z = 0, heading = 0;  // world frame at frame 0
  double speed = 0, yaw_rate = 0;
  double length = 0, width = 0, height = 0;
  std::string label_id;
  int track = 0;  // the simulated tracker's current track number for it
};

struct Pose {
  double x = 0, y = 0, yaw = 0;
};

class Generator {
 public:
  explicit Generator(const WaymoScenarioOptions& o) : o_(o), rng_(o.seed) {}

  WaymoScenarioSummary write(const std::filesystem::path& dir) {
    WaymoScenarioSummary s;
    std::string gt, pred;
    dets_.clear();
    std::filesystem::create_directories(dir / "poses");
    for (int c = 0; c < o_.contexts; ++c) {
      const std::string name = fmt::format("mot3d_sim_{}_{}", o_.seed, c);
      std::string poses;
      context(name, c, gt, pred, poses, s);
      io::write_file_atomic(dir / "poses" / (name + ".txt"), poses);
      ++s.contexts;
    }
    io::write_file_atomic(dir / "gt.bin", gt);
    io::write_file_atomic(dir / "pred.bin", pred);
    io::write_file_atomic(dir / "detections.bin", dets_);
    return s;
  }

 private:
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  double normal(double sd) { return sd > 0 ? std::normal_distribution<double>(0.0, sd)(rng_) : 0.0; }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

  Pose ego(int frame) const {
    // Constant speed and yaw rate, integrated exactly (an arc).
    const double t = 0.1 * frame, w = o_.ego_yaw_rate, v = o_.ego_speed_mps;
    if (std::abs(w) < 1e-9) return {v * t, 0.0, 0.0};
    return {v / w * std::sin(w * t), v / w * (1.0 - std::cos(w * t)), w * t};
  }

  Agent agent(WaymoType type, const std::string& context, int k) {
    Agent a;
    a.type = type;
    const Pose near = ego(static_cast<int>(uniform(0, o_.frames)));
    const double r = uniform(5.0, o_.max_range_m), bearing = uniform(-std::numbers::pi, std::numbers::pi);
    a.x = near.x + r * std::cos(bearing);
    a.y = near.y + r * std::sin(bearing);
    a.heading = uniform(-std::numbers::pi, std::numbers::pi);
    switch (type) {
      case WaymoType::kVehicle:
        a.length = uniform(4.0, 5.2), a.width = uniform(1.8, 2.1), a.height = uniform(1.4, 1.9);
        a.speed = chance(0.3) ? 0.0 : uniform(2.0, 12.0);
        break;
      case WaymoType::kPedestrian:
        a.length = uniform(0.6, 1.0), a.width = uniform(0.6, 1.0), a.height = uniform(1.5, 1.9);
        a.speed = uniform(0.0, 1.6);
        break;
      case WaymoType::kCyclist:
        a.length = uniform(1.6, 2.0), a.width = uniform(0.6, 0.9), a.height = uniform(1.5, 1.9);
        a.speed = uniform(2.0, 6.0);
        break;
      default:  // a sign
        a.length = uniform(0.1, 0.3), a.width = uniform(0.5, 0.9), a.height = uniform(0.5, 1.0);
        break;
    }
    a.yaw_rate = a.speed > 0 ? normal(0.05) : 0.0;
    a.z = type == WaymoType::kSign ? uniform(1.5, 2.5) : 0.5 * a.height;
    a.label_id = fmt::format("{}-{}-{}", context, static_cast<int>(type), k);
    a.track = next_track_++;
    return a;
  }

  void context(
      const std::string& name, int c, std::string& gt, std::string& pred, std::string& poses, WaymoScenarioSummary& s) {
    std::vector<Agent> agents;
    int k = 0;
    for (const auto& [type, n] : {std::pair{WaymoType::kVehicle, o_.vehicles},
                                  {WaymoType::kPedestrian, o_.pedestrians},
                                  {WaymoType::kCyclist, o_.cyclists},
                                  {WaymoType::kSign, o_.signs}}) {
      for (int i = 0; i < n; ++i) agents.push_back(agent(type, name, k++));
    }
    const std::int64_t start = 1'500'000'000'000'000 + static_cast<std::int64_t>(c) * 1'000'000'000;
    for (int f = 0; f < o_.frames; ++f) {
      const std::int64_t t = start + static_cast<std::int64_t>(f) * 100'000;
      const Pose e = ego(f);
      const double ce = std::cos(e.yaw), se = std::sin(e.yaw);
      poses += fmt::format("{} {} {} 0 {} {} {} 0 {} 0 0 1 0\n", t, ce, -se, e.x, se, ce, e.y);
      ++s.frames;
      for (Agent& a : agents) {
        // The agent's world pose at this frame, then the vehicle frame's.
        const double dt = 0.1 * f;
        const double heading = a.heading + a.yaw_rate * dt;
        const double dist = a.speed * dt;
        const double mid = a.heading + 0.5 * a.yaw_rate * dt;
        const double wx = a.x + dist * std::cos(mid), wy = a.y + dist * std::sin(mid);
        const double dx = wx - e.x, dy = wy - e.y;
        io::WaymoObject o;
        o.context_name = name;
        o.timestamp_micros = t;
        o.center_x = ce * dx + se * dy;
        o.center_y = -se * dx + ce * dy;
        o.center_z = a.z;
        o.length = a.length;
        o.width = a.width;
        o.height = a.height;
        o.heading = std::remainder(heading - e.yaw, 2.0 * std::numbers::pi);
        o.type = a.type;
        const double range = std::hypot(o.center_x, o.center_y, o.center_z);
        if (range > o_.max_range_m) continue;
        o.id = a.label_id;
        o.tracking_difficulty = o.detection_difficulty = chance(range > 50.0 ? 0.5 : o_.level2_rate) ? 2 : 1;
        o.num_lidar_points = std::max(1, static_cast<int>(4000.0 / (1.0 + range)));
        io::append_waymo_object(gt, o);
        ++s.ground_truth_boxes;
        // The simulated tracker.
        if (chance(o_.miss_rate * (0.5 + range / 50.0))) continue;
        if (chance(o_.id_switch_rate)) a.track = next_track_++;
        // Errors grow with range and shrink with the box (a sign's is a tenth of a car's at most).
        const double sd = (0.03 + 0.003 * range) * std::clamp(a.length / 4.5, 0.1, 1.0);
        io::WaymoObject p = o;
        p.center_x += normal(sd);
        p.center_y += normal(sd);
        p.center_z += normal(0.5 * sd);
        p.length *= std::exp(normal(0.04));
        p.width *= std::exp(normal(0.04));
        p.height *= std::exp(normal(0.04));
        p.heading += normal(0.03);
        if ((p.type == WaymoType::kPedestrian || p.type == WaymoType::kCyclist) && chance(o_.type_confusion_rate)) {
          p.type = p.type == WaymoType::kPedestrian ? WaymoType::kCyclist : WaymoType::kPedestrian;
        }
        p.id = fmt::format("track-{}", a.track);
        p.tracking_difficulty = p.detection_difficulty = 0;
        p.num_lidar_points = 0;
        const double error = std::hypot(p.center_x - o.center_x, p.center_y - o.center_y) / sd;
        p.score = static_cast<float>(std::clamp(0.95 - 0.12 * error - 0.002 * range + normal(0.08), 0.0, 1.0));
        if (chance(0.15)) p.score = std::round(p.score * 100.0f) / 100.0f;  // ties, and scores on a cutoff
        emit(pred, p, s);
        if (chance(o_.ghost_rate)) {  // a near-duplicate under another track ID: two tracks want one object
          io::WaymoObject g = p;
          g.center_x += normal(2.0 * sd);
          g.center_y += normal(2.0 * sd);
          g.id = fmt::format("ghost-{}", next_track_++);
          g.score = static_cast<float>(std::clamp(p.score - uniform(0.0, 0.3), 0.0, 1.0));
          emit(pred, g, s);
        }
        if (chance(o_.duplicate_rate)) {
          p.center_x += 3.0;
          emit(pred, p, s);
        }
      }
      std::poisson_distribution<int> clutter(o_.false_positives_per_frame);
      for (int n = clutter(rng_); n > 0; --n) {
        io::WaymoObject p;
        p.context_name = name;
        p.timestamp_micros = t;
        const double r = uniform(3.0, o_.max_range_m), bearing = uniform(-std::numbers::pi, std::numbers::pi);
        p.center_x = r * std::cos(bearing);
        p.center_y = r * std::sin(bearing);
        const double u = uniform(0.0, 1.0);
        p.type = u < 0.6   ? WaymoType::kVehicle
                 : u < 0.8 ? WaymoType::kPedestrian
                 : u < 0.9 ? WaymoType::kCyclist
                           : WaymoType::kSign;
        p.length = p.type == WaymoType::kVehicle ? 4.5 : 0.9;
        p.width = p.type == WaymoType::kVehicle ? 1.9 : 0.8;
        p.height = 1.6;
        p.center_z = 0.8;
        p.heading = uniform(-std::numbers::pi, std::numbers::pi);
        p.id = fmt::format("clutter-{}", next_track_++);
        p.score = static_cast<float>(uniform(0.0, 0.6));
        p.overlap_with_nlz = chance(o_.nlz_rate);
        emit(pred, p, s);
      }
    }
  }

  /// A box of the simulated tracker, also as a detection (no ID) for `mot3d track --format waymo`.
  void emit(std::string& pred, io::WaymoObject& p, WaymoScenarioSummary& s) {
    io::append_waymo_object(pred, p);
    ++s.prediction_boxes;
    std::string id;
    id.swap(p.id);
    io::append_waymo_object(dets_, p);
    id.swap(p.id);
  }

  const WaymoScenarioOptions& o_;
  std::string dets_;
  std::mt19937_64 rng_;
  int next_track_ = 0;
};

}  // namespace

WaymoScenarioSummary write_waymo_scenario(const WaymoScenarioOptions& options, const std::filesystem::path& dir) {
  if (options.contexts < 1 || options.frames < 1) {
    throw std::invalid_argument(
        fmt::format("need at least one context and one frame, got {} and {}", options.contexts, options.frames));
  }
  for (const double p : {options.miss_rate, options.nlz_rate, options.id_switch_rate, options.duplicate_rate,
                         options.ghost_rate, options.type_confusion_rate, options.level2_rate}) {
    if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument(fmt::format("a rate must lie in [0, 1], got {}", p));
  }
  if (!(options.false_positives_per_frame >= 0.0 && std::isfinite(options.false_positives_per_frame))) {
    throw std::invalid_argument("the false positives a frame must be finite and >= 0");
  }
  return Generator(options).write(dir);
}

}  // namespace mot3d::sim
