// Heavy (label statistical): every part of the error budget is measured and they explain the
// total; a plan meets its target when its simulation is run, and a coarser grid does worse.
#include "luxfield/acquire/accuracy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "luxfield/acquire/plan.h"
#include "luxfield/image/io.h"
#include "luxfield/luminaire/groundtruth.h"
#include "luxfield/util/error.h"

namespace luxfield {
namespace {

// A small setup-B measurement of the reduced projector (10 mm aperture): 5 x 5 views of 8 mm.
SimulationSpec smallProjectorSpec() {
  SimulationSpec s;
  s.setup = Setup::B;
  LightFieldGeometry& g = s.geometry;
  g.zS = 0.02;
  g.d = 0.98;
  g.Nu = g.Nv = 5;
  g.du = g.dv = 8e-3;
  g.ds = g.dt = 8e-3;
  g.sw = g.sh = 1;
  g.W = 80;
  g.H = 56;
  s.integrator = Integrator::Exact;
  s.accuracy = 0.2;  // no pixel splitting: the test is about the budget's parts
  return s;
}

}  // namespace

TEST(ErrorBudget, EveryPartIsMeasuredAndAddsUpToTheTotal) {
  const auto lum = makeLuminaire("slide-projector", {{"aperture", "10mm"}});
  SimulationSpec spec = smallProjectorSpec();
  spec.noise.enabled = true;
  spec.noise.fullWell = 2000;  // strong noise, so that its part is visible
  spec.noise.readNoise = 20;
  SimulationReport rep;
  const LightField lf = simulate(*lum, spec, &rep);
  std::vector<EvaluationPlane> planes = defaultEvaluationPlanes(*lum, 48, spec.geometry.zS);
  ASSERT_EQ(planes.size(), 2u);
  EXPECT_EQ(planes[0].name, "far");
  EXPECT_DOUBLE_EQ(planes[0].plane.distance, 1.0);
  EXPECT_DOUBLE_EQ(planes[1].plane.distance, 0.25);
  BudgetOptions bo;
  bo.truthAccuracy = 0.02;
  const ErrorBudget b = errorBudget(*lum, spec, lf, planes, bo);
  EXPECT_EQ(b.simulations, 3);  // as measured, without noise, with the ideal dual
  EXPECT_EQ(b.integrator, "exact");
  for (const PlaneBudget& p : b.planes) {
    SCOPED_TRACE(p.name);
    EXPECT_GT(p.total, 0);
    EXPECT_GT(p.noise, 0.002);  // strong noise shows
    EXPECT_GT(p.print, 0);      // printed slides differ from the ideal dual
    EXPECT_LT(p.print, 0.01);
    EXPECT_GT(p.basisLimit, 0);
    EXPECT_EQ(p.sampling, 0);  // the exact integral
    EXPECT_GT(p.truthError, 0);
    // The parts explain the total (they are not independent, so within a factor).
    const double parts = std::sqrt(p.basisLimit * p.basisLimit + p.noise * p.noise +
                                   p.print * p.print + p.truthError * p.truthError);
    EXPECT_GT(parts, 0.7 * p.total);
    EXPECT_LT(parts, 1.4 * p.total);
  }
  // The reduced projector's light all passes 5 x 5 views of 8 mm and the windows.
  EXPECT_LT(b.truncation, 0.02);
  // Three views cannot hold it: truncation shows.
  LightFieldGeometry g = spec.geometry;
  g.Nu = g.Nv = 1;
  EXPECT_GT(truncatedFlux(*lum, g, "bellq", Prefilter::Dual), 0.2);
  // The JSON carries every part.
  const nlohmann::json j = b.toJson();
  for (const char* key : {"total", "basisLimit", "print", "noise", "sampling", "truthError"})
    EXPECT_TRUE(j["planes"][0].contains(key)) << key;
  EXPECT_TRUE(j.contains("truncation"));
  // The spec travels in the provenance and comes back.
  const SimulationSpec back =
      simulationSpecFromJson(lf.info().provenance["simulator"]["spec"], lf.geometry());
  EXPECT_EQ(back.noise.fullWell, spec.noise.fullWell);
  EXPECT_EQ(back.integrator, Integrator::Exact);
}

TEST(Plan, AQuickPlanMeetsItsTargetWhenVerified) {
  // The reduced projector, 10 % on coarse planes: small enough for the default suite.
  const auto lum = makeLuminaire("slide-projector", {{"aperture", "10mm"}});
  PlanRequest req;
  req.accuracy = 0.15;
  req.resX = 40;
  req.maxViews = 17;
  const Plan plan = planMeasurement(*lum, req);
  ASSERT_TRUE(plan.chosen.feasible);
  EXPECT_EQ(plan.chosen.setup, Setup::B);  // setup A cannot put M on the far plane
  EXPECT_NEAR(plan.chosen.spec.geometry.d, 1.0 - req.gap, 1e-12);
  for (double p : plan.chosen.predicted) EXPECT_LE(p, 0.9 * req.accuracy);
  EXPECT_GT(plan.chosen.photographs, 0);
  EXPECT_GT(plan.chosen.lightFieldBytes, 0);
  SimulationSpec spec = plan.chosen.spec;
  spec.accuracy = 0.2;
  const LightField lf = simulate(*lum, spec);
  BudgetOptions bo;
  bo.truthAccuracy = 0.02;
  bo.parts = false;
  const ErrorBudget b = errorBudget(*lum, spec, lf, plan.planes, bo);
  for (const PlaneBudget& p : b.planes) EXPECT_LE(p.total, req.accuracy) << p.name;
  // A coarser grid than planned misses it on the near plane: the plan is not loose.
  SimulationSpec coarse = spec;
  LightFieldGeometry& g = coarse.geometry;
  const int n = g.sw * 3;
  g.du = g.dv = n * g.ds;
  g.sw = g.sh = n;
  g.Nu = g.Nv = std::max(3, 2 * static_cast<int>(std::ceil((g.Nu - 1) / 2.0 / 3)) + 1);
  const ErrorBudget bc = errorBudget(*lum, coarse, simulate(*lum, coarse), plan.planes, bo);
  EXPECT_GT(bc.planes[1].total, b.planes[1].total);
  // JSON and bad requests.
  EXPECT_TRUE(plan.toJson()["recommended"].contains("views"));
  PlanRequest bad = req;
  bad.accuracy = 0;
  EXPECT_THROW(planMeasurement(*lum, bad), Error);
  bad = req;
  bad.setup = "C";
  EXPECT_THROW(planMeasurement(*lum, bad), Error);
}

}  // namespace luxfield

