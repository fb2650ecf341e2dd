// The exact slide projector's inner loops (projector_exact.cpp, its only includer): row tables,
// sums over chords and whole rows, dot products, each compiled for x86-64-v3 (AVX2, FMA) beside
// the default where the compiler can. Kept in the includer's translation unit (an anonymous
// namespace there), so they inline and clone exactly as they did in it.
#pragma once

#include <cstddef>
#include <cstdint>

// The inner loops, compiled for x86-64-v3 (AVX2, FMA) as well where the compiler can, picked at
// run time by the CPU's features. ("arch=haswell" clones are picked by the CPU's model, so an AMD
// EPYC or an unnamed Xeon never ran them: measured on this machine, an AMD EPYC.)
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && __GNUC__ >= 12
#define LUXFIELD_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#elif defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define LUXFIELD_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define LUXFIELD_SIMD_CLONES
#endif

constexpr int kMaxFunctions3 = 1024;

// table[e + 1][i] = table[e][i] + coef[e][i] * v[e][i % 3] for the Ex intervals of one row
// (table[0] = 0), i < n3, rows of `stride` floats; in double, stored as float.
LUXFIELD_SIMD_CLONES void cumulativeRow(float* __restrict table, const double* __restrict coef,
                                        const double* __restrict v, int Ex, int n3, int stride) {
  double run[kMaxFunctions3];
  for (int i = 0; i < n3; ++i) run[i] = 0;
  for (int i = 0; i < stride; ++i) table[i] = 0;
  for (int e = 0; e < Ex; ++e) {
    const double* cf = coef + static_cast<ptrdiff_t>(e) * stride;
    const double v0 = v[3 * e], v1 = v[3 * e + 1], v2 = v[3 * e + 2];
    float* out = table + static_cast<ptrdiff_t>(e + 1) * stride;
    for (int i = n3; i < stride; ++i) out[i] = 0;
    for (int i = 0; i < n3; i += 3) {
      run[i] += cf[i] * v0;
      run[i + 1] += cf[i + 1] * v1;
      run[i + 2] += cf[i + 2] * v2;
    }
    for (int i = 0; i < n3; ++i) out[i] = static_cast<float>(run[i]);
  }
}

// sum[i] = sum over the Ex intervals of coef[e][i] * v[e][i % 3] (a row's whole X integral).
LUXFIELD_SIMD_CLONES void sumRow(float* __restrict sum, const double* __restrict coef,
                                 const double* __restrict v, int Ex, int n3, int stride) {
  double run[kMaxFunctions3];
  for (int i = 0; i < n3; ++i) run[i] = 0;
  for (int e = 0; e < Ex; ++e) {
    const double* cf = coef + static_cast<ptrdiff_t>(e) * stride;
    const double v0 = v[3 * e], v1 = v[3 * e + 1], v2 = v[3 * e + 2];
    for (int i = 0; i < n3; i += 3) {
      run[i] += cf[i] * v0;
      run[i + 1] += cf[i + 1] * v1;
      run[i + 2] += cf[i + 2] * v2;
    }
  }
  for (int i = 0; i < n3; ++i) sum[i] = static_cast<float>(run[i]);
}

// acc[i] += sum over rows of w[r][i] * x[r][i], i < NB * 8: NB independent accumulators of 8.
template <int NB>
inline __attribute__((always_inline)) void dotRowsN(float* __restrict acc,
                                                    const float* __restrict w,
                                                    const float* __restrict x, int count) {
  // Two rows at a time into separate accumulators: twice the independent chains for the
  // multiply-add latency.
  float s[NB * 8] = {}, t[NB * 8] = {};
  int r = 0;
  for (; r + 2 <= count; r += 2) {
    const float* wr = w + static_cast<ptrdiff_t>(r) * NB * 8;
    const float* xr = x + static_cast<ptrdiff_t>(r) * NB * 8;
    for (int i = 0; i < NB * 8; ++i) s[i] += wr[i] * xr[i];
    for (int i = 0; i < NB * 8; ++i) t[i] += wr[NB * 8 + i] * xr[NB * 8 + i];
  }
  if (r < count) {
    const float* wr = w + static_cast<ptrdiff_t>(r) * NB * 8;
    const float* xr = x + static_cast<ptrdiff_t>(r) * NB * 8;
    for (int i = 0; i < NB * 8; ++i) s[i] += wr[i] * xr[i];
  }
  for (int i = 0; i < NB * 8; ++i) acc[i] += s[i] + t[i];
}

// A clipped pixel-view's chord along one segment's row: the cumulative values at its two ends,
// each C = lo + f (hi - lo) between two rows of the row's cumulative table (or a row at hand, with
// f = 0, for an end beyond the filter's), and the segment's weights.
struct Chord {
  const float *loR = nullptr, *hiR = nullptr, *loL = nullptr, *hiL = nullptr, *w = nullptr;
  float fR = 0, fL = 0;
  bool tableR = false, tableL = false;  // the end reads the cumulative table (prefetched)
};

// a[i] += w[i] * (C_r[i] - C_l[i]) for one chord, i < n.
inline __attribute__((always_inline)) void addChord(float* __restrict a, const Chord& ch, int n) {
  for (int i = 0; i < n; ++i)
    a[i] += ch.w[i] * ((ch.loR[i] + ch.fR * (ch.hiR[i] - ch.loR[i])) -
                       (ch.loL[i] + ch.fL * (ch.hiL[i] - ch.loL[i])));
}

inline __attribute__((always_inline)) void prefetchChord(const Chord& c, int n) {
  for (int l = 0; l < 2 * n * static_cast<int>(sizeof(float)); l += 64) {
    if (c.tableR) __builtin_prefetch(reinterpret_cast<const char*>(c.loR) + l);
    if (c.tableL) __builtin_prefetch(reinterpret_cast<const char*>(c.loL) + l);
  }
}

