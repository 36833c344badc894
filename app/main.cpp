// The `mrs` command line: wires the modules together; no logic of its own.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "command_line.hpp"
#include "mrs/config/generate.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/core/log.hpp"
#include "nets_command.hpp"
#include "runner.hpp"

namespace {

using namespace mrs::app;  // the exit codes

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
  for (const auto& [actor, n] : a.crashes) o.crashes.push_back({actor, n});
  auto result = mrs::app::run(*scenario, o);
  if (!result) {
    std::cerr << "mrs run: " << result.error().message << "\n";
    return result.error().message.starts_with(mrs::app::kNoSuchActor) ? kExitBadInput : kExitFailed;
  }
  if (!a.report.empty()) {
    if (int rc = write_file(a.report, mrs::app::report_json(*result).dump(2) + "\n"); rc != 0)
      return rc;
    result->files_written.push_back(a.report);
  }
  std::cout << mrs::app::summary_text(*result);
  int rc = kExitOk;
  for (const auto& t : result->tasks) {
    if (t.plan.status == mrs::planner::Plan::Status::kNeedsUser && rc == kExitOk)
      rc = kExitNeedsUser;
    if (t.plan.status == mrs::planner::Plan::Status::kFailed || (t.execution && !t.execution->ok))
      rc = kExitFailed;
  }
  return rc;
}

int check(const std::string& path) {
  auto scenario = mrs::config::load_scenario(path);
  if (!scenario) {
    std::cerr << scenario.error().to_string();
    return kExitBadInput;
  }
  std::cout << fmt::format(
      "{}: scenario {} is valid: {} robots, {} objects, {} locations, {} task net(s), "
      "{} action patterns, {} operator events\n",
      path, scenario->name, scenario->model.robots.size(), scenario->model.objects.size(),
      scenario->model.locations.size(), scenario->task_nets.size(),
      scenario->patterns->names().size(), scenario->script.size());
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  auto parsed = parse_command_line(argc, argv, std::cout, std::cerr);
  if (const int* exit_code = std::get_if<int>(&parsed)) return *exit_code;
  auto& cl = std::get<CommandLine>(parsed);

  mrs::core::setup_logging(cl.quiet          ? mrs::core::Verbosity::kQuiet
                           : cl.verbose >= 2 ? mrs::core::Verbosity::kTrace
                           : cl.verbose == 1 ? mrs::core::Verbosity::kVerbose
                                             : mrs::core::Verbosity::kNormal);

  switch (cl.command) {
    case CommandLine::Command::kRun:
      return run(cl.run);
    case CommandLine::Command::kCheck:
      return check(cl.check_path);
    case CommandLine::Command::kGenerate: {
      cl.generate.config_dir = std::filesystem::absolute(config_dir()).lexically_normal().string();
      const auto text = mrs::config::generate_scenario(cl.generate);
      if (cl.generate_output.empty()) {
        std::cout << text;
        return kExitOk;
      }
      return write_file(cl.generate_output, text);
    }
    case CommandLine::Command::kNetsCheck:
      return nets_check(cl.nets_check);
    case CommandLine::Command::kNetsExport:
      return nets_export(cl.nets_export);
    case CommandLine::Command::kNone:
      std::cout << cl.help;
      return kExitOk;
  }
  return kExitOk;
}
