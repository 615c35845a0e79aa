#pragma once
//! \file parallel.h
//! Work spread over threads without changing the result.
//!
//! `parallel_for(n, threads, f)` calls f(i) once for every i in [0, n), on up to `threads`
//! threads made for the call (the calling thread waits; with one thread it does the work itself).
//! Which thread runs which index is left to chance, so f must write only to slots of its own
//! index (and to thread-local scratch): then
//! the outcome is the same for any number of threads, which is how coarsening stays
//! deterministic (the same bytes for 1 and 2 threads). An exception thrown by f is rethrown
//! after every thread has stopped (the one of the lowest index when several throw).

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace quadlasso {

//! The number of threads "all cores" means here (at least 1).
inline int hardware_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

template <class F>
void parallel_for(std::size_t n, int threads, F&& f) {
  const std::size_t workers = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, threads)));
  if (workers <= 1) {
    for (std::size_t i = 0; i < n; ++i) f(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(n);
  std::atomic<bool> failed{false};
  auto work = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= n) return;
      if (failed.load(std::memory_order_relaxed)) continue;
      try {
        f(i);
      } catch (...) {
        errors[i] = std::current_exception();
        failed.store(true, std::memory_order_relaxed);
      }
    }
  };
  // The calling thread only waits: thread-local scratch (sized by the mesh) lives as long as its
  // thread, so work done here would keep one copy of every phase's scratch for the whole run.
  std::vector<std::thread> pool;
  pool.reserve(workers);
  for (std::size_t t = 0; t < workers; ++t) pool.emplace_back(work);
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace quadlasso
