#include "luxfield/util/hash.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "luxfield/util/parallel.h"

namespace luxfield {

uint64_t hashBytes(const void* data, size_t bytes, uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  constexpr size_t kChunk = size_t{1} << 20;
  const size_t chunks = (bytes + kChunk - 1) / kChunk;
  auto chunk = [&](size_t c) {
    const size_t begin = c * kChunk, end = std::min(bytes, begin + kChunk);
    uint64_t a = mixBits(static_cast<uint64_t>(c) + 1);
    size_t i = begin;
    for (; i + 8 <= end; i += 8) {
      uint64_t w;
      std::memcpy(&w, p + i, 8);
      a = mixBits(a ^ w);
    }
    for (; i < end; ++i) a = mixBits(a ^ p[i]);
    return a;
  };
  if (chunks <= 1) {
    if (chunks == 1) h = mixBits(h ^ chunk(0));
    return mixBits(h ^ bytes);
  }
  std::vector<uint64_t> parts(chunks);
  parallelFor(0, static_cast<int64_t>(chunks),
              [&](int64_t c) { parts[static_cast<size_t>(c)] = chunk(static_cast<size_t>(c)); });
  for (uint64_t x : parts) h = mixBits(h ^ x);
  return mixBits(h ^ bytes);
}

}  // namespace luxfield
