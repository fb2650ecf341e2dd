// Where benchmarks keep data that is expensive to make and deterministic (a simulated capture, a
// converged reference image): $LUXFIELD_BENCH_DATA, else data/ beside the benchmark executable.
#pragma once

#include <cstdlib>
#include <filesystem>

namespace luxfield {

inline std::filesystem::path benchDataDir() {
  const char* env = std::getenv("LUXFIELD_BENCH_DATA");
  const std::filesystem::path base =
      env ? std::filesystem::path(env)
          : std::filesystem::read_symlink("/proc/self/exe").parent_path() / "data";
  std::filesystem::create_directories(base);
  return base;
}

}  // namespace luxfield
