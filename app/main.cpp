// The `mrs` command line: wires the modules together; no logic of its own.

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <filesystem>
#include <charconv>
#include <fstream>
#include <iostream>
#include <string>

#include "mrs/config/generate.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/core/log.hpp"
#include "mrs/core/version.hpp"
#include "nets_command.hpp"
#include "runner.hpp"

namespace {

// Exit codes (also in --help).
constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;     // a task could not be planned or its execution failed
constexpr int kExitBadInput = 2;   // usage errors, scenario files with problems
constexpr int kExitNeedsUser = 4;  // a task needs the operator's decision

std::string config_dir() {
  if (const char* env = std::getenv("MRS_CONFIG_DIR"); env && *env) return env;
  return MRS_CONFIG_DIR;
}

std::string default_scenario() { return config_dir() + "/scenarios/weld_cell.yaml"; }

struct RunArgs {
  std::string scenario;
  std::optional<std::uint64_t> seed;
  int threads = 2;
  bool deterministic = false;
  bool realtime = false;
  std::string report;
  std::string trace;
  std::string dot;
  int alternatives = 3;
  std::vector<std::string> crashes;
};

int write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) {
    std::cerr << "mrs: cannot write " << path << "\n";
    return kExitBadInput;
  }
  return kExitOk;
}

int run(const RunArgs& a) {
  const std::string path = a.scenario.empty() ? default_scenario() : a.scenario;
  spdlog::info("loading {}", path);
  auto scenario = mrs::config::load_scenario(path);
  if (!scenario) {
    std::cerr << scenario.error().to_string();
    return kExitBadInput;
  }
  mrs::app::RunOptions o;
  o.seed = a.seed;
  o.deterministic = a.deterministic;
  o.threads = a.threads;
  o.realtime = a.realtime;
  o.trace_file = a.trace;
  o.dot_dir = a.dot;
  o.solver.alternatives = a.alternatives;
  for (const auto& c : a.crashes) {
    const auto colon = c.rfind(':');
    std::uint64_t n = 0;
    const bool ok = colon != std::string::npos && colon > 0 &&
                    std::from_chars(c.data() + colon + 1, c.data() + c.size(), n).ptr == c.data() + c.size() &&
                    n > 0;
    if (!ok) {
      std::cerr << "mrs run: --inject-crash wants ACTOR:N (N >= 1, e.g. task_interpreter:3), not '" << c << "'\n";
      return kExitBadInput;
    }
    o.crashes.push_back({c.substr(0, colon), n});
  }
  auto result = mrs::app::run(*scenario, o);
  if (!result) {
    std::cerr << "mrs run: " << result.error().message << "\n";
    return result.error().message.starts_with(mrs::app::kNoSuchActor) ? kExitBadInput : kExitFailed;
  }
  if (!a.report.empty()) {
    if (int rc = write_file(a.report, mrs::app::report_json(*result).dump(2) + "\n"); rc != 0) return rc;
    result->files_written.push_back(a.report);
  }
  std::cout << mrs::app::summary_text(*result);
  int rc = kExitOk;
  for (const auto& t : result->tasks) {
    if (t.plan.status == mrs::planner::Plan::Status::kNeedsUser && rc == kExitOk) rc = kExitNeedsUser;
    if (t.plan.status == mrs::planner::Plan::Status::kFailed || (t.execution && !t.execution->ok)) rc = kExitFailed;
  }
  return rc;
}

