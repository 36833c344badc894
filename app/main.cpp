// The `mrs` command line: wires the modules together; no logic of its own.

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <signal.h>
#include <unistd.h>

#include "command_line.hpp"
#include "mrs/config/generate.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/core/log.hpp"
#include "mrs/serve/server.hpp"
#include "mrs/session/jsonl.hpp"
#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"
#include "nets_command.hpp"
#include "robot_command.hpp"
#include "ros2_command.hpp"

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

// The scenario named (the case study when none is), or nothing with its problems printed.
std::optional<mrs::config::Scenario> load(const std::string& given) {
  const std::string path = given.empty() ? default_scenario() : given;
  spdlog::info("loading {}", path);
  auto scenario = mrs::config::load_scenario(path);
  if (!scenario) {
    std::cerr << scenario.error().to_string();
    return std::nullopt;
  }
  return std::move(*scenario);
}

std::shared_ptr<std::atomic<bool>>& stop_flag() {
  static auto flag = std::make_shared<std::atomic<bool>>(false);
  return flag;
}
std::atomic<bool>* g_stop = nullptr;  // what the handler may touch (no allocation there)

extern "C" void on_stop_signal(int) {
  if (g_stop->exchange(true)) std::_Exit(130);  // the second: at once, no report
  // The first: the blocked read of standard input fails with EINTR (no SA_RESTART), so the
  // live source ends.
  static constexpr char kMsg[] =
      "mrs run: interrupted: the session stops within seconds (Ctrl-C again to stop at once)\n";
  (void)!::write(2, kMsg, sizeof kMsg - 1);
}

