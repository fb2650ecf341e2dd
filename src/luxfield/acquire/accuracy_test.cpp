// The blur model and the planner: the blur model is the identity where it must be
// and blurs where it must; the planner's quick case chooses setup B with the screen on the far
// plane and a finer grid for a tighter target. The budget and a verified plan:
// accuracy_stattest.cpp.
#include "luxfield/acquire/accuracy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "luxfield/acquire/plan.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/util/error.h"

namespace luxfield {

TEST(BlurModel, KernelsIntegrateToOneAndTheAlignedFarPlaneIsUnblurred) {
  for (auto [basis, pre] : {std::pair{"bellq", Prefilter::Dual}, std::pair{"hat", Prefilter::Box},
                            std::pair{"hat", Prefilter::Pinhole}}) {
    const BlurKernel k = basisKernel(basis, pre);
    double sum = 0, second = 0;
    const int half = static_cast<int>(k.k.size() / 2);
    for (size_t i = 0; i < k.k.size(); ++i) {
      const double x = (static_cast<int>(i) - half) * k.step;
      sum += k.k[i] * k.step;
      second += k.k[i] * k.step * x * x;
    }
    EXPECT_NEAR(sum, 1, 1e-9) << basis;
    // Point sampling and the box blur to second order; the bellq dual projection reproduces
    // quadratics, so its kernel's second moment vanishes (it still blurs detail, below).
    if (pre == Prefilter::Dual)
      EXPECT_NEAR(second, 0, 0.01) << basis;
    else
      EXPECT_GT(second, 0.05) << basis;
  }
  // An image with detail: identity on the plane D = d with aligned pixels, blurred elsewhere.
  ProjectionSpec plane;
  plane.distance = 1.0;
  plane.width = plane.height = 0.32;
  plane.resX = plane.resY = 32;
  Image img(32, 32, 3, 0.0f);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = ((x / 2 + y / 3) % 2) ? 1.0f : 0.2f;
  const BlurKernel k = basisKernel("bellq", Prefilter::Dual);
  const double d = 0.98, zS = 0.02, ds = 0.01;
  EXPECT_LT(relativeRmseY(predictedReconstruction(img, plane, k, 0.02, ds, d, zS, true), img),
            1e-6);
  EXPECT_GT(relativeRmseY(predictedReconstruction(img, plane, k, 0.02, ds, d, zS, false), img),
            0.05);
  // Off M the grid step blurs: a coarser grid blurs more.
  plane.distance = 0.3;
  const double fine = relativeRmseY(predictedReconstruction(img, plane, k, 0.005, ds, d, zS), img);
  const double coarse = relativeRmseY(predictedReconstruction(img, plane, k, 0.02, ds, d, zS), img);
  EXPECT_GT(coarse, 1.5 * fine);
}

TEST(Plan, RecommendsSetupBWithTheScreenOnTheFarPlane) {
  const auto lum = makeLuminaire("slide-projector", {{"aperture", "10mm"}});
  PlanRequest req;
  req.accuracy = 0.15;
  req.resX = 40;
  req.maxViews = 17;
  req.pilots = 0;  // the blur model alone (the pilot: Plan.APilotCorrectsTheBlurModel...)
  const Plan plan = planMeasurement(*lum, req);
  ASSERT_TRUE(plan.chosen.feasible);
  EXPECT_TRUE(plan.pilots.empty());
  EXPECT_EQ(plan.chosen.setup, Setup::B);  // setup A cannot put M on the far plane
  EXPECT_NEAR(plan.chosen.spec.geometry.d, 1.0 - req.gap, 1e-12);
  EXPECT_EQ(plan.chosen.spec.integrator, Integrator::Exact);
  for (double p : plan.chosen.predicted) EXPECT_LE(p, 0.7 * req.accuracy);
  // A tighter target needs a finer grid.
  PlanRequest tight = req;
  tight.accuracy = 0.08;
  const Plan finer = planMeasurement(*lum, tight);
  EXPECT_LT(finer.chosen.spec.geometry.du, plan.chosen.spec.geometry.du);
  EXPECT_TRUE(plan.toJson()["recommended"].contains("views"));
  PlanRequest bad = req;
  bad.accuracy = 0;
  EXPECT_THROW(planMeasurement(*lum, bad), Error);
  bad = req;
  bad.setup = "C";
  EXPECT_THROW(planMeasurement(*lum, bad), Error);
}

// The pilots' corrections compound: the LED flashlight's plan for 5 %, its
// first pilot 3.45 % predicted and 6.26 % measured on the near plane, its second (on the grid
// chosen with that factor) 4.46 % and 5.99 %. The second must raise the factor again; a plane
// predicted ~0 gets a floor; a pilot below its prediction changes nothing.
TEST(Plan, ThePilotsCorrectionsCompound) {
  const double a = 0.05;
  ModelCorrection c = correctModel({}, 0.0345, 0.0626, a);
  EXPECT_NEAR(c.factor, 0.0626 / 0.0345 * 1.05, 1e-12);
  EXPECT_EQ(c.floor, 0);
  const ModelCorrection second = correctModel(c, 0.0446, 0.0599, a);
  EXPECT_NEAR(second.factor, c.factor * 0.0599 / 0.0446 * 1.05, 1e-12);
  EXPECT_GT(second.factor * 0.0446 / c.factor,
            0.0599);  // it now predicts at least what was measured there
  EXPECT_EQ(correctModel(c, 0.0446, 0.03, a).factor, c.factor);
  const ModelCorrection onM = correctModel({}, 0.001, 0.0045, a);
  EXPECT_EQ(onM.factor, 1);
  EXPECT_EQ(onM.floor, 0.0045);
}

TEST(Plan, ConeBeamModelEmitsItsFluxIntoItsCone) {
  const auto cone = makeConeBeam(0.02, 20 * kPi / 180);
  Rng rng(1);
  double sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const auto r = cone->sample(rng);
    ASSERT_TRUE(r);
    EXPECT_GE(r->direction.z, std::cos(10 * kPi / 180) - 1e-12);
    EXPECT_LE(std::hypot(r->origin.x, r->origin.y), 0.01 + 1e-12);
    EXPECT_GT(cone->radiance(r->origin, r->direction)[0], 0);
    sum += r->power[1];
  }
  EXPECT_NEAR(sum / n / cone->totalFlux()[1], 1, 1e-9);
  EXPECT_THROW(makeConeBeam(0, 0.3), Error);
  EXPECT_THROW(makeConeBeam(0.02, 0), Error);
}

}  // namespace luxfield
