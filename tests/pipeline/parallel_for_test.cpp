#include "mot3d/detail/parallel_for.hpp"

#include <atomic>
#include <memory>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace mot3d::detail {
namespace {

std::vector<std::size_t> reversed(std::size_t n) {
  std::vector<std::size_t> order(n);
  std::iota(order.rbegin(), order.rend(), std::size_t{0});
  return order;
}

TEST(ParallelFor, RunsEveryTaskOnceWithStateOfItsOwnPerThread) {
  for (const std::size_t n : {0u, 1u, 5u, 200u}) {
    for (const int threads : {1, 2, 3, 8}) {
      std::vector<std::atomic<int>> runs(n);
      std::atomic<int> workers{0};
      std::atomic<std::size_t> done_by_workers{0};
      const std::vector<std::size_t> order = reversed(n);
      parallel_for(order, threads, [&] {
        ++workers;
        // Each worker counts its own tasks; were the state shared between threads the total would race.
        struct Counter {
          std::atomic<std::size_t>* total;
          std::size_t mine = 0;
          ~Counter() { *total += mine; }
        };
        return [&runs, counter = std::make_shared<Counter>(Counter{&done_by_workers})](std::size_t i) {
          ++runs[i];
          ++counter->mine;
        };
      });
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(runs[i].load(), 1) << "task " << i << ", " << threads << " threads";
      EXPECT_EQ(done_by_workers.load(), n);
      EXPECT_GE(workers.load(), n > 0 ? 1 : 0);
      EXPECT_LE(workers.load(), std::max(1, std::min(threads, static_cast<int>(n))));
    }
  }
}

TEST(ParallelFor, OneThreadRunsTheTasksInTheGivenOrder) {
  const std::vector<std::size_t> order = {3, 0, 4, 1, 2};
  std::vector<std::size_t> seen;
  parallel_for(order, 1, [&] { return [&](std::size_t i) { seen.push_back(i); }; });
  EXPECT_EQ(seen, order);
}

TEST(ParallelFor, RethrowsTheLowestIndexErrorAfterRunningEveryTask) {
  // Tasks claimed from the highest index down: the first failure claimed (50) is not the one reported.
  const std::vector<std::size_t> order = reversed(64);
  for (const int threads : {1, 2, 4}) {
    for (int repeat = 0; repeat < 20; ++repeat) {
      std::atomic<int> ran{0};
      try {
        parallel_for(order, threads, [&] {
          return [&](std::size_t i) {
            ++ran;
            if (i == 50 || i == 7 || i == 31) throw std::runtime_error("task " + std::to_string(i));
          };
        });
        FAIL() << "no exception";
      } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "task 7") << threads << " threads";
      }
      EXPECT_EQ(ran.load(), 64);
    }
  }
}

TEST(ParallelFor, AWorkerThatCannotBeMadeIsReported) {
  const std::vector<std::size_t> order = reversed(10);
  for (const int threads : {1, 2}) {
    std::mutex m;
    int made = 0;
    EXPECT_THROW(parallel_for(order, threads,
                              [&] {
                                const std::lock_guard lock(m);
                                if (made++ == 0) throw std::invalid_argument("no worker");
                                return [](std::size_t) {};
                              }),
                 std::invalid_argument);
  }
}

TEST(ParallelFor, LargestFirstKeepsTiesInIndexOrder) {
  const std::vector<std::uintmax_t> weight = {5, 9, 5, 1, 9};
  EXPECT_EQ(largest_first(weight), (std::vector<std::size_t>{1, 4, 0, 2, 3}));
}

}  // namespace
}  // namespace mot3d::detail