void install_stop_handler() {
  g_stop = stop_flag().get();
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

/// `mrs run --dry-run-alternatives`: every offered plan executed, each from the same state.
int dry_run(const mrs::config::Scenario& scenario, mrs::session::RunOptions o) {
  std::cout << "dry run of the offered plans of " << scenario.name
            << " (deterministic runtime, seed " << (o.seed ? *o.seed : scenario.seed) << ")\n";
  int failed = 0;
  auto runs = mrs::session::dry_run_alternatives(
      scenario, std::move(o), [&](const mrs::session::DryRun& d) {
        if (!d.ok) ++failed;
        std::cout << fmt::format("  task {} {} plan {}: estimated {:.2f} s, ", d.task_seq, d.action,
                                 d.rank, d.estimated_s)
                  << (d.ok ? fmt::format("executed ok in {:.2f} s", d.makespan_s)
                           : "FAILED: " + d.failure)
                  << "\n"
                  << std::flush;
      });
  if (!runs) {
    std::cerr << "mrs run: " << runs.error().message << "\n";
    return kExitFailed;
  }
  std::cout << fmt::format("{} plan(s) executed, {} failed\n", runs->size(), failed);
  return failed == 0 ? 0 : kExitFailed;
}

/// The options of planning and approval, which `run` and `serve` share.
template <typename Args>
void set_planning(const Args& a, mrs::session::RunOptions& o) {
  o.solver.alternatives = a.alternatives;
  o.solver.max_nodes = a.plan_budget;
  o.solver.max_seconds = a.plan_seconds;
  o.solver.check_arms = !a.no_arm_check;
  o.approval = a.approve;
  o.max_attempts = a.max_attempts;
}

int run(const RunArgs& a) {
  auto scenario = load(a.scenario);
  if (!scenario) return kExitBadInput;
  mrs::session::RunOptions o;
  o.seed = a.seed;
  o.deterministic = a.deterministic;
  o.threads = a.threads;
  o.realtime = a.realtime;
  o.trace_file = a.trace;
  o.dot_dir = a.dot;
  set_planning(a, o);
  for (const auto& [actor, n] : a.crashes) o.crashes.push_back({actor, n});
  if (auto why = connect_drivers(a.robots, *scenario, o); !why.empty()) {
    std::cerr << "mrs run: " << why << "\n";
    return kExitBadInput;
  }
  if (a.dry_run_alternatives) return dry_run(*scenario, std::move(o));
  // A live operator on standard input and output: the summary then goes to standard error,
  // and standard output carries protocol messages only.
  const bool live = a.operator_io == "jsonl";
  std::optional<mrs::session::JsonlSource> source;
  auto output = std::make_shared<mrs::session::JsonlOutput>(std::cout);
  if (live) {
    source.emplace(std::cin);
    o.live = &*source;
    // Ctrl-C: the input ends (the read is interrupted) and the session stops within seconds,
    // with its report; a second Ctrl-C ends the process at once.
    install_stop_handler();
    o.stop = stop_flag();
    o.output = [output](const nlohmann::json& j) { (*output)(j); };
    o.realtime = !a.unpaced && !a.deterministic;
  }
  std::string why;
  auto cell = start_cell(a.ros2, a.robots, *scenario, o, why);
  if (!why.empty()) {
    std::cerr << "mrs run: " << why << "\n";
    return kExitBadInput;
  }
  auto result = mrs::session::run(*scenario, o);
  if (!result) {
    (void)finish_cell(std::move(cell), a.ros2, nullptr);
    std::cerr << "mrs run: " << result.error().message << "\n";
    return result.error().message.starts_with(mrs::session::kNoSuchActor) ? kExitBadInput
                                                                          : kExitFailed;
  }
  if (!a.report.empty()) {
    if (int rc = write_file(a.report, mrs::session::report_json(*result).dump(2) + "\n"); rc != 0)
      return rc;
    result->files_written.push_back(a.report);
  }
  const auto end = mrs::session::end_message(*result);
  if (int bag_rc = finish_cell(std::move(cell), a.ros2, &end); bag_rc != 0) return bag_rc;
  const int rc = mrs::session::exit_code(*result);
  if (live) {
    (*output)(mrs::session::end_message(*result));
    std::cerr << mrs::session::summary_text(*result);
  } else {
    std::cout << mrs::session::summary_text(*result);
  }
  return rc;
}

int serve(const ServeArgs& a) {
  auto scenario = load(a.scenario);
  if (!scenario) return kExitBadInput;
  if (auto why = record_problem(a.ros2); !why.empty()) {
    std::cerr << "mrs serve: " << why << "\n";
    return kExitBadInput;
  }
  auto world = std::make_shared<mrs::sim::PublishedWorld>();
  mrs::serve::ServerOptions so;
  so.host = a.host;
  so.port = a.port;
  so.token = a.token ? *a.token : random_token();
  so.web_root = a.web_root.empty() ? web_root() : a.web_root;
  so.handle_signals = true;
  auto server = mrs::serve::Server::start(*scenario, so, world);
  if (!server) {
    std::cerr << "mrs serve: " << server.error().message << "\n";
    return kExitBadInput;
  }
  auto& srv = **server;
  std::cout << "mrs serve: " << scenario->name
            << " is live. Open this address in a browser:\n\n    " << srv.url() << "\n\n"
            << (so.token.empty() ? "(no token: every connection may watch, none may act)\n"
                                 : "Without the token a page may watch but not act. ")
            << "Ctrl-C ends the session.\n"
            << std::flush;
  mrs::session::RunOptions o;
  o.seed = a.seed;
  o.threads = a.threads;
  o.realtime = !a.unpaced;
  o.speed = a.speed;
  set_planning(a, o);
  o.live = &srv;
  o.stop = so.stop;
  o.world = world;
  if (auto why = connect_drivers(a.robots, *scenario, o); !why.empty()) {
    srv.shutdown();
    std::cerr << "mrs serve: " << why << "\n";
    return kExitBadInput;
  }
  o.output = [&srv](const nlohmann::json& j) { srv.send(j); };
  std::string why;
  auto cell = start_cell(a.ros2, a.robots, *scenario, o, why);
  if (!why.empty()) {
    srv.shutdown();
    std::cerr << "mrs serve: " << why << "\n";
    return kExitBadInput;
  }
  auto result = mrs::session::run(*scenario, o);
  if (!result) {
    (void)finish_cell(std::move(cell), a.ros2, nullptr);
    srv.shutdown();
    std::cerr << "mrs serve: " << result.error().message << "\n";
    return kExitFailed;
  }
  const auto end = mrs::session::end_message(*result);
  srv.send(end);
  const int bag_rc = finish_cell(std::move(cell), a.ros2, &end);
  srv.shutdown();
  if (bag_rc != 0) return bag_rc;
  if (!a.report.empty()) {
    auto report = mrs::session::report_json(*result);
    report["serve"] = mrs::serve::to_json(srv.counters());
    if (int rc = write_file(a.report, report.dump(2) + "\n"); rc != 0) return rc;
    result->files_written.push_back(a.report);
  }
  std::cout << mrs::session::summary_text(*result);
  const auto c = srv.counters();
  std::cout << fmt::format(
      "serve: {} connection(s), {} message(s) taken, {} frame(s) refused, {} state frame(s) "
      "sent ({} skipped for slow clients)\n",
      c.connections_total, c.messages_forwarded, c.rejected(), c.state_frames_sent,
      c.state_frames_skipped);
  return mrs::session::exit_code(*result);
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
    case CommandLine::Command::kServe:
      return serve(cl.serve);
    case CommandLine::Command::kRobot:
      return robot_driver(cl.robot);
    case CommandLine::Command::kReplay:
      return replay(cl.replay);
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