namespace luxfield {

namespace {

// Plans lum for `accuracy` on planes resX pixels across, simulates the plan as recommended
// (printed slides) and expects its total error within the target on both planes.
void expectPlanMeets(const Luminaire& lum, const std::string& name, int resX,
                     double accuracy = 0.03) {
  PlanRequest req;
  req.accuracy = accuracy;
  req.resX = resX;
  const Plan plan = planMeasurement(lum, req);
  const LightField lf = simulate(lum, plan.chosen.spec);
  BudgetOptions bo;
  bo.parts = false;
  const ErrorBudget b = errorBudget(lum, plan.chosen.spec, lf, plan.planes, bo);
  for (const PlaneBudget& p : b.planes) {
    ::testing::Test::RecordProperty(name + "_" + p.name, std::to_string(p.total));
    std::printf("[ plan ] %s for %.0f %%: %s plane %.2f %%\n", name.c_str(), 100 * accuracy,
                p.name.c_str(), 100 * p.total);
    EXPECT_LE(p.total, req.accuracy) << p.name;
  }
}

}  // namespace

// A plan must hold for whatever the model is given: a slide the planner has never seen (random
// rectangles and bars, another aspect ratio) and another filament offset, each planned for 3 % and
// verified on both planes.
TEST(Plan, HoldsForASlideAndAFilamentItHasNotSeen) {
  const std::filesystem::path slide =
      std::filesystem::temp_directory_path() / "luxfield_unseen_slide.png";
  {
    Image img(360, 270, 3, 0.0f);
    Rng rng(77);
    for (int k = 0; k < 40; ++k) {
      const int x0 = static_cast<int>(rng.uniform() * 330),
                y0 = static_cast<int>(rng.uniform() * 240);
      const int w = 4 + static_cast<int>(rng.uniform() * 60),
                h = 4 + static_cast<int>(rng.uniform() * 40);
      const float v = static_cast<float>(0.2 + 0.8 * rng.uniform());
      for (int y = y0; y < std::min(270, y0 + h); ++y)
        for (int x = x0; x < std::min(360, x0 + w); ++x)
          for (int c = 0; c < 3; ++c) img.at(x, y, c) = v;
    }
    for (int x = 20; x < 200; x += 6)  // bars of 3 pixels
      for (int y = 200; y < 250; ++y)
        for (int dx = 0; dx < 3; ++dx)
          for (int c = 0; c < 3; ++c) img.at(x + dx, y, c) = 1.0f;
    writePng(slide, img, {.bitDepth = 8, .srgbEncode = true});
  }
  const std::vector<std::pair<std::string, nlohmann::json>> models = {
      {"slide-projector", {{"slide", slide.string()}}}, {"maglite", {{"focus-offset", "0.4mm"}}}};
  for (const auto& [name, params] : models) {
    SCOPED_TRACE(name);
    expectPlanMeets(*makeLuminaire(name, params), name, name == "maglite" ? 150 : 300);
  }
  std::filesystem::remove(slide);
}

// The other two virtual luminaires on planes of 100 pixels (the Mag-Lite and the projector are
// above and in make demo). What the planner recommends must meet its target when verified, and
// what it cannot reach it must refuse. 3 % is out of reach for both at that size: the bike
// light's cut-off beam leaves 21 % on the near plane even at the finest grid (the blur model
// alone refuses it, at once). The bike light planned for 30 % is verified (24.3 % on the near
// plane). The LED flashlight's 5 % is refused after two pilots: setup B's first
// pilot measured 6.26 % where the model predicted 3.45 %, its second, on the finer grid then
// chosen, 5.99 % where the corrected model predicted 4.46 %, and with both corrections setup B's
// finest grid reads beyond the target. (A planner that lost the second correction
// recommended the grid its second pilot had just measured at 5.99 %; the verification
// read 5.99 %.) Should a later planner recommend a plan for it, the plan is verified.
TEST(Plan, MeetsItsTargetForTheLedFlashlightAndTheBikeLight) {
  {
    PlanRequest req;
    req.accuracy = 0.03;
    req.resX = 100;
    req.pilots = 0;
    EXPECT_THROW(planMeasurement(*makeLuminaire("bike-light"), req), Error);
  }
  expectPlanMeets(*makeLuminaire("bike-light"), "bike-light", 100, 0.3);
  try {
    expectPlanMeets(*makeLuminaire("led-flashlight"), "led-flashlight", 100, 0.05);
  } catch (const Error& e) {
    const std::string what = e.what();
    std::printf("[ plan ] led-flashlight for 5 %%: refused: %s\n", what.c_str());
    EXPECT_NE(what.find("cannot be reached (with the pilot's corrections)"), std::string::npos)
        << what;
  }
}

}  // namespace luxfield
