// The demo's consumer sections (demo.h): sampling and export, one answer, near against far,
// the manufacturer's ray file and the showcase renders.
#include "demo.h"
#include "showcase_scenes.h"

namespace luxfield::cli {

// The sampler's photons binned on S against the position density it reports (its pdf
// integrated over each bin), with their chi-square, and the marginals along u and v as plots.
void Demo::samplingHistograms(const LightField& lf, const EmissionSampler& sampler) {
  const LightFieldGeometry& g = lf.geometry();
  const double u0 = g.uView(0) - 2 * g.du, u1 = g.uView(g.Nu - 1) + 2 * g.du;
  const double v0 = g.vView(0) - 2 * g.dv, v1 = g.vView(g.Nv - 1) + 2 * g.dv;
  const int bins = 24, n = q(400000, 60000);
  std::vector<double> hist(static_cast<size_t>(bins * bins), 0.0), expected(hist.size(), 0.0);
  Rng rng(7);
  for (int i = 0; i < n; ++i) {
    const EmissionSample s =
        sampler.sample({rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform()});
    const int bx = static_cast<int>((s.ray.u - u0) / (u1 - u0) * bins),
              by = static_cast<int>((s.ray.v - v0) / (v1 - v0) * bins);
    if (bx >= 0 && bx < bins && by >= 0 && by < bins)
      hist[static_cast<size_t>(by * bins + bx)] += 1;
  }
  const int sub = 6;
  const double cell = (u1 - u0) / bins * (v1 - v0) / bins / (sub * sub);
  for (int by = 0; by < bins; ++by)
    for (int bx = 0; bx < bins; ++bx)
      for (int b = 0; b < sub; ++b)
        for (int a = 0; a < sub; ++a) {
          const double u = u0 + (bx + (a + 0.5) / sub) * (u1 - u0) / bins,
                       v = v0 + (by + (b + 0.5) / sub) * (v1 - v0) / bins;
          expected[static_cast<size_t>(by * bins + bx)] += n * sampler.positionPdf(u, v) * cell;
        }
  const ChiSquareResult chi = chiSquareTest(hist, expected);
  samplingMarginals(hist, expected, bins, u0, u1, v0, v1);
  report_.figure(
      {{"sampling_u.svg", "u marginal"}, {"sampling_v.svg", "v marginal"}},
      fmt::format(
          "{} photons from the table of the setup-A Mag-Lite, binned on S ({} x {} bins), "
          "against the position density the sampler reports (its pdf integrated over each bin). "
          "Chi-square: {:.1f} with {} degrees of freedom, p = {:.3f}.",
          n, bins, bins, chi.statistic, chi.degreesOfFreedom, chi.pValue),
      420);
}

// Marginals along u and v: histogram against density, in photons per bin.
void Demo::samplingMarginals(const std::vector<double>& hist, const std::vector<double>& expected,
                             int bins, double u0, double u1, double v0, double v1) {
  for (int axis = 0; axis < 2; ++axis) {
    Plot plot;
    plot.title = axis == 0 ? "Photon positions on S along u" : "Photon positions on S along v";
    plot.xLabel = axis == 0 ? "u (mm)" : "v (mm)";
    plot.yLabel = "photons per bin";
    PlotSeries h{{}, {}, "sampled", 0x1f77b4, 2.0, false},
        d{{}, {}, "density of the table", 0xd62728, 2.0, true};
    const double lo = axis == 0 ? u0 : v0, hi = axis == 0 ? u1 : v1;
    for (int i = 0; i < bins; ++i) {
      double sh = 0, se = 0;
      for (int j = 0; j < bins; ++j) {
        const size_t k =
            axis == 0 ? static_cast<size_t>(j * bins + i) : static_cast<size_t>(i * bins + j);
        sh += hist[k];
        se += expected[k];
      }
      const double x0 = (lo + i * (hi - lo) / bins) * 1e3,
                   x1 = (lo + (i + 1) * (hi - lo) / bins) * 1e3;
      for (double x : {x0, x1}) {
        h.x.push_back(x);
        h.y.push_back(sh);
      }
      d.x.push_back(0.5 * (x0 + x1));
      d.y.push_back(se);
    }
    plot.series = {h, d};
    writePlot(out_ / (axis == 0 ? "sampling_u.svg" : "sampling_v.svg"), plot);
  }
}

void Demo::sampling() {
  section("sampling");
  const LightField& lf = magliteANonNegative();
  std::unique_ptr<EmissionSampler> sampler;
  stage("maglite: emission table (maglite.lf.exr.sampler)",
        "2 min (32x32x128x128 table, 1 GHz Pentium III)", [&] {
          sampler = std::make_unique<EmissionSampler>(
              EmissionSampler::open(lf, defaultTablePath(out_ / "maglite.lf.exr"), {}));
        });
  const int N = q(1000000, 100000);
  stage(fmt::format("maglite: {} photons to a TM-25 ray file (maglite.tm25)", N),
        "4 s per 40,000 photons", [&] {
          writeTm25(out_ / "maglite.tm25", emitRays(*sampler, {.count = static_cast<uint64_t>(N),
                                                               .seed = 1,
                                                               .source = "maglite.lf.exr"}));
        });
  const Color flux = lf.totalFlux();
  const double fluxY = luminance(flux[0], flux[1], flux[2]);
  stage("maglite: far field as IES LM-63-2019 (maglite.ies)", "", [&] {
    // Scaled so that its luminous flux in lm is numerically the light field's Y flux in W: the
    // far and near fields then compare in the same numbers (section 6).
    writeIes(out_ / "maglite.ies",
             farFieldIes(*sampler, {.resolutionDeg = 1,
                                    .rays = static_cast<uint64_t>(q(4000000, 400000)),
                                    .luminousFlux = fluxY,
                                    .source = "maglite.lf.exr"}));
  });
  stage("maglite: sampling histograms and chi-square", "",
        [&] { samplingHistograms(lf, *sampler); });
  const IesProfile ies = readIes(out_ / "maglite.ies");
  const RaySet rays = readTm25(out_ / "maglite.tm25");
  report_.paragraph(fmt::format(
      "Export: <code>maglite.tm25</code> ({} equal-power rays starting on S, IES TM-25-13, {:.1f} "
      "MB; {} of "
      "the file's own header) and <code>maglite.ies</code> (LM-63-2019, type C, 1 degree steps, "
      "its centre on S "
      "recorded; scaled so its zonal flux, {:.4g}, is the light field's Eq. 10 flux in Y, {:.4g}).",
      N, static_cast<double>(fs::file_size(out_ / "maglite.tm25")) / 1e6,
      rays.header.rayCount == static_cast<uint64_t>(N) ? "the ray count" : "NOT the ray count",
      ies.totalFlux(), fluxY));
}

// One light, one answer (docs/METHOD.md section 3.1): the setup-A Mag-Lite's truth beside its
// signed projection, its non-negative projection and the photons a renderer gets from it.
namespace {

// The caption of one plane's row of pictures; the last one's tells the whole story.
std::string oneAnswerCaption(const ReconstructionStudy& r, size_t i) {
  const ReconstructionRow& x = r.rows[i];
  return i + 1 < r.rows.size()
             ? fmt::format(
                   "The setup-A Mag-Lite at {}: truth, projections and photons, one tone scale.",
                   x.plane)
             : fmt::format(
                   "One light, one answer: the setup-A Mag-Lite (9 x 9 views, {:.1f} % of its "
                   "coefficients negative, down "
                   "to {:.0f} % of the peak) on planes at 250 mm (above) and 750 mm, one tone "
                   "scale "
                   "per plane; the number "
                   "is the relative RMSE of the luminance against the truth. Every consumer reads "
                   "the non-negative field "
                   "(the negative light moved to its nearest light, {:.1f} % of the flux, the Eq. "
                   "10 flux kept: its "
                   "photons carry {:.4f} of it): its photons are its projection up to their own "
                   "noise. The paper's clamp "
                   "(last column) adds light where the dual rings. docs/METHOD.md section 3.1; all "
                   "luminaires and "
                   "setups: docs/RESULTS.md.",
                   100 * r.negativeShare, 100 * r.mostNegative, 100 * r.movedFlux,
                   r.eq10 > 0 ? r.photonFlux / r.eq10 : 0.0);
}

}  // namespace

void Demo::oneAnswer() {
  ReconstructionStudy r;
  stage("maglite: truth, projections and photons at 250 mm and 750 mm (maglite_A_*)", "", [&] {
    const auto lum = makeLuminaire("maglite");
    // Planes sized to the beam (what is brighter than 2 % of its peak, docs/ACCURACY.md).
    const BeamExtent beam = beamExtent(*lum, magliteA_->geometry().zS, kCoverageQuantile);
    std::vector<EvaluationPlane> planes;
    for (auto [name, z] : {std::pair{"250mm", 0.25}, std::pair{"750mm", 0.75}})
      planes.push_back(evaluationPlane(*lum, name, z, q(96, 48), beam, magliteA_->geometry().zS));
    ReconstructionOptions o;
    o.photons = static_cast<uint64_t>(q(4000000, 1000000));
    o.truthAccuracy = quick_ ? 0.03 : 0.01;
    o.pictures = out_.string();
    r = studyReconstruction("maglite_A", *lum, *magliteA_, planes, o);
  });
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < r.rows.size(); ++i) {
    const ReconstructionRow& x = r.rows[i];
    const std::string base = "maglite_A_" + x.plane;
    // One row of pictures a plane.
    const std::vector<Report::Picture> pics = {
        {base + "_truth.png", x.plane + ": the model's truth"},
        {base + "_signed.png", fmt::format("signed projection: {:.1f} %", 100 * x.signedError)},
        {base + "_nonnegative.png",
         fmt::format("non-negative projection: {:.1f} %", 100 * x.nonnegativeError)},
        {base + "_photons.png", fmt::format("its photons: {:.1f} %", 100 * x.photonsError)},
        {base + "_photons_clamped.png",
         fmt::format("photons of the clamp: {:.1f} %", 100 * x.clampedPhotonsError)}};
    rows.push_back({x.plane, fmt::format("{:.2f} %", 100 * x.signedError),
                    fmt::format("{:.2f} %", 100 * x.nonnegativeError),
                    fmt::format("{:.2f} %", 100 * x.photonsError),
                    fmt::format("{:.2f} %", 100 * x.photonsAgainstProjection),
                    fmt::format("{:.2f} %", 100 * x.photonNoise),
                    fmt::format("{:.2f} %", 100 * x.clampedPhotonsError)});
    const std::string caption = oneAnswerCaption(r, i);
    report_.figure(pics, caption, 170);
  }
  report_.table({"plane", "signed projection", "non-negative projection", "its photons",
                 "photons against the projection", "photon noise", "photons of the clamp"},
                rows);
}

