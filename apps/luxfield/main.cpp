// luxfield: from measured light sources to physically based rendering.
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "commands.h"
#include "luxfield/util/error.h"
#include "luxfield/util/parallel.h"
#include "luxfield/util/progress.h"

int main(int argc, char** argv) {
  CLI::App app{"luxfield: accurate light source acquisition and rendering (Goesele et al. 2003)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "luxfield 0.1.0");
  bool quietFlag = false;
  int threads = 0;
  app.add_flag("-q,--quiet", quietFlag, "No progress bars or summaries");
  app.add_option("--threads", threads, "Worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
  app.parse_complete_callback([&] {
    luxfield::setQuiet(quietFlag);
    luxfield::setThreadCount(threads);
  });
  luxfield::cli::addBasisCommand(app);
  luxfield::cli::addFiltersCommand(app);
  luxfield::cli::addLightFieldCommands(app);
  luxfield::cli::addAcquireCommands(app);
  luxfield::cli::addProcessCommand(app);
  luxfield::cli::addSamplingCommands(app);
  luxfield::cli::addRenderCommand(app);
  luxfield::cli::addPlanCommand(app);
  luxfield::cli::addStudyCommand(app);
  luxfield::cli::addImportCommand(app);
  luxfield::cli::addDemoCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // A bad option or value: one line naming it, exit 1, like every other error.
    std::fprintf(stderr, "luxfield: error: %s (see luxfield --help)\n", e.what());
    return 1;
  } catch (const luxfield::ParameterError& e) {
    // The library names the quantity; the command line names its flag.
    std::fprintf(stderr, "luxfield: error: %s: %s\n", luxfield::cli::flagOf(e.parameter()).c_str(), e.problem().c_str());
    return 1;
  } catch (const luxfield::Error& e) {
    std::fprintf(stderr, "luxfield: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    // Every size is bounded where it is parsed; what is left is a request larger than this
    // machine: name the command line that asked for it.
    std::string command = "luxfield";
    for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
    std::fprintf(stderr, "luxfield: error: out of memory running `%s` (ask for fewer views, pixels, photons or rays)\n",
                 command.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "luxfield: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
