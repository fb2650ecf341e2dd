// A maker's measured ray file through the whole import (docs/RAYFILES.md's acceptance): the OSRAM
// LERTDUW S2WP's 100,000 rays (tests/data/tm25) become a light field that keeps the captured flux
// and whose projections at 1, 5, 20 and 100 source sizes agree with the rays' own binned
// irradiance within the rays' noise plus 3 %; the rays emitted from it agree as well.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "luxfield/acquire/rays.h"
#include "luxfield/photometry/export.h"
#include "luxfield/photometry/tm25.h"
#include "luxfield/sampling/emission.h"

namespace luxfield {
TEST(RayFile, TheMakersLedFileIsImportedWithinItsOwnNoise) {
  const RaySet set = readTm25(std::filesystem::path(LUXFIELD_TEST_DATA) / "tm25" /
                              "rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY");
  const RayList rays = set.rayList();
  const RayImportOptions options;
  const RayImportPlan plan = planRayImport(rays, options);
  RayImportReport rep;
  const LightField lf = importRays(rays, plan, options, "lm/m^2", "OSRAM LERTDUW S2WP", {}, &rep);
  // The flux: what the parameterisation keeps, within 1 %.
  const double kept = set.totalFlux() * (1 - plan.backwardShare - plan.steepShare);
  EXPECT_NEAR(rep.capturedFlux[0], kept, 0.01 * kept);
  EXPECT_LT(plan.backwardShare + plan.steepShare, 0.015);
  // Projections at 1, 5, 20 and 100 source sizes against the binned rays.
  const double size = plan.sourceSize;
  for (const double k : {1.0, 5.0, 20.0, 100.0}) {
    const RayComparison c = compareWithRays(lf, rays, k * size, 0.5 * size);
    RecordProperty("error_" + std::to_string(static_cast<int>(k)), std::to_string(c.error));
    EXPECT_GE(c.minRaysLit, 400) << k;
    EXPECT_LE(c.error, c.bound) << k << " sizes: noise " << c.referenceNoise;
  }
  // Round trip: rays emitted from the light field, binned the same way, agree with the file's.
  // Photons come from the clamped reconstruction (its flux scaled onto Eq. 10): the dual's ringing
  // at the die's edges and the package's cut-off makes 17 % of the coefficients negative and the
  // clamp redistributes light, measured 4.2 % and 6.0 % at 5 and 100 sizes (docs/RAYFILES.md).
  const EmissionSampler sampler(lf);
  const RaySet back = emitRays(sampler, {.count = 400000, .seed = 1, .source = "led"});
  const RayList backList = back.rayList();
  EXPECT_NEAR(back.totalFlux(), rep.capturedFlux[0], 1e-3 * rep.capturedFlux[0]);
  for (const double k : {5.0, 100.0}) {
    const RayComparison file = compareWithRays(lf, rays, k * size, 0.5 * size);
    RayProjection emitted = projectRays(backList, file.plane);
    double num = 0, den = 0;
    for (size_t i = 0; i < emitted.irradiance.data().size(); ++i) {
      const double a = emitted.irradiance.data()[i], b = file.reference.data()[i];
      num += (a - b) * (a - b);
      den += b * b;
    }
    const double e = std::sqrt(num / den);
    RecordProperty("roundtrip_" + std::to_string(static_cast<int>(k)), std::to_string(e));
    EXPECT_LE(e, 0.07) << k;
  }
}

}  // namespace luxfield