// One plane of the near/far comparison, at k lamp sizes (30 mm) beyond S: the truth, the light
// field and the far field on it, judged on the beam; its point of each curve and its table row.
std::vector<std::string> Demo::nearFarPlane(const Luminaire& lum, const LightField& lf,
                                            const IesProfile& ies, double k,
                                            std::array<PlotSeries*, 4> series) {
  const double nearPlanned = farPlaneDistance(lum) / 4;  // the plan's near plane (section 4)
  ProjectionSpec p;
  p.distance = lf.geometry().zS + 0.03 * k;
  p.width = p.height = 0.03 * (1 + 1.6 * k);
  p.resX = p.resY = q(64, 24);
  GroundTruthSpec gt;
  gt.plane = p;
  gt.targetRelativeRmse = quick_ ? 0.05 : 0.01;  // the truth's own noise is part of every column
  gt.maxPhotons = int64_t{1} << (quick_ ? 22 : 28);
  const Image truth = projectLuminaire(lum, gt).irradiance;
  const Image near = project(lf, p), far = projectIes(ies, p);
  // Judged on the beam (the box brighter than 2 % of the truth's peak, the rule that sizes the
  // planner's planes and so its windows); the whole plane also holds the wide spill of the bare
  // filament, beyond the planned windows.
  const PixelBox beam = beamBox(truth);
  const double ef = relativeRmseY(far, truth, beam), en = relativeRmseY(near, truth, beam),
               efn = relativeRmseY(far, near, beam), whole = relativeRmseY(near, truth);
  const double errors[4] = {ef, en, efn, whole};
  for (size_t i = 0; i < 4; ++i) {
    series[i]->x.push_back(std::log10(k));
    series[i]->y.push_back(errors[i]);
  }
  return {fmt::format("{:g}", k),
          fmt::format("{:.0f} mm", p.distance * 1e3),
          fmt::format("{:.0f} x {:.0f} mm", (beam.x1 - beam.x0) * p.width / p.resX * 1e3,
                      (beam.y1 - beam.y0) * p.height / p.resY * 1e3),
          fmt::format("{:.3f}", en),
          fmt::format("{:.3f}", ef),
          fmt::format("{:.3f}", efn),
          fmt::format("{:.3f}", whole),
          fmt::format("{:.1f} %", 100 * luminanceShareOutside(truth, beam)),
          p.distance >= nearPlanned - 1e-9 ? "yes" : "no: nearer than its near plane"};
}

