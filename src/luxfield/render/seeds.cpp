#include "luxfield/render/seeds.h"

#include "luxfield/util/error.h"

namespace luxfield {

SeededRender renderWithSeeds(const std::function<Image(uint64_t)>& render, int seeds,
                             uint64_t first) {
  if (seeds < 1) failParameter("seeds", "{} renders: at least 1", seeds);
  SeededRender out;
  out.image = render(first);
  if (seeds == 1) return out;
  // Running means of the two halves (even and odd renders), then their weighted mean.
  Image even = out.image, odd = render(first + 1);
  for (int k = 2; k < seeds; ++k) {
    const Image next = render(first + static_cast<uint64_t>(k));
    Image& half = k % 2 ? odd : even;
    const double w = 1.0 / (k / 2 + 1);
    for (size_t i = 0; i < half.data().size(); ++i)
      half.data()[i] = static_cast<float>((1 - w) * half.data()[i] + w * next.data()[i]);
  }
  out.noise = regionNoise(even, odd);
  const double we = static_cast<double>((seeds + 1) / 2) / seeds;
  for (size_t i = 0; i < out.image.data().size(); ++i)
    out.image.data()[i] = static_cast<float>(we * even.data()[i] + (1 - we) * odd.data()[i]);
  return out;
}

}  // namespace luxfield
