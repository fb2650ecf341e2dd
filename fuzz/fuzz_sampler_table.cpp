// Emission tables (FILE.sampler): a cache that must be validated completely before anything
// samples from it. The light field is fixed (fuzz/data/sampler.lf.exr), so a
// mutated table keeps its key and reaches the validation; every lookup is tried, and what loads
// must emit finite photons with unit directions.
#include <cmath>
#include <optional>

#include "fuzz_util.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/sampling/emission.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace luxfield;
  fuzz::setUp();
  static const LightField lf = readLightField(LUXFIELD_FUZZ_DIR "/data/sampler.lf.exr");
  const auto path = fuzz::writeInput("in.sampler", {reinterpret_cast<const char*>(data), size});
  for (const Lookup lookup : {Lookup::Alias, Lookup::Inverted, Lookup::Binary})
    for (const CellSampling cell : {CellSampling::Exact, CellSampling::Uniform})
      fuzz::expectCleanFailure([&] {
        const std::optional<EmissionSampler> s = EmissionSampler::load(lf, path, {lookup, cell});
        if (!s) return;
        for (int i = 0; i < 64; ++i) {
          const double a = (i + 0.5) / 64;
          const EmissionSample e = s->sample(
              {a, std::fmod(a * 7.31, 1.0), std::fmod(a * 3.17, 1.0), std::fmod(a * 5.77, 1.0)});
          fuzz::check(
              std::isfinite(e.power[0]) && std::isfinite(e.power[1]) && std::isfinite(e.power[2]),
              "non-finite photon power");
          if (e.power[0] != 0 || e.power[1] != 0 || e.power[2] != 0)
            fuzz::check(std::abs(length(e.direction) - 1) < 1e-9,
                        "a photon direction that is not unit");
        }
      });
  return 0;
}