std::pair<Report::Picture, std::string> Demo::farFieldPolar(const IesProfile& p,
                                                            const std::string& stem,
                                                            const std::string& title, double rMax) {
  PolarPlot plot = polarDiagram(p, title);
  plot.rMax = rMax;
  writePolarPlot(out_ / (stem + "_polar.svg"), plot);
  EulumdatFile ldt = eulumdatFromProfile(p);
  ldt.luminaireName = title;
  writeEulumdat(out_ / (stem + ".ldt"), ldt);
  const PhotometricSummary s = photometricSummary(p);
  return {
      {stem + "_polar.svg", title},
      fmt::format("<a href=\"{0}.ies\">{0}.ies</a> (as EULUMDAT: <a href=\"{0}.ldt\">{0}.ldt</a>): "
                  "beam {1:.1f}&deg; x {2:.1f}&deg;, field {3:.1f}&deg; x {4:.1f}&deg; "
                  "(C0-C180 x C90-C270), downward flux fraction {5:.1f} %",
                  stem, s.c0c180.beam, s.c90c270.beam, s.c0c180.field, s.c90c270.field,
                  s.downwardFraction)};
}

void Demo::nearFar() {
  section("nearfar");
  std::optional<IesProfile> plannedIes;
  if (magliteAccurate_)
    stage("maglite: far field of the planned measurement (maglite_planned.ies)", "", [&] {
      // The far field of the same measurement as the light field, so the columns compare the
      // models (a point against the near field), not two measurements.
      const EmissionSampler sampler(magliteAccurateNonNegative());
      const Color flux = magliteAccurate_->totalFlux();
      plannedIes = farFieldIes(sampler, {.resolutionDeg = 1,
                                         .rays = static_cast<uint64_t>(q(4000000, 400000)),
                                         .luminousFlux = luminance(flux[0], flux[1], flux[2]),
                                         .source = "maglite_planned.lf.exr"});
      writeIes(out_ / "maglite_planned.ies", *plannedIes);
    });
  const std::string farStem = plannedIes ? "maglite_planned" : "maglite";
  stage(fmt::format("the far field's polar diagram ({0}_polar.svg, {0}.ldt)", farStem), "", [&] {
    const auto [pic, summary] =
        farFieldPolar(plannedIes ? *plannedIes : readIes(out_ / (farStem + ".ies")), farStem,
                      plannedIes ? "Mag-Lite, planned measurement" : "Mag-Lite, setup A");
    report_.figure({pic},
                   "The far field the near field is compared with below, as a lighting "
                   "designer's tools draw it (<code>luxfield ies FILE --polar "
                   "polar.svg</code>; cd per 1000 lm of its flux, which is in the virtual "
                   "lamp's own scale): " +
                       summary + ".",
                   420);
  });
  stage("near field against far field, with the truth (nearfar.svg)", "", [&] {
    const auto lum = makeLuminaire("maglite");
    const IesProfile ies = plannedIes ? *plannedIes : readIes(out_ / (farStem + ".ies"));
    PlotSeries sf{{}, {}, "far field (IES) against the truth", 0x1f77b4, 2.0, false},
        sn{{}, {}, "light field against the truth", 0x2ca02c, 2.0, false},
        sfn{{}, {}, "far field against the light field", 0xd62728, 2.0, true},
        sw{{}, {}, "light field against the truth, whole plane", 0x2ca02c, 1.0, true};
    std::vector<std::vector<std::string>> rows;
    // The planned (accurate) measurement of section 4; the setup-A one where that did not run.
    const LightField& lf = magliteAccurate_ ? magliteAccurateNonNegative() : magliteANonNegative();
    for (double k : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 300.0})
      rows.push_back(nearFarPlane(*lum, lf, ies, k, {&sf, &sn, &sfn, &sw}));
    Plot plot;
    plot.title = "Near field and far field against distance (Mag-Lite)";
    plot.xLabel = "log10 of the distance beyond S in lamp sizes (30 mm)";
    plot.yLabel = "relative RMSE of the luminance";
    plot.yMin = 0;
    plot.series = {sn, sw, sf, sfn};
    writePlot(out_ / "nearfar.svg", plot);
    report_.figure({{"nearfar.svg", "error against distance"}},
                   "Relative RMSE of the luminance in the beam on planes at k lamp sizes (each "
                   "plane 1 + 1.6 k "
                   "sizes wide; the beam: the box brighter than 2 % of the truth's peak).",
                   560);
    report_.table({"lamp sizes k", "plane (from the front)", "beam box", "light field vs truth",
                   "far field vs truth", "far vs light field", "light field vs truth, whole plane",
                   "truth's light beyond the beam box", "within the plan's distances"},
                  rows);
    paragraph("nearfarWindows");
  });
}

