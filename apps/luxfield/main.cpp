// luxfield: from measured light sources to physically based rendering.
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "cli.h"
#include "luxfield/util/error.h"

int main(int argc, char** argv) {
  auto app = luxfield::cli::makeApp();
  try {
    app->parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app->exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app->exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app->exit(e);
  } catch (const CLI::ParseError& e) {
    // A bad option or value: one line naming it, exit 1, like every other error.
    std::fprintf(stderr, "luxfield: error: %s (see luxfield --help)\n", e.what());
    return 1;
  } catch (const luxfield::Error& e) {
    // A ParameterError names the flag of the library's quantity.
    std::fprintf(stderr, "luxfield: error: %s\n", luxfield::cli::errorMessage(e).c_str());
    return 1;
  } catch (const std::bad_alloc&) {
    // Every size is bounded where it is parsed; what is left is a request larger than this
    // machine: name the command line that asked for it.
    std::string command = "luxfield";
    for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
    std::fprintf(stderr,
                 "luxfield: error: out of memory running `%s` (ask for fewer views, pixels, "
                 "photons or rays)\n",
                 command.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "luxfield: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
