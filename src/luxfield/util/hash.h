// Hashes for keys and checksums (not for security): splitmix64's finaliser, and a byte range
// hashed in 1 MiB chunks in parallel, combined in order (the same value on any thread count).
#pragma once

#include <cstddef>
#include <cstdint>

namespace luxfield {

// splitmix64's finaliser: a well-mixed 64-bit hash.
inline uint64_t mixBits(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// The bytes [data, data + bytes) hashed onto h: 8-byte words through mixBits, 1 MiB chunks in
// parallel, the chunks' hashes and the length combined in order.
uint64_t hashBytes(const void* data, size_t bytes, uint64_t h);

}  // namespace luxfield