// A manufacturer's measured ray file (tests/data/tm25, kept in the repository): imported into the
// basis, its projections beside the rays' own binned irradiance, its far field beside the rays'.
// The imported LED's projections at 1, 5, 20 and 100 source sizes against its rays binned.
void Demo::rayFileProjections(const LightField& lf, const RayList& rays,
                              const RayImportPlan& plan) {
  std::vector<std::vector<std::string>> rows;
  std::vector<Report::Picture> pics;
  stage("ray file: projections at 1, 5, 20 and 100 source sizes against the binned rays", "", [&] {
    for (const double k : {1.0, 5.0, 20.0, 100.0}) {
      const RayComparison c = compareWithRays(lf, rays, k * plan.sourceSize, 0.5 * plan.sourceSize);
      const double scale = toneMapScale(c.reference);
      const std::string name = fmt::format("led_{:g}", k);
      writeExr(out_ / (name + "_rays.exr"), c.reference);
      writeExr(out_ / (name + "_lf.exr"), c.measured);
      // Each picture enlarged to 192 pixels (nearest neighbour): the comparison's pixels are
      // coarse.
      const auto enlarged = [](const Image& img) {
        return enlargeNearest(img, std::max(1, 192 / img.width()));
      };
      writeToneMapped(out_ / (name + "_rays.png"), enlarged(c.reference), scale);
      writeToneMapped(out_ / (name + "_lf.png"), enlarged(c.measured), scale);
      pics.push_back({name + "_rays.png", fmt::format("{:g} sizes: the rays binned", k)});
      pics.push_back({name + "_lf.png",
                      fmt::format("{:g} sizes: the light field ({:.1f} %)", k, 100 * c.error)});
      rows.push_back(
          {fmt::format("{:g}", k), formatLength(c.plane.distance),
           fmt::format("{} x {}", c.plane.resX, c.plane.resY), fmt::format("{:.0f}", c.minRaysLit),
           fmt::format("{:.2f} %", 100 * c.referenceNoise), fmt::format("{:.2f} %", 100 * c.error),
           fmt::format("{:.2f} %", 100 * c.bound),
           std::string(c.error <= c.bound ? "met" : "MISSED")});
    }
  });
  report_.figure(
      pics,
      "The LED's irradiance (lm/m<sup>2</sup>) on planes at k source sizes, each reaching 40&deg; "
      "off the axis: the maker's rays binned beside the imported light field (exact "
      "reconstruction), "
      "one tone scale per plane, at the finest resolution where every lit pixel of the binned rays "
      "holds at least 400 rays.",
      192);
  report_.table({"sizes k", "plane", "pixels", "rays per lit pixel (min)", "rays' own noise",
                 "light field vs rays", "bound sqrt(n&sup2; + 3 %&sup2;)", ""},
                rows);
}

