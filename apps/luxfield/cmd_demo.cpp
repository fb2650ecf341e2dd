// luxfield demo --out out/: runs the pipeline as far as it exists on the built-in defaults.
// Today: the bases with their duals (plots and JSON) and the bellq filter slides.
#include <chrono>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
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
}

}  // namespace

void addDemoCommand(CLI::App& app) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand("demo", "Run the pipeline on the built-in defaults");
  cmd->add_option("--out", a->out, "Output folder")->capture_default_str();
  cmd->callback([a] { run(*a); });
}

}  // namespace luxfield::cli
