#include "luxfield/util/progress.h"

#include "luxfield/util/parallel.h"

#include <unistd.h>

#include <cstdio>

namespace luxfield {
namespace {
std::atomic<bool> gQuiet{false};
}  // namespace

void setQuiet(bool q) { gQuiet = q; }
bool quiet() { return gQuiet; }
bool progressEnabled() { return !gQuiet && isatty(STDERR_FILENO) == 1; }

Progress::Progress(std::string title, int64_t total)
    : title_(std::move(title)),
      total_(total > 0 ? total : 1),
      enabled_(progressEnabled()),
      start_(std::chrono::steady_clock::now()),
      lastDraw_(start_) {
  if (enabled_) draw(0, false);
}

Progress::~Progress() { done(); }

void Progress::advance(int64_t n) {
  const int64_t c = current_.fetch_add(n) + n;
  checkInterrupt();
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - lastDraw_ < std::chrono::milliseconds(100)) return;
  std::unique_lock lock(drawMutex_, std::try_to_lock);
  if (!lock.owns_lock() || finished_) return;
  lastDraw_ = now;
  draw(c, false);
}

void Progress::done() {
  std::lock_guard lock(drawMutex_);
  if (finished_) return;
  finished_ = true;
  if (enabled_) draw(total_, true);
}

double Progress::elapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::draw(int64_t current, bool final) {
  constexpr int kWidth = 30;
  const double fraction = std::min(1.0, static_cast<double>(current) / static_cast<double>(total_));
  const int filled = static_cast<int>(fraction * kWidth);
  char bar[kWidth + 1];
  for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '=' : (i == filled ? '>' : ' ');
  bar[kWidth] = '\0';
  const double elapsed = elapsedSeconds();
  const double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
  std::fprintf(stderr, "\r%s [%s] %3d%% %6.1fs", title_.c_str(), bar,
               static_cast<int>(fraction * 100), final ? elapsed : eta);
  if (!final)
    std::fprintf(stderr, " left");
  else
    std::fprintf(stderr, "     \n");
  std::fflush(stderr);
}

}  // namespace luxfield