// The imported LED's far field against the rays binned by direction.
void Demo::rayFileFarField(const LightField& lf, const RaySet& set, const fs::path& file) {
  // The far field: the imported light field's IES against the rays binned by direction.
  stage("ray file: far field of the light field against the rays' (led.ies, led_rays.ies)", "",
        [&] {
          FarFieldSpec spec;
          spec.resolutionDeg = 5;
          spec.rays = q(4000000, 400000);
          spec.source = "led.lf.exr";
          const LightField nonneg = makeNonNegative(lf);
          const EmissionSampler sampler(nonneg);
          const IesProfile mine = farFieldIes(sampler, spec);
          spec.source = file.filename().string();
          const IesProfile theirs = farFieldIesOfRays(set, spec);
          writeIes(out_ / "led.ies", mine);
          writeIes(out_ / "led_rays.ies", theirs);
          PlotSeries a{{}, {}, "rays binned by direction", 0x1f77b4, 2.0, false},
              b{{}, {}, "imported light field", 0xd62728, 2.0, true};
          const size_t nv = mine.vertical.size(), nh = mine.horizontal.size();
          double num = 0, den = 0;
          for (size_t i = 0; i < nv; ++i) {
            double sa = 0, sb = 0;
            for (size_t j = 0; j + 1 < nh; ++j) {
              sa += theirs.candela[j * nv + i];
              sb += mine.candela[j * nv + i];
            }
            sa /= static_cast<double>(nh - 1);
            sb /= static_cast<double>(nh - 1);
            a.x.push_back(mine.vertical[i]);
            a.y.push_back(sa);
            b.x.push_back(mine.vertical[i]);
            b.y.push_back(sb);
            if (mine.vertical[i] <= 80) {
              num += (sa - sb) * (sa - sb);
              den += sa * sa;
            }
          }
          Plot plot;
          plot.title =
              "OSRAM LERTDUW S2WP: intensity against the angle from the axis (mean over azimuth)";
          plot.xLabel = "angle from the axis (deg)";
          plot.yLabel = "intensity (cd)";
          plot.yMin = 0;
          plot.series = {a, b};
          writePlot(out_ / "led_farfield.svg", plot);
          report_.figure(
              {{"led_farfield.svg", "far field"}},
              fmt::format("Far field (5&deg; bins) of the imported light field (<code>luxfield ies "
                          "led.lf.exr</code>, "
                          "{:.1f} lm) against the maker's rays binned by direction (<code>luxfield "
                          "ies RAYFILE</code>, "
                          "{:.1f} lm): they differ by {:.2f} % (relative RMS of the azimuth mean "
                          "up to 80&deg;).",
                          mine.totalFlux(), theirs.totalFlux(), 100 * std::sqrt(num / den)),
              560);
        });
}

