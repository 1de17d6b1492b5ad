#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "mot3d/assign/linear_assignment.hpp"

namespace {

std::vector<double> random_costs(int n) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> c(static_cast<std::size_t>(n) * n);
  for (double& v : c) v = u(rng);
  return c;
}

void BM_Hungarian(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto c = random_costs(n);
  mot3d::LinearAssignmentSolver solver;
  std::vector<int> r2c(n);
  for (auto _ : state) {
    solver.solve({c.data(), n, n}, false, r2c);
    benchmark::DoNotOptimize(r2c.data());
  }
}
BENCHMARK(BM_Hungarian)->Arg(10)->Arg(100);

void BM_Greedy(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto c = random_costs(n);
  std::vector<int> r2c(n), scratch;
  for (auto _ : state) {
    mot3d::greedy_assignment({c.data(), n, n}, false, r2c, scratch);
    benchmark::DoNotOptimize(r2c.data());
  }
}
BENCHMARK(BM_Greedy)->Arg(10)->Arg(100);

}  // namespace
