#include "luxfield/util/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include <unistd.h>

#include "luxfield/util/error.h"

namespace luxfield {
namespace {
std::unique_ptr<tbb::global_control>& control() {
  static std::unique_ptr<tbb::global_control> c;
  return c;
}
std::atomic<InterruptCheck> gInterruptCheck{nullptr};
std::thread::id gInterruptThread;
std::atomic<int64_t> gLastCheck{0};  // steady clock, ns

}  // namespace

void checkInterrupt() {
  const InterruptCheck check = gInterruptCheck.load(std::memory_order_relaxed);
  if (!check || std::this_thread::get_id() != gInterruptThread) return;
  const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::steady_clock::now().time_since_epoch())
                          .count();
  if (now - gLastCheck.load(std::memory_order_relaxed) < 50'000'000) return;
  gLastCheck.store(now, std::memory_order_relaxed);
  if (check()) throw Interrupted();
}

void setInterruptCheck(InterruptCheck check) {
  gInterruptThread = std::this_thread::get_id();
  gInterruptCheck = check;
}

void setThreadCount(int threads) {
  if (threads < 0) fail("thread count must be >= 0, got {}", threads);
  control().reset();
  if (threads > 0)
    control() = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      static_cast<size_t>(threads));
}

int threadCount() {
  return static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

double physicalMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 0.0;
}

bool parallelCancelled() { return tbb::is_current_task_group_canceling(); }

void parallelForRange(int64_t begin, int64_t end, int64_t grain,
                      const std::function<void(int64_t, int64_t)>& body) {
  if (end <= begin) return;
  tbb::parallel_for(
      tbb::blocked_range<int64_t>(begin, end, static_cast<size_t>(std::max<int64_t>(grain, 1))),
      [&](const tbb::blocked_range<int64_t>& r) {
        checkInterrupt();
        body(r.begin(), r.end());
      });
}

void parallelInvoke(const std::function<void()>& a, const std::function<void()>& b) {
  tbb::parallel_invoke(
      [&] {
        checkInterrupt();
        a();
      },
      [&] {
        checkInterrupt();
        b();
      });
}

}  // namespace luxfield
