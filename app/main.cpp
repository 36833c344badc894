// The `mrs` command line: wires the modules together; no logic of its own.

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <iostream>
#include <string>

#include "mrs/core/log.hpp"
#include "mrs/core/version.hpp"
#include "nets_command.hpp"

namespace {

constexpr int kExitNotBuilt = 3;  // `mrs run` until the scenario runner exists

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "MRS, the Multiple Robot Simulation runtime: deduces an operator's task from the moves of\n"
      "part wireframes, plans it across several robots and executes the plan in a physics\n"
      "simulation.",
      "mrs"};
  app.set_version_flag("-V,--version", std::string("mrs ") + std::string(mrs::core::version()));
  app.require_subcommand(0, 1);

  int verbose = 0;
  bool quiet = false;
  app.add_flag("-v,--verbose", verbose, "More log output (-vv for trace)");
  app.add_flag("-q,--quiet", quiet, "Only warnings and errors");

  std::string scenario;
  auto* run = app.add_subcommand(
      "run", "Run a scenario: deduce, plan and execute (not built yet in this version)");
  run->add_option("scenario", scenario, "Scenario file (default: the shipped case study)");

  int exit_code = 0;
  mrs::app::add_nets_commands(app, exit_code);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here with 0; a usage error is bad input: exit code 2.
    return app.exit(e) == 0 ? 0 : 2;
  }

  mrs::core::setup_logging(quiet          ? mrs::core::Verbosity::kQuiet
                           : verbose >= 2 ? mrs::core::Verbosity::kTrace
                           : verbose == 1 ? mrs::core::Verbosity::kVerbose
                                          : mrs::core::Verbosity::kNormal);

  if (run->parsed()) {
    std::cerr << "mrs run: the scenario runner is not built yet in mrs " << mrs::core::version()
              << "; this version provides the actor runtime only.\n";
    return kExitNotBuilt;
  }
  if (app.get_subcommands().empty()) std::cout << app.help();
  return exit_code;
}
