// Parallel loops over TBB with a thread count the command line controls. Work is split into
// fixed blocks and every block writes only its own output, so results never depend on the
// number of threads or on scheduling.
#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>

namespace ml {

// Sets the number of worker threads for the rest of the process (0 = all cores).
void set_thread_count(int n);
int thread_count();
// f(begin, end) over [0, n) in blocks of `grain` items.
void parallel_for(size_t n, size_t grain, const std::function<void(size_t, size_t)>& f);
// a = max(a, v), lock-free (per-block figures such as the largest cut, merged across threads).
inline void atomic_max(std::atomic<uint64_t>& a, uint64_t v) {
  uint64_t cur = a.load(std::memory_order_relaxed);
  while (cur < v && !a.compare_exchange_weak(cur, v, std::memory_order_relaxed)) {
  }
}

}  // namespace ml
