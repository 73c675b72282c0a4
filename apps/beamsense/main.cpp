// beamsense: command-line tool over the library (simulate, reconstruct, compare).
// Exit status: see common.hpp (0 ok, 1 internal error, 2 bad input, 3 flagged frames,
// CLI11's codes >= 100 for a malformed command line).
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include "beamsense/core/error.hpp"
#include "common.hpp"

#ifndef BEAMSENSE_VERSION
#define BEAMSENSE_VERSION "0.1.0"  // keep in step with project(VERSION) in CMakeLists.txt
#endif

int main(int argc, char** argv) {
  using namespace beamsense::cli;
  CLI::App app{"beamsense: reconstruct the deformed shape of a beam from strain sensors (SI units: m, N, "
               "N m, rad; strain dimensionless)",
               "beamsense"};
  app.set_version_flag("--version", std::string("beamsense ") + BEAMSENSE_VERSION);
  app.require_subcommand(1);
  const std::string exit_status =
      "Exit status: 0 success; 1 internal error (a bug); 2 bad input (config, CSV, model, option value); "
      "3 reconstruct flagged some frames; >= 100 malformed command line.";
  app.footer(exit_status);  // inherited by the subcommands added below

  Runner runner;
  add_simulate(app, runner);
  add_reconstruct(app, runner);
  add_compare(app, runner);
  add_fe(app, runner);
  add_modes(app, runner);
  add_multiblade(app, runner);
  add_serve(app, runner);
  add_replay(app, runner);
  add_study(app, runner);
  add_report(app, runner);
  add_section(app, runner);
  app.footer(exit_status + "\nRun 'beamsense <command> --help' for a command's options.");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return runner ? runner() : exit_internal;
  } catch (const beamsense::InputError& e) {
    fmt::print(stderr, "beamsense: error: {}\n", e.what());
    return exit_input;
  } catch (const beamsense::InvariantError& e) {
    fmt::print(stderr, "beamsense: internal error (a bug in beamsense, please report it): {}\n", e.what());
    return exit_internal;
  } catch (const std::exception& e) {
    fmt::print(stderr, "beamsense: internal error: {}\n", e.what());
    return exit_internal;
  } catch (...) {
    fmt::print(stderr, "beamsense: internal error: unknown exception\n");
    return exit_internal;
  }
}
