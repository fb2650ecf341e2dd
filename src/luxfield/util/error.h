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

// A bad value of one parameter, named in the library's own terms ("max photons", "dual width"):
// the message reads "max photons: at least 65536". The library does not know who set it (a CLI
// flag, a scene file, the demo); the CLI maps the name to its flag (apps/luxfield/common.cpp).
class ParameterError : public Error {
 public:
  ParameterError(std::string parameter, const std::string& problem)
      : Error(parameter + ": " + problem), parameter_(std::move(parameter)), problem_(problem) {}
  const std::string& parameter() const { return parameter_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string parameter_, problem_;
};

template <typename... Args>
[[noreturn]] void failParameter(std::string parameter, fmt::format_string<Args...> format,
                                Args&&... args) {
  throw ParameterError(std::move(parameter), fmt::format(format, std::forward<Args>(args)...));
}

// Runs f with `context` in front of any error it throws, as a plain Error: a value read from a
// file is the file's problem, not a command-line flag's (a ParameterError loses its parameter).
template <typename F>
auto withContext(const std::string& context, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error& e) {
    throw e.in(context);
  }
}

[[noreturn]] void checkFailed(const char* expr, const char* file, int line);

}  // namespace luxfield

#define LUXFIELD_CHECK(cond) \
  ((cond) ? static_cast<void>(0) : ::luxfield::checkFailed(#cond, __FILE__, __LINE__))