// The imported LED's two far fields as polar diagrams, on one scale.
void Demo::rayFilePolar() {
  stage(
      "ray file: the two far fields' polar diagrams (led_polar.svg, led_rays_polar.svg)", "", [&] {
        const IesProfile lfFar = readIes(out_ / "led.ies"),
                         raysFar = readIes(out_ / "led_rays.ies");
        // One scale for both: the larger maximum in cd/klm.
        double top = 0;
        for (const IesProfile* p : {&lfFar, &raysFar}) {
          const PhotometricSummary s = photometricSummary(*p);
          top = std::max(top, 1000 * s.maxIntensity / s.flux);
        }
        const auto [mine, mineText] =
            farFieldPolar(lfFar, "led", "OSRAM LED, imported light field", polarOuterRing(top));
        const auto [theirs, theirsText] =
            farFieldPolar(raysFar, "led_rays", "OSRAM LED, the maker's rays", polarOuterRing(top));
        report_.figure({mine, theirs},
                       "The same two far fields as polar diagrams on one scale (cd per 1000 lm "
                       "of each one's flux): the imported light field's, " +
                           mineText + "; the rays', " + theirsText +
                           ". The rays' curves are jagged and their beam narrower because "
                           "100,000 rays in 5&deg; bins leave about twenty in each bin next to the "
                           "axis: the spikes there are their noise, which sets the maximum that "
                           "the beam angle is half of.",
                       400);
      });
}

void Demo::rayFile() {
  section("rayfile");
  const fs::path file = fs::path(LUXFIELD_SOURCE_DATA) / "tm25" /
                        "rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY";
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    report_.paragraph(fmt::format(
        "The ray file {} is not there (a binary moved away from its source tree): skipped.",
        htmlEscape(file.string())));
    return;
  }
  std::optional<RaySet> set;
  std::optional<RayList> rays;
  std::optional<RayImportPlan> plan;
  std::unique_ptr<LightField> lf;
  RayImportReport rep;
  const RayImportOptions options;
  stage("ray file: import the OSRAM LED (led.lf.exr)", "", [&] {
    set.emplace(readTm25(file));
    rays.emplace(set->rayList());
    plan.emplace(planRayImport(*rays, options));
    lf = std::make_unique<LightField>(importRays(*rays, *plan, options, "lm/m^2",
                                                 "OSRAM LERTDUW S2WP (maker's ray file)",
                                                 rayFileProvenance(file.string(), *set), &rep));
    writeLightField(out_ / "led.lf.exr", *lf);
  });
  const LightFieldGeometry& g = plan->geometry;
  const double total = set->totalFlux(), captured = rep.capturedFlux[0];
  report_.paragraph(
      fmt::format("Chosen from the data: S {} beyond the rays' start box ({} across), {} x {} "
                  "views {} apart, M {} beyond S with "
                  "windows of {} x {} pixels of {} (slopes to &plusmn;{:.2f}); {:.1f} rays per "
                  "coefficient, {:.1f} % noise per "
                  "view pixel. Flux: {:.2f} lm of the file's {:.2f} lm captured ({:.2f} %); {:.2f} "
                  "% go backward or steeper than "
                  "80&deg; (outside the two-plane parameterisation).",
                  formatLength(g.zS - plan->sourceZMax), formatLength(plan->sourceSize), g.Nu, g.Nv,
                  formatLength(g.du), formatLength(g.d), g.W, g.H, formatLength(g.ds), plan->slopeX,
                  plan->raysPerCoefficient, 100 * rep.relativeNoise, captured, total,
                  100 * captured / total, 100 * (plan->backwardShare + plan->steepShare)));
  rayFileProjections(*lf, *rays, *plan);
  rayFileFarField(*lf, *set, file);
  rayFilePolar();
}

