#include "luxfield/photometry/polar_diagram.h"

#include "luxfield/util/error.h"

namespace luxfield {
namespace {

// One plane's curve: the signed angle t from the nadir, C = c for t >= 0 and c + 180 for t < 0.
PolarSeries planeCurve(const IesProfile& p, double c, double perKlm, PolarSeries s) {
  constexpr double kStep = 0.25;
  for (double t = -180; t <= 180 + 1e-9; t += kStep) {
    s.angleDeg.push_back(t);
    s.value.push_back(perKlm * (t >= 0 ? p.intensityAt(c, t) : p.intensityAt(c + 180, -t)));
  }
  return s;
}

}  // namespace

PolarPlot polarDiagram(const IesProfile& profile, const std::string& title, double lampFlux) {
  const PhotometricSummary s = photometricSummary(profile, lampFlux);
  const double reference = lampFlux > 0 ? lampFlux : s.flux;
  if (!(reference > 0)) fail("polar diagram: the far field sends no light");
  const double perKlm = 1000 / reference;
  PolarPlot plot;
  plot.title = title;
  plot.unit = "cd/klm";
  plot.series = {planeCurve(profile, 0, perKlm, {{}, {}, "C0 - C180", 0xd62728, 2.0, false}),
                 planeCurve(profile, 90, perKlm, {{}, {}, "C90 - C270", 0x1f5fb4, 2.0, true})};
  if (s.c0c180.beam > 0 && s.c0c180.beam < 359) {  // 360: the intensity never falls to half
    plot.marks.push_back({s.c0c180.beamHigh, fmt::format("beam {:.1f}\u00b0", s.c0c180.beam)});
    plot.marks.push_back({s.c0c180.beamLow, ""});
  }
  plot.note = fmt::format(
      "{} lm{}, cd per 1000 lm of {}",
      s.flux >= 1000 ? fmt::format("{:.0f}", s.flux) : fmt::format("{:.4g}", s.flux),
      s.lightOutputRatio ? fmt::format(", light output ratio {:.1f} %", *s.lightOutputRatio) : "",
      lampFlux > 0 ? "the lamps" : "the luminaire");
  plot.note2 = fmt::format(
      "beam {:.1f}\u00b0 x {:.1f}\u00b0, field {:.1f}\u00b0 x {:.1f}\u00b0 (C0-C180 x C90-C270)",
      s.c0c180.beam, s.c90c270.beam, s.c0c180.field, s.c90c270.field);
  return plot;
}

void writePolarDiagram(const std::filesystem::path& path, const IesProfile& profile,
                       const std::string& title, double lampFlux) {
  writePolarPlot(path, polarDiagram(profile, title, lampFlux));
}

}  // namespace luxfield
