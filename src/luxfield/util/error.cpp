#include "luxfield/util/error.h"

namespace luxfield {

void checkFailed(const char* expr, const char* file, int line) {
  throw std::logic_error(fmt::format("internal check failed: {} ({}:{})", expr, file, line));
}

}  // namespace luxfield
