// SPDX-License-Identifier: MIT
// curio/util/parallel.hpp: curio's one way to spread work over threads (the renderer's rows, the
// feature extractor's images, the generator's images, the evaluation's units, the trainer's
// episodes). Header-only, so that the exported vision library can use it without linking
// an internal one.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

namespace curio {

/// `requested` threads, or one per core when it is 0 or less; never more than `items`, and
/// at least 1.
inline int thread_count(int requested, long long items = std::numeric_limits<int>::max()) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const long long wanted = requested > 0 ? requested : cores;
  return static_cast<int>(std::max(1LL, std::min(wanted, items)));
}

/// Runs `work(i, slot)` for every i in [0, n) on `threads` threads (thread_count clamps it).
/// A free thread takes the next i, so items start in order; `slot` in [0, threads) names
/// the thread, for per-thread state (an instance, a timing sum). What each item writes must
/// be its own, so the result does not depend on the thread count. After an item throws, or
/// once `stop` is set, no new item starts; the first exception is rethrown when every
/// thread has stopped. One thread runs on the caller's, with no thread made.
template <class Work>
void parallel_for(int n, int threads, Work&& work, const std::atomic<bool>* stop = nullptr) {
  threads = thread_count(threads, n);
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex failure_mutex;
  std::exception_ptr failure;
  auto drain = [&](int slot) {
    for (int i = next++; i < n && !failed && !(stop && *stop); i = next++) {
      try {
        work(i, slot);
      } catch (...) {
        std::lock_guard<std::mutex> guard(failure_mutex);
        if (!failure) failure = std::current_exception();
        failed = true;
      }
    }
  };
  if (threads == 1) {
    drain(0);
  } else {
    std::vector<std::thread> pool;
    pool.reserve(static_cast<size_t>(threads));
    for (int t = 0; t < threads; ++t) pool.emplace_back(drain, t);
    for (auto& th : pool) th.join();
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace curio
