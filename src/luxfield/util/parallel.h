// Parallel loops on oneTBB. Work is split into index ranges; a body that needs randomness
// seeds an Rng from its index, never from the thread, so results are reproducible.
#pragma once

#include <cstdint>
#include <functional>

namespace luxfield {

// Limits the worker threads for the rest of the process (0 = all cores).
void setThreadCount(int threads);
int threadCount();

// Calls body(begin, end) on disjoint subranges covering [begin, end), in parallel.
void parallelForRange(int64_t begin, int64_t end, int64_t grain,
                      const std::function<void(int64_t, int64_t)>& body);

// Calls body(i) for every i in [begin, end), in parallel.
template <typename F>
void parallelFor(int64_t begin, int64_t end, F&& body, int64_t grain = 1) {
  parallelForRange(begin, end, grain, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) body(i);
  });
}

}  // namespace luxfield
