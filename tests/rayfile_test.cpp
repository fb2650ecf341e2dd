// A maker's measured ray file through the whole import (docs/RAYFILES.md's acceptance): the OSRAM
// LERTDUW S2WP's 100,000 rays (tests/data/tm25) become a light field that keeps the captured flux
// and whose projections at 1, 5, 20 and 100 source sizes agree with the rays' own binned
// irradiance within the rays' noise plus 3 %; the rays emitted from it agree as well.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "luxfield/acquire/rays.h"
#include "luxfield/lightfield/nonnegative.h"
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
  // Round trip: rays emitted from the light field (its non-negative field, what every consumer
  // reads: 17 % of the measured coefficients are negative, the dual ringing at the die's edges and
  // the package's cut-off), binned the same way, agree with the file's as well as the light
  // field's own projection does from 20 sizes on (within its bound and 1 % of its error).
  const LightField nonneg = makeNonNegative(lf);
  const EmissionSampler sampler(nonneg);
  const RaySet back = emitRays(sampler, {.count = 400000, .seed = 1, .source = "led"});
  const RayList backList = back.rayList();
  EXPECT_NEAR(back.totalFlux(), rep.capturedFlux[0], 1e-3 * rep.capturedFlux[0]);
  for (const double k : {1.0, 5.0, 20.0, 100.0}) {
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
    if (k >= 20) {
      EXPECT_LE(e, file.bound) << k;
      EXPECT_LE(e, file.error + 0.01) << k << " sizes: the projection is " << file.error;
    } else {
      // Near the package the non-negative field's moved light shows (docs/METHOD.md section 3.1):
      // measured 15.9 % at 1 size and 4.4 % at 5 (the projection 2.2 %); kept from getting worse.
      EXPECT_LE(e, k == 1 ? 0.17 : 0.047) << k;
    }
  }
}

}  // namespace luxfield