// acc[i] += sum over the chords of w[i] * (C_r[i] - C_l[i]), i < NB * 8, in registers: two
// chords at a time into separate accumulators, the table rows of the chords kAhead on
// prefetched.
template <int NB>
inline __attribute__((always_inline)) void sumChordsN(float* __restrict acc,
                                                      const Chord* __restrict c, size_t count) {
  constexpr size_t kAhead = 4;
  constexpr int n = NB * 8;
  float s[n] = {}, t[n] = {};
  for (size_t i = 0; i < std::min(kAhead, count); ++i) prefetchChord(c[i], n);
  size_t i = 0;
  for (; i + 2 <= count; i += 2) {
    if (i + kAhead < count) prefetchChord(c[i + kAhead], n);
    if (i + kAhead + 1 < count) prefetchChord(c[i + kAhead + 1], n);
    addChord(s, c[i], n);
    addChord(t, c[i + 1], n);
  }
  if (i < count) addChord(s, c[i], n);
  for (int k = 0; k < n; ++k) acc[k] += s[k] + t[k];
}

LUXFIELD_SIMD_CLONES void sumChords(float* __restrict acc, const Chord* __restrict c, size_t count,
                                    int n) {
  switch (n / 8) {
    case 1:
      return sumChordsN<1>(acc, c, count);
    case 2:
      return sumChordsN<2>(acc, c, count);
    case 3:
      return sumChordsN<3>(acc, c, count);
    case 4:
      return sumChordsN<4>(acc, c, count);
    case 5:
      return sumChordsN<5>(acc, c, count);
    case 6:
      return sumChordsN<6>(acc, c, count);
    case 7:
      return sumChordsN<7>(acc, c, count);
    case 8:
      return sumChordsN<8>(acc, c, count);
    default:
      for (size_t k = 0; k < count; ++k) addChord(acc, c[k], n);
  }
}

// acc[i] += sum over the segments of w[seg][i] * rx[row[seg]][i] (rows of n floats), i < NB * 8:
// the segments whose chord spans the whole filter.
template <int NB>
inline __attribute__((always_inline)) void sumWholeRowsN(float* __restrict acc,
                                                         const float* __restrict w,
                                                         const int* __restrict row,
                                                         const float* __restrict rx, int count) {
  constexpr int n = NB * 8;
  float s[n] = {}, t[n] = {};
  int k = 0;
  for (; k + 2 <= count; k += 2) {
    const float* wa = w + static_cast<ptrdiff_t>(k) * n;
    const float* xa = rx + static_cast<ptrdiff_t>(row[k]) * n;
    const float* xb = rx + static_cast<ptrdiff_t>(row[k + 1]) * n;
    for (int i = 0; i < n; ++i) s[i] += wa[i] * xa[i];
    for (int i = 0; i < n; ++i) t[i] += wa[n + i] * xb[i];
  }
  if (k < count) {
    const float* wa = w + static_cast<ptrdiff_t>(k) * n;
    const float* xa = rx + static_cast<ptrdiff_t>(row[k]) * n;
    for (int i = 0; i < n; ++i) s[i] += wa[i] * xa[i];
  }
  for (int i = 0; i < n; ++i) acc[i] += s[i] + t[i];
}

LUXFIELD_SIMD_CLONES void sumWholeRows(float* __restrict acc, const float* __restrict w,
                                       const int* __restrict row, const float* __restrict rx,
                                       int count, int n) {
  switch (n / 8) {
    case 1:
      return sumWholeRowsN<1>(acc, w, row, rx, count);
    case 2:
      return sumWholeRowsN<2>(acc, w, row, rx, count);
    case 3:
      return sumWholeRowsN<3>(acc, w, row, rx, count);
    case 4:
      return sumWholeRowsN<4>(acc, w, row, rx, count);
    case 5:
      return sumWholeRowsN<5>(acc, w, row, rx, count);
    case 6:
      return sumWholeRowsN<6>(acc, w, row, rx, count);
    case 7:
      return sumWholeRowsN<7>(acc, w, row, rx, count);
    case 8:
      return sumWholeRowsN<8>(acc, w, row, rx, count);
    default:
      for (int k = 0; k < count; ++k)
        for (int i = 0; i < n; ++i)
          acc[i] +=
              w[static_cast<ptrdiff_t>(k) * n + i] * rx[static_cast<ptrdiff_t>(row[k]) * n + i];
  }
}

// acc[i] += sum over rows of w[r][i] * x[r][i] (dotRowsN) for n a multiple of 8.
LUXFIELD_SIMD_CLONES void dotRows(float* __restrict acc, const float* __restrict w,
                                  const float* __restrict x, int count, int n) {
  switch (n / 8) {
    case 1:
      return dotRowsN<1>(acc, w, x, count);
    case 2:
      return dotRowsN<2>(acc, w, x, count);
    case 3:
      return dotRowsN<3>(acc, w, x, count);
    case 4:
      return dotRowsN<4>(acc, w, x, count);
    case 5:
      return dotRowsN<5>(acc, w, x, count);
    case 6:
      return dotRowsN<6>(acc, w, x, count);
    case 7:
      return dotRowsN<7>(acc, w, x, count);
    case 8:
      return dotRowsN<8>(acc, w, x, count);
    default:
      for (int r = 0; r < count; ++r)
        for (int i = 0; i < n; ++i)
          acc[i] += w[static_cast<ptrdiff_t>(r) * n + i] * x[static_cast<ptrdiff_t>(r) * n + i];
  }
}
