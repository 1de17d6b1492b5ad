#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "mot3d/geometry/overlap.hpp"

namespace {

using mot3d::Box3D;

std::vector<Box3D> boxes(int n, double spread) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> pos(-spread, spread), yaw(-3.14, 3.14), s(0.5, 1.0);
  std::vector<Box3D> out;
  for (int i = 0; i < n; ++i)
    out.push_back(
        {pos(rng), 1.6 + 0.1 * pos(rng) / spread, 20 + pos(rng), yaw(rng), 4 * s(rng), 1.8 * s(rng), 1.5 * s(rng)});
  return out;
}

// Overlapping pairs: the polygon clipping path.
void BM_Iou3dOverlapping(benchmark::State& state) {
  const auto a = boxes(256, 1.0);
  const auto b = boxes(256, 1.0);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(mot3d::iou_3d(a[i & 255], b[(i * 7) & 255]));
    ++i;
  }
}
BENCHMARK(BM_Iou3dOverlapping);

// Mostly distant pairs: the gate returns before any polygon work.
void BM_Iou3dGatedFar(benchmark::State& state) {
  const auto a = boxes(256, 40.0);
  const auto b = boxes(256, 40.0);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(mot3d::iou_3d(a[i & 255], b[(i * 7) & 255]));
    ++i;
  }
}
BENCHMARK(BM_Iou3dGatedFar);

void BM_Giou3d(benchmark::State& state) {
  const auto a = boxes(256, 2.0);
  const auto b = boxes(256, 2.0);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(mot3d::giou_3d(a[i & 255], b[(i * 7) & 255]));
    ++i;
  }
}
BENCHMARK(BM_Giou3d);

}  // namespace
