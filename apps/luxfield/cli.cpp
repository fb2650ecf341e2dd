#include "cli.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

#include "commands.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"

namespace luxfield::cli {

namespace {
// The global options as parsed (CLI11 keeps pointers to them): one command line at a time.
struct GlobalOptions {
  bool quiet = false;
  int threads = 0;
};
// CLI11 reads "nan", "inf" and "1e999" into a double option as they are: no option of luxfield
// means a value that is not finite, so any value that is a whole number but not a finite one is
// refused, for every option of the commands given, before a command runs.
void refuseNonFiniteNumbers(const CLI::App& app) {
  for (const CLI::Option* o : app.get_options())
    for (const std::string& r : o->results()) {
      const char* begin = r.c_str();
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      if (end != begin && *end == '\0' && !std::isfinite(v))
        throw CLI::ValidationError(o->get_name(), "'" + r + "' is not a finite number");
    }
  for (const CLI::App* sub : app.get_subcommands()) refuseNonFiniteNumbers(*sub);
}
// The options that take a length (a number with its unit, "30mm") or a pair of lengths
// ("27.15mmx18.1mm"), shown as such in --help and read so by Python's luxfield.command, which
// gives a float for one as metres.
void markLengthOptions(CLI::App& app) {
  static const std::set<std::string> kLength = {"--aperture",
                                                "--camera-distance",
                                                "--capture-camera-distance",
                                                "--direct-radius",
                                                "--distance",
                                                "--distances",
                                                "--dual-width",
                                                "--focal-length",
                                                "--focus",
                                                "--focus-offset",
                                                "--gap",
                                                "--radius",
                                                "--screen-distance",
                                                "--sensor-distance",
                                                "--sizes",
                                                "--slide-width",
                                                "--widths",
                                                "--pitch",
                                                "--spacing"};
  static const std::set<std::string> kLengthPair = {"--screen", "--sensor", "--size", "--centre"};
  for (CLI::Option* o : app.get_options()) {
    if (o->get_lnames().empty()) continue;
    const std::string name = "--" + o->get_lnames().front();
    if (kLength.count(name)) o->type_name("LENGTH");
    if (kLengthPair.count(name)) o->type_name("LENGTHxLENGTH");
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) markLengthOptions(*sub);
}

}  // namespace

std::unique_ptr<CLI::App> makeApp() {
  auto app = std::make_unique<CLI::App>(
      "luxfield: accurate light source acquisition and rendering (Goesele et al. 2003)");
  app->require_subcommand(1);
  app->set_version_flag("--version", "luxfield 0.1.0");
  auto globals = std::make_shared<GlobalOptions>();
  app->add_flag("-q,--quiet", globals->quiet, "No progress bars or summaries");
  app->add_option("--threads", globals->threads, "Worker threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber);
  CLI::App* root = app.get();
  app->parse_complete_callback([globals, root] {
    refuseNonFiniteNumbers(*root);
    setQuiet(globals->quiet || quiet());
    setThreadCount(globals->threads);
  });
  addBasisCommand(*app);
  addFiltersCommand(*app);
  addLightFieldCommands(*app);
  addAcquireCommands(*app);
  addProcessCommand(*app);
  addCheckCommand(*app);
  addCalibrateCommand(*app);
  addSamplingCommands(*app);
  addRenderCommand(*app);
  addPlanCommand(*app);
  addStudyCommand(*app);
  addImportCommand(*app);
  addDemoCommand(*app);
  markLengthOptions(*app);
  return app;
}

void run(const std::vector<std::string>& args) {
  auto app = makeApp();
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them last first
  app->parse(reversed);
}

std::string errorMessage(const std::exception& e) {
  if (const auto* p = dynamic_cast<const ParameterError*>(&e))
    return flagOf(p->parameter()) + ": " + p->problem();
  return e.what();
}

}  // namespace luxfield::cli