// The showcase (scenes/showcase/, docs/SCENE.md): each measured lamp where its near field shows,
// rendered with photon maps (two seeds: their mean, and the noise from their difference) and
// beside it the same scene lit by the lamp's own far field (`render --far-field`).
// The bike light has no planned measurement in section 4 (its near field cannot reach 3 %: the
// lenslet strips' stripes need views finer than 65 x 65 allow); here it is planned for 20 % on
// a coarser evaluation grid, enough to light a scene with its stripes.
void Demo::planBikeLight() {
  stage("bike-light: plan for 20 % and simulate it (bike-light_planned.lf.exr)", "", [&] {
    const auto lum = makeLuminaire("bike-light");
    PlanRequest req;
    req.accuracy = quick_ ? 0.3 : 0.2;
    req.resX = q(60, 24);
    req.maxViews = q(65, 17);
    req.pilots = 0;
    Plan plan = planMeasurement(*lum, req);
    if (quick_) {
      plan.chosen.spec.idealFilter = true;
      plan.chosen.spec.accuracy = std::max(plan.chosen.spec.accuracy, 0.05);
    }
    writeLightField(out_ / "bike-light_planned.lf.exr", simulate(*lum, plan.chosen.spec));
  });
}

// One showcase scene rendered near and far, its pictures and caption; its table row (none when
// its light was not made by this run).
namespace {

// A showcase frame: two renders' mean with its noise, and the time both took.
struct ShowcaseFrame {
  SeededRender r;
  double seconds = 0;
};

ShowcaseFrame renderShowcase(const fs::path& sceneFile, const PhotonRenderOptions& o,
                             bool farField) {
  SceneOptions so;
  so.farField = farField;
  const auto s = loadScene(sceneFile, so);
  const auto t0 = std::chrono::steady_clock::now();
  ShowcaseFrame f;
  f.r = renderWithSeeds(
      [&](uint64_t seed) {
        PhotonRenderOptions os = o;
        os.seed = seed;
        return renderPhotonMap(*s, os);
      },
      2, 1);
  f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return f;
}

// The far field's region means against the near field's over the lit regions (those with 5 % of
// the brightest): the median and the largest relative difference; the signed difference map at
// the lit level (the lit regions' mean luminance) into `diffPng`.
std::pair<double, double> farAgainstNear(const Image& near, const Image& far,
                                         const fs::path& diffPng) {
  const std::vector<double> mn = regionMeans(near, 16, 9), mf = regionMeans(far, 16, 9);
  const double peak = *std::max_element(mn.begin(), mn.end());
  double level = 0;
  int lit = 0;
  std::vector<double> diffs;
  for (size_t i = 0; i < mn.size(); ++i)
    if (mn[i] >= 0.05 * peak) {
      level += mn[i];
      ++lit;
      diffs.push_back(std::abs(mf[i] / mn[i] - 1));
    }
  level /= std::max(1, lit);
  std::sort(diffs.begin(), diffs.end());
  writePng(diffPng, signedDifferenceMap(far, near, level, 0.5), {.bitDepth = 8});
  return {diffs.empty() ? 0 : diffs[diffs.size() / 2], diffs.empty() ? 0 : diffs.back()};
}

}  // namespace

// The showcase's photon maps (per seed; docs/PERFORMANCE.md's frames): quasi-random photons, the
// epanechnikov kernel, direct light from the direct map within the scene's radius.
PhotonRenderOptions Demo::showcaseOptions(double directRadius) const {
  PhotonRenderOptions o;
  o.photons = {q(3000000, 100000), q(1500000, 50000), 0};  // per seed
  o.photonNumbers = PhotonNumbers::QuasiRandom;
  o.density.kernel = DensityKernel::Epanechnikov;
  o.density.k = 32;
  o.directRadius = directRadius;
  o.direct = DirectMode::Map;
  o.spp = 1;
  o.gatherRays = q(32, 8);
  return o;
}

