// The whole command line as a library: main.cpp runs it for the binary, the Python module
// (python/) for luxfield.run(...) and the keyword wrappers (simulate, process, render, ...).
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <string>
#include <vector>

namespace luxfield::cli {

// The application with its global options (-q/--quiet, --threads) and every subcommand.
std::unique_ptr<CLI::App> makeApp();

// Runs one command line (the arguments after the program name). Errors are thrown, not printed:
// CLI::Error for a bad option (help and version requests included), ParameterError with the
// library's quantity, Error for everything else a user can cause.
void run(const std::vector<std::string>& args);

// The one-line message the binary prints for an error (without "luxfield: error: "): a
// ParameterError names the flag of its parameter, as the user typed it.
std::string errorMessage(const std::exception& e);

}  // namespace luxfield::cli
