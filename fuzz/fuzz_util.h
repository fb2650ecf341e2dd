// Shared by the libFuzzer harnesses (docs/RELIABILITY.md). Each harness feeds one parser exactly
// as luxfield calls it: the input is written to a file (the readers take paths), read, and what
// was read is used a little (so a value that passes the parser but breaks its user is found too).
// A luxfield::Error is the promised outcome for bad input; anything else escaping (another
// exception, a signal, a sanitizer report, a hang, a huge allocation) is a finding.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"

namespace luxfield::fuzz {

// A folder of this process's own (the fuzzer may run jobs side by side).
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("luxfield_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::filesystem::path writeInput(const std::string& name, std::string_view bytes) {
  const std::filesystem::path p = scratch() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p;
}

inline void setUp() {
  static const bool once = [] {
    setQuiet(true);
    setThreadCount(1);  // reproducible, and libFuzzer measures one thread's coverage
    return true;
  }();
  (void)once;
}

// Runs f; a luxfield::Error (a clear message for bad input) is the expected way to fail.
template <typename F>
void expectCleanFailure(F&& f) {
  try {
    f();
  } catch (const Error&) {
  }
}

// A finding: abort with a message (libFuzzer saves the input as a crash).
inline void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "luxfield fuzz: %s\n", what);
    std::abort();
  }
}

}  // namespace luxfield::fuzz