int check(const std::string& path) {
  auto scenario = mrs::config::load_scenario(path);
  if (!scenario) {
    std::cerr << scenario.error().to_string();
    return kExitBadInput;
  }
  std::cout << fmt::format("{}: scenario {} is valid: {} robots, {} objects, {} locations, {} task net(s), "
                           "{} action patterns, {} operator events\n",
                           path, scenario->name, scenario->model.robots.size(), scenario->model.objects.size(),
                           scenario->model.locations.size(), scenario->task_nets.size(),
                           scenario->patterns->names().size(), scenario->script.size());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "MRS, the Multiple Robot Simulation runtime: deduces an operator's task from the moves of\n"
      "part wireframes, plans it across several robots and executes the plan in a physics\n"
      "simulation.\n\n"
      "Exit codes: 0 done; 1 a task could not be planned or executed; 2 bad input (usage, files);\n"
      "4 a task needs the operator's decision.",
      "mrs"};
  app.set_version_flag("-V,--version", std::string("mrs ") + std::string(mrs::core::version()));
  app.require_subcommand(0, 1);
  app.fallthrough();  // -v and -q also after the subcommand: `mrs run -q`

  int verbose = 0;
  bool quiet = false;
  app.add_flag("-v,--verbose", verbose, "More log output (-vv for trace)");
  app.add_flag("-q,--quiet", quiet, "Only warnings and errors");

  RunArgs run_args;
  auto* run_cmd = app.add_subcommand(
      "run", "Run a scenario: the operator's script is deduced into tasks, each planned across the robots "
             "and executed in the simulation. Prints progress, then what was deduced, the plan trees, each "
             "robot's timeline and the final state.");
  run_cmd->add_option("scenario", run_args.scenario,
                      "Scenario file (default: the shipped case study, " + default_scenario() + ")");
  run_cmd->add_option("--seed", run_args.seed, "Seed of the runtime, the physics and IK (default: the scenario's)");
  run_cmd->add_option("--threads", run_args.threads, "Threads of the thread-pool runtime")
      ->check(CLI::Range(1, 64))
      ->default_val(2);
  auto* det = run_cmd->add_flag("--deterministic", run_args.deterministic,
                                "Use the deterministic runtime (one thread, seeded delivery order)");
  run_cmd->add_flag("--realtime", run_args.realtime, "Pace simulated time to the wall clock (thread pool only)")
      ->excludes(det);
  run_cmd->add_option("--report", run_args.report, "Write the JSON report here (docs/report-format.md)");
  run_cmd->add_option("--trace", run_args.trace,
                      "Write Chrome trace events here: actor messages and robot steps (open in Perfetto)");
  run_cmd->add_option("--dot", run_args.dot, "Write Graphviz DOT of the task nets, patterns and plan trees here");
  run_cmd->add_option("--alternatives", run_args.alternatives, "Other plans to keep per task, ranked by cost")
      ->check(CLI::Range(0, 20))
      ->default_val(3);
  run_cmd
      ->add_option("--inject-crash", run_args.crashes,
                   "ACTOR:N: make the actor's handler throw on its Nth message (repeatable; with "
                   "--deterministic). The supervisor restarts it and hands it the message again")
      ->needs(det);

  std::string check_path;
  auto* check_cmd = app.add_subcommand("check", "Check a scenario file and everything it names; run nothing");
  check_cmd->add_option("scenario", check_path, "Scenario file")->required();

  mrs::config::GenerateOptions gen;
  std::string gen_out;
  auto* gen_cmd = app.add_subcommand(
      "generate", "Write a scenario of weld stations on a grid (the case study's unit, 3.5 m apart): robots, "
                  "parts within reach, welding locations (some blocked by an obstacle), pallets, parking places, "
                  "and a script of operators building welded assemblies. The same options give the same file.");
  gen_cmd->add_option("--robots", gen.robots, "Robots (3 per station)")->check(CLI::Range(1, 3000))->default_val(3);
  gen_cmd->add_option("--parts", gen.parts, "Parts")->check(CLI::Range(0, 100000))->default_val(30);
  gen_cmd->add_option("--operators", gen.operators, "Operators")->check(CLI::Range(1, 1000))->default_val(1);
  gen_cmd->add_option("--seed", gen.seed, "Seed of the layout")->default_val(1);
  gen_cmd->add_option("-o,--output", gen_out, "Output file (default: standard output)");

  int exit_code = 0;
  mrs::app::add_nets_commands(app, exit_code);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here with 0; a usage error is bad input: exit code 2.
    return app.exit(e) == 0 ? 0 : kExitBadInput;
  }

  mrs::core::setup_logging(quiet          ? mrs::core::Verbosity::kQuiet
                           : verbose >= 2 ? mrs::core::Verbosity::kTrace
                           : verbose == 1 ? mrs::core::Verbosity::kVerbose
                                          : mrs::core::Verbosity::kNormal);

  if (run_cmd->parsed()) return run(run_args);
  if (check_cmd->parsed()) return check(check_path);
  if (gen_cmd->parsed()) {
    gen.config_dir = std::filesystem::absolute(config_dir()).lexically_normal().string();
    const auto text = mrs::config::generate_scenario(gen);
    if (gen_out.empty()) {
      std::cout << text;
      return kExitOk;
    }
    return write_file(gen_out, text);
  }
  if (app.get_subcommands().empty()) std::cout << app.help();
  return exit_code;
}
