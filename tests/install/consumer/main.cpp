// Tracks one car for three frames with an installed mot3d; prints the track ID it got.
#include <cstdio>
#include <vector>

#include <mot3d/track/presets.hpp>
#include <mot3d/track/tracker.hpp>

int main() {
  mot3d::Tracker tracker(mot3d::find_preset("kitti-2020")->find("Car")->config);
  mot3d::Detection d;
  d.box = mot3d::Box3D{0.0, 1.6, 10.0, 0.0, 4.0, 1.8, 1.5};
  std::int64_t id = 0;
  for (int f = 0; f < 3; ++f) {
    const std::vector<mot3d::Detection> frame{d};
    for (const mot3d::Track& t : tracker.update(frame)) id = t.id;
  }
  std::printf("track %lld\n", static_cast<long long>(id));
  return id == 1 ? 0 : 1;
}
