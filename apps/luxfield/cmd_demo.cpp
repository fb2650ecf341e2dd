// luxfield demo --out out/: runs the pipeline as far as it exists on the built-in defaults.
// Today: the bases with their duals, the bellq filter slides, and a synthetic light field with
// projections from the lens outwards.
#include <chrono>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "luxfield/lightfield/format.h"
#include "luxfield/lightfield/projection.h"
#include "luxfield/lightfield/synthetic.h"
#include "luxfield/util/error.h"
#include "luxfield/util/fileio.h"
#include "luxfield/util/progress.h"

namespace luxfield::cli {
namespace {

struct DemoArgs {
  std::string out = "out";
};

template <typename F>
void stage(const char* what, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!quiet()) std::printf("  %-52s %7.2f s\n", what, s);
}

void run(const DemoArgs& a) {
  const fs::path out(a.out);
  ensureOutputDirectory(out);
  if (!quiet()) std::printf("luxfield demo -> %s/\n", a.out.c_str());
  for (const std::string& name : basisNames()) {
    stage(fmt::format("basis {}: dual, plots (basis_{}.svg/.png)", name, name).c_str(), [&] {
      const BasisPair pair = makeBasisPair(name);
      writeBasisPlot(pair, (out / fmt::format("basis_{}.svg", name)).string());
      writeBasisPlot(pair, (out / fmt::format("basis_{}.png", name)).string());
    });
  }
  stage("bellq filter slides, 30 mm at 1016 dpi (filters/)", [&] {
    FiltersArgs f;
    f.out = (out / "filters").string();
    writeFilters(f);
  });
  stage("bellq filter slides on 1:50000 film (filters_film/)", [&] {
    FiltersArgs f;
    f.out = (out / "filters_film").string();
    f.filmRange = "1:50000";
    writeFilters(f);
  });
  // A synthetic beam whose radiance lies in the basis span, projected from the lens outwards.
  LightFieldGeometry g;
  g.Nu = g.Nv = 15;
  g.du = g.dv = 1e-3;
  g.W = g.H = 64;
  g.ds = g.dt = 0.25e-3;
  g.sw = g.sh = 4;
  LightFieldInfo info;
  info.unit = "relative";
  info.description = "demo: synthetic tilted beam in the span of bellq";
  stage("synthetic beam light field, 15x15 views (beam.lf.exr)", [&] {
    const LightField lf = makeSpanLightField(g, info, beamCoefficients(5e-3, 0.06, g.d, 0.03, 0.0));
    writeLightField(out / "beam.lf.exr", lf);
  });
  stage("projections z = 0, 55 mm, 200 mm, 750 mm (projection_*.exr/.png)", [&] {
    const LightField lf = readLightField(out / "beam.lf.exr");
    for (double z : {0.0, 0.055, 0.2, 0.75}) {
      ProjectionSpec p;
      p.distance = z;
      p.width = p.height = 0.02 + 0.3 * z;
      p.resX = p.resY = 192;
      const Image img = project(lf, p);
      const std::string name = fmt::format("projection_{:03.0f}mm", z * 1e3);
      writeProjection(out / (name + ".exr"), img);
      writeProjection(out / (name + ".png"), img);
    }
  });
}

}  // namespace

void addDemoCommand(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand("demo", "Run the pipeline on the built-in defaults");
  cmd->add_option("--out", a->out, "Output folder")->capture_default_str();
  cmd->callback([a] { run(*a); });
}

}  // namespace luxfield::cli
