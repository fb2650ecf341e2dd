// Shared by emission.cpp (the tables) and emission_table.cpp (their file): the file's magic and
// version (a table's key depends on the version) and the walk over every distribution the table
// holds. Not part of the sampler's interface.
#pragma once

#include <cstdint>

#include "luxfield/sampling/emission.h"

namespace luxfield {

namespace detail {

inline constexpr char kTableMagic[8] = {'L', 'X', 'F', 'S', 'A', 'M', 'P', '1'};
// 2: a checksum of the contents ends the file; 3: the layout; 4: alias entries (probability and
// alias side by side), the views layout's rows and blocks in one level; 5: the views layout's
// weights are sums of the clamped channels (three times the means).
inline constexpr uint32_t kTableVersion = 5;

}  // namespace detail

template <typename F>
void EmissionSampler::forEachDistribution(F&& f) const {
  const LightFieldGeometry& g = lf_->geometry();
  if (views()) {
    f(0, size_t{0}, g.viewCount());
    const size_t perView = static_cast<size_t>(g.H) * static_cast<size_t>(rowBlocks_);
    for (size_t v = 0; v < g.viewCount(); ++v) f(1, v * perView, perView);
    return;
  }
  f(0, size_t{0}, static_cast<size_t>(NI_));
  for (int I = 0; I < NI_; ++I) {
    f(1, static_cast<size_t>(I) * NJ_, static_cast<size_t>(NJ_));
    for (int J = 0; J < NJ_; ++J) {
      const size_t b = static_cast<size_t>(I) * NJ_ + J;
      const size_t Ws = static_cast<size_t>(Ws_[static_cast<size_t>(I)]),
                   Hs = static_cast<size_t>(Hs_[static_cast<size_t>(J)]);
      f(2, offset2_[b], Ws);
      for (size_t K = 0; K < Ws; ++K) f(3, offset3_[b] + K * Hs, Hs);
    }
  }
}

}  // namespace luxfield
