// Parallel loops on oneTBB. Work is split into index ranges; a body that needs randomness
// seeds an Rng from its index, never from the thread, so results are reproducible.
#pragma once

#include <cstdint>
#include <functional>

#include "luxfield/util/error.h"

namespace luxfield {

// Long work can be interrupted (the Python module: Ctrl-C): a check that the parallel loops and
// Progress::advance call on the thread that installed it, at most every 50 ms; when it says so,
// they throw Interrupted, which ends the loops and unwinds the work (nothing half-written stays:
// outputs are atomic). nullptr removes it. Costs a thread-id compare per loop index elsewhere.
using InterruptCheck = bool (*)();
void setInterruptCheck(InterruptCheck check);
class Interrupted : public Error {
 public:
  Interrupted() : Error("interrupted") {}
};
// Throws Interrupted when the check installed says so (a no-op on other threads or without one).
void checkInterrupt();

// Whether the parallel loop this thread works for is being cancelled (another index threw). A
// nested loop inside a cancelled one stops early and returns normally, so a result computed
// while this is true may be incomplete: anything kept beyond the loop (a cache, a work file) must
// not be written then.
bool parallelCancelled();

// Limits the worker threads for the rest of the process (0 = all cores).
void setThreadCount(int threads);
int threadCount();

// This machine's physical memory in bytes (0 when unknown): what a job's estimated memory is
// compared with before it starts (render's photon maps, process's views).
double physicalMemoryBytes();

// Calls body(begin, end) on disjoint subranges covering [begin, end), in parallel.
void parallelForRange(int64_t begin, int64_t end, int64_t grain,
                      const std::function<void(int64_t, int64_t)>& body);

// Runs a() and b() in parallel: a fork into two disjoint pieces of work (recursive splits).
void parallelInvoke(const std::function<void()>& a, const std::function<void()>& b);

// Calls body(i) for every i in [begin, end), in parallel. Once an index has thrown (an interrupt
// on the thread that checks for one, or an error), the other threads stop at their next index:
// without that, a thread holding a long run of indices finished it before the loop could rethrow
// (Ctrl-C took minutes in a forward simulation, whose worker held half of its chunks).
template <typename F>
void parallelFor(int64_t begin, int64_t end, F&& body, int64_t grain = 1) {
  parallelForRange(begin, end, grain, [&](int64_t b, int64_t e) {
    for (int64_t i = b; i < e; ++i) {
      checkInterrupt();
      if (parallelCancelled()) return;
      body(i);
    }
  });
}

}  // namespace luxfield
