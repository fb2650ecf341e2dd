// A render repeated with several seeds: the mean image and its noise, measured (`render --seeds`,
// the demo's showcase; docs/SCENE.md).
#pragma once

#include <cstdint>
#include <functional>

#include "luxfield/image/image.h"
#include "luxfield/image/metrics.h"

namespace luxfield {

struct SeededRender {
  Image image;        // the mean of the renders
  RegionNoise noise;  // the mean of the even-numbered renders against the odd ones' (seeds >= 2)
};

// render(seed) for seed = first, first + 1, ..., first + seeds - 1, in turn.
SeededRender renderWithSeeds(const std::function<Image(uint64_t)>& render, int seeds,
                             uint64_t first);

}  // namespace luxfield
