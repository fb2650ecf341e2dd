// One error type for everything a user can cause: bad arguments, unreadable or malformed
// files, impossible geometry. It carries its context in the message ("file: key: problem")
// and is caught once, in main, which prints it as one line and exits non-zero.
// Internal invariants use LUXFIELD_CHECK, which throws std::logic_error (a bug, not user error).
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace luxfield {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;

  // The same error with more context in front: Error("bad value").in("scene.json") reads
  // "scene.json: bad value".
  Error in(const std::string& context) const { return Error(context + ": " + what()); }
};

template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw Error(fmt::format(format, std::forward<Args>(args)...));
}

[[noreturn]] void checkFailed(const char* expr, const char* file, int line);

}  // namespace luxfield

#define LUXFIELD_CHECK(cond) \
  ((cond) ? static_cast<void>(0) : ::luxfield::checkFailed(#cond, __FILE__, __LINE__))
