#pragma once
/// \file
/// The project's one worker pool (the pipeline's runs, the nuScenes evaluation's classes): tasks claimed
/// in a given order by up to `threads` threads, each thread with state of its own, and errors reported as a
/// serial run in index order would report them.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <numeric>
#include <optional>
#include <span>
#include <thread>
#include <vector>

namespace mot3d::detail {

/// 0..n-1 by decreasing weight, ties in index order: the order that keeps workers busy to the end (a big
/// task claimed last would leave the others idle).
inline std::vector<std::size_t> largest_first(std::span<const std::uintmax_t> weight) {
  std::vector<std::size_t> order(weight.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return weight[a] > weight[b]; });
  return order;
}

/// Runs work(i) for every i of `order` (a permutation of 0..n-1, claimed in its order) on up to `threads`
/// threads, the calling thread among them. `make_worker()` is called once on each thread and returns that
/// thread's `work`, so per-thread state (trackers, buffers) lives in what it captures.
///
/// Every task runs even when some throw; then the exception of the lowest i is rethrown once all threads
/// have stopped. That is the error a serial run in index order reports first, whatever the thread count
/// and the timing.
template <typename MakeWorker>
void parallel_for(std::span<const std::size_t> order, int threads, MakeWorker&& make_worker) {
  const std::size_t n = order.size();
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(n);
  std::exception_ptr setup_error;  // a worker that could not be made (every thread makes the same kind)
  std::atomic_flag setup_failed;
  const auto run = [&] {
    std::optional<decltype(make_worker())> work;
    try {
      work.emplace(make_worker());
    } catch (...) {
      if (!setup_failed.test_and_set()) setup_error = std::current_exception();
      return;
    }
    for (std::size_t k = next++; k < n; k = next++) {
      try {
        (*work)(order[k]);
      } catch (...) {
        errors[order[k]] = std::current_exception();
      }
    }
  };
  const std::size_t helpers = std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), n) - (n > 0);
  {
    std::vector<std::jthread> pool;
    pool.reserve(helpers);
    for (std::size_t t = 0; t < helpers; ++t) pool.emplace_back(run);
    run();
  }  // joined here
  if (setup_error) std::rethrow_exception(setup_error);
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace mot3d::detail
