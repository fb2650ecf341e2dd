#include "luxfield/sampling/splat.h"

#include <cmath>
#include <mutex>

#include "luxfield/image/color.h"
#include "luxfield/util/error.h"
#include "luxfield/util/hash.h"
#include "luxfield/util/limits.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"
#include "luxfield/util/rng.h"

namespace luxfield {

void checkSplatRequest(const ProjectionSpec& spec, uint64_t photons) {
  if (photons < 1 || photons > kMaxStreamedPhotons)
    failParameter("photons", "must be in [1, {}], got {}", kMaxStreamedPhotons, photons);
  if (spec.resX < 1 || spec.resY < 1 || spec.resX > kMaxImageSide || spec.resY > kMaxImageSide)
    failParameter("plane resolution", "must be between 1x1 and {}x{}, got {}x{}", kMaxImageSide,
                  kMaxImageSide, spec.resX, spec.resY);
  if (!(spec.width > 0) || !(spec.height > 0))
    failParameter("size", "must be positive, got {}x{} m", spec.width, spec.height);
}

// The irradiance on the plane from the pixels' sums of n photons, and its relative noise (from the
// sums of the squared luminance).
PhotonProjection splatResult(const ProjectionSpec& spec, const std::vector<double>& sum,
                             const std::vector<double>& sq, const Color& flux, uint64_t photons) {
  const size_t pixels = sq.size();
  const auto n = static_cast<int64_t>(photons);
  PhotonProjection out;
  out.photons = photons;
  out.flux = flux / static_cast<double>(n);
  out.irradiance = Image(spec.resX, spec.resY, 3);
  const double area = spec.width / spec.resX * spec.height / spec.resY, N = static_cast<double>(n);
  double variance = 0, energy = 0;
  for (size_t i = 0; i < pixels; ++i) {
    for (size_t c = 0; c < 3; ++c)
      out.irradiance.data()[3 * i + c] = static_cast<float>(sum[3 * i + c] / (N * area));
    const double meanY = luminance(sum[3 * i], sum[3 * i + 1], sum[3 * i + 2]) / N;
    variance += std::max(0.0, sq[i] / N - meanY * meanY) / N / (area * area);
    energy += meanY * meanY / (area * area);
  }
  out.relativeNoise = energy > 0 ? std::sqrt(variance / energy) : 0;
  return out;
}

PhotonProjection splatPhotons(const EmissionSampler& sampler, const ProjectionSpec& spec,
                              uint64_t photons, uint64_t seed) {
  checkSplatRequest(spec, photons);
  const size_t pixels = static_cast<size_t>(spec.resX) * static_cast<size_t>(spec.resY);
  constexpr int64_t kBlock = 1 << 16;
  const auto n = static_cast<int64_t>(photons);
  const int64_t blocks = (n + kBlock - 1) / kBlock;
  // Per pixel: sums of the RGB powers and of the squared luminance.
  std::vector<double> sum(3 * pixels, 0.0), sq(pixels, 0.0);
  Color flux{0, 0, 0};
  std::mutex mutex;
  const double x0 = spec.centre.x - 0.5 * spec.width, y1 = spec.centre.y + 0.5 * spec.height;
  Progress progress("photons", blocks);
  parallelFor(0, blocks, [&](int64_t b) {
    Rng rng(mixBits(seed * 0x9e3779b97f4a7c15ULL + static_cast<uint64_t>(b)),
            static_cast<uint64_t>(b) * 2 + 1);
    const int64_t first = b * kBlock, last = std::min(n, (b + 1) * kBlock);
    std::vector<Uniform4> u(static_cast<size_t>(last - first));
    for (Uniform4& x : u) x = {rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()};
    std::vector<EmissionSample> e(u.size());
    sampler.sample(u, e);
    std::vector<double> localSum(3 * pixels, 0.0), localSq(pixels, 0.0);
    Color localFlux{0, 0, 0};
    for (const EmissionSample& s : e) {
      if (!(s.pdf4 > 0)) continue;
      localFlux += s.power;
      const double t = (spec.distance - s.origin.z) / s.direction.z;
      if (!(t > 0)) continue;
      const double fx = (s.origin.x + t * s.direction.x - x0) / spec.width * spec.resX;
      const double fy = (y1 - (s.origin.y + t * s.direction.y)) / spec.height * spec.resY;
      if (!(fx >= 0 && fx < spec.resX && fy >= 0 && fy < spec.resY)) continue;
      const size_t i =
          static_cast<size_t>(fy) * static_cast<size_t>(spec.resX) + static_cast<size_t>(fx);
      for (size_t c = 0; c < 3; ++c) localSum[3 * i + c] += s.power[c];
      const double y = luminance(s.power[0], s.power[1], s.power[2]);
      localSq[i] += y * y;
    }
    std::lock_guard lock(mutex);
    for (size_t i = 0; i < localSum.size(); ++i) sum[i] += localSum[i];
    for (size_t i = 0; i < pixels; ++i) sq[i] += localSq[i];
    flux += localFlux;
    progress.advance();
  });
  progress.done();
  return splatResult(spec, sum, sq, flux, photons);
}

}  // namespace luxfield
