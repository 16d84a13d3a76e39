#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "controller/uses.hpp"

namespace gaitcoach::controller {

// Runs fn(i) for i in [0, n) on up to `threads` threads and returns the results in index order.
// Each task must depend only on its index (its own seed): then the results are the same at any
// thread count. The first exception thrown by a task is rethrown here.
template <typename T>
std::vector<T> parallel_map(std::size_t n, int threads, const std::function<T(std::size_t)>& fn) {
  std::vector<T> results(n);
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) {
      try {
        results[i] = fn(i);
      } catch (...) {
        std::lock_guard lock(error_mutex);
        if (!error) error = std::current_exception();
        next = n;
      }
    }
  };
  const int count = std::max(1, std::min<int>(threads, static_cast<int>(n)));
  std::vector<std::thread> pool;
  for (int t = 1; t < count; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return results;
}

// The default thread count: the machine's cores.
inline int default_threads() {
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace gaitcoach::controller