std::vector<std::string> Demo::showcaseScene(const nlohmann::json& sc) {
  const std::string scName = sc["name"].get<std::string>();
  const ShowcaseScene* scene = nullptr;
  for (const ShowcaseScene& x : kShowcaseScenes)
    if (scName == x.name) scene = &x;
  LUXFIELD_CHECK(scene != nullptr);
  nlohmann::json j = parseJsonText(scene->json, fmt::format("scenes/showcase/{}.json", scName));
  // The light files are the demo's outputs beside the scene.
  for (auto& l : j["lights"])
    if (l.contains("file")) l["file"] = fs::path(l["file"].get<std::string>()).filename().string();
  const int w = q(1280, 320), h = q(720, 180);
  j["camera"]["resolution"] = {w, h};
  const std::string name = fmt::format("showcase_{}", scName);
  const fs::path sceneFile = out_ / (name + ".json");
  if (!fs::exists(out_ / j["lights"][0]["file"].get<std::string>()))
    return {};  // a light this run did not make
  writeTextFileAtomic(sceneFile, j.dump(1) + "\n");
  const PhotonRenderOptions o = showcaseOptions(sc["directRadius"].get<double>());
  ShowcaseFrame near, far;
  stage(fmt::format("showcase: {} ({}x{}, photon maps, two seeds)", scName, w, h), "",
        [&] { near = renderShowcase(sceneFile, o, false); });
  stage(fmt::format("showcase: {}, far field", scName), "",
        [&] { far = renderShowcase(sceneFile, o, true); });
  writeImage(out_ / (name + ".exr"), near.r.image);
  writeRenderPreview(out_ / (name + ".png"), near.r.image, ToneCurve::Filmic, std::nan(""));
  writeImage(out_ / (name + "_far.exr"), far.r.image);
  // One exposure for both: the far field's picture is comparable with the near field's.
  const double stops = std::log2(litExposureScale(near.r.image));
  writeRenderPreview(out_ / (name + "_far.png"), far.r.image, ToneCurve::Filmic, stops);
  const auto [medianDiff, worstDiff] =
      farAgainstNear(near.r.image, far.r.image, out_ / (name + "_diff.png"));
  report_.figure(
      {{name + ".png", "near field (the light field)"},
       {name + "_far.png", "far field (its ies, at one point)"},
       {name + "_diff.png", "far minus near"}},
      fmt::format(
          "<b>{}</b> ({}x{}): near field {:.0f} s, noise median {:.2f} %, worst {:.2f} % over {} "
          "lit "
          "regions; far field {:.0f} s, noise {:.2f} % / {:.2f} %. The far field's region means "
          "differ from the near field's by {:.1f} % (median) and up to {:.0f} %. {}",
          sc["title"].get<std::string>(), w, h, near.seconds, 100 * near.r.noise.median,
          100 * near.r.noise.worst, near.r.noise.regions, far.seconds, 100 * far.r.noise.median,
          100 * far.r.noise.worst, 100 * medianDiff, 100 * worstDiff,
          sc["farFieldMisses"].get<std::string>()),
      360);
  return std::vector<std::string>{scName,
                                  fmt::format("{}x{}", w, h),
                                  fmt::format("{:.0f} s", near.seconds),
                                  fmt::format("{:.2f} %", 100 * near.r.noise.median),
                                  fmt::format("{:.2f} %", 100 * near.r.noise.worst),
                                  std::to_string(near.r.noise.regions),
                                  fmt::format("{:.0f} s", far.seconds),
                                  fmt::format("{:.1f} %", 100 * medianDiff),
                                  fmt::format("{:.0f} %", 100 * worstDiff)};
}

void Demo::renders() {
  section("renders");
  planBikeLight();
  std::vector<std::vector<std::string>> rows;
  for (const nlohmann::json& sc : demoText()["showcase"])
    if (std::vector<std::string> row = showcaseScene(sc); !row.empty())
      rows.push_back(std::move(row));
  report_.table({"scene", "size", "near field", "noise (median)", "noise (worst)", "lit regions",
                 "far field", "far vs near (median region)", "far vs near (worst region)"},
                rows);
}

}  // namespace luxfield::cli
