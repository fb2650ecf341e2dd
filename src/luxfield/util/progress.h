// A progress bar on stderr for long work. It draws only when stderr is a terminal and the
// process is not quiet (--quiet); otherwise it prints nothing at all. Thread-safe: workers
// call advance() concurrently.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace luxfield {

// Process-wide quiet switch, set from --quiet in main.
void setQuiet(bool quiet);
bool quiet();

// True when progress bars would be drawn (terminal and not quiet).
bool progressEnabled();

class Progress {
 public:
  Progress(std::string title, int64_t total);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(int64_t n = 1);
  void done();
  double elapsedSeconds() const;

 private:
  void draw(int64_t current, bool final);

  std::string title_;
  int64_t total_;
  std::atomic<int64_t> current_{0};
  bool enabled_;
  bool finished_ = false;
  std::mutex drawMutex_;
  std::chrono::steady_clock::time_point start_, lastDraw_;
};

}  // namespace luxfield
