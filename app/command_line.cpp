#include "command_line.hpp"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdlib>
#include <ostream>
#include <random>

#include "mrs/core/version.hpp"
#include "ros2_options.hpp"

namespace mrs::app {

std::string config_dir() {
  if (const char* env = std::getenv("MRS_CONFIG_DIR"); env && *env) return env;
  return MRS_CONFIG_DIR;
}

std::string default_scenario() { return config_dir() + "/scenarios/weld_cell.yaml"; }

std::string web_root() {
  if (const char* env = std::getenv("MRS_WEB_ROOT"); env && *env) return env;
  return MRS_WEB_ROOT;
}

std::string random_token() {
  std::random_device rd;
  std::string t;
  for (int i = 0; i < 24; ++i) t.push_back("0123456789abcdef"[rd() % 16]);
  return t;
}

namespace {

// "ACTOR:N" with N >= 1, or nothing.
std::optional<std::pair<std::string, std::uint64_t>> parse_crash(const std::string& c) {
  const auto colon = c.rfind(':');
  if (colon == std::string::npos || colon == 0) return std::nullopt;
  std::uint64_t n = 0;
  const auto end = c.data() + c.size();
  if (std::from_chars(c.data() + colon + 1, end, n).ptr != end || n == 0) return std::nullopt;
  return std::pair{c.substr(0, colon), n};
}

/// How far the planner searches for each plan (docs/patterns.md, "Backtracking and the best
/// plans").
void add_plan_budget(CLI::App& cmd, long& nodes, double& seconds, bool& no_arm_check) {
  cmd.add_option("--plan-budget", nodes,
                 "Search nodes per plan: past the thesis's first answer the planner backtracks "
                 "over every choice for a plan, and the best ones, until it has searched them all "
                 "or this many (then the best found so far, and how far it got)")
      ->check(CLI::Range(1L, 100'000'000L))
      ->default_val(nodes);
  cmd.add_option("--plan-seconds", seconds,
                 "A wall-clock cap on that search per plan (0: none; not deterministic)")
      ->check(CLI::Range(0.0, 3600.0))
      ->default_val(seconds);
  cmd.add_flag("--no-arm-check", no_arm_check,
               "Plan without checking the arms' links along each motion against the other "
               "robots' (only the tools are kept apart); the simulation still stops an arm that "
               "touches something");
}

}  // namespace

std::string parse_robots(const std::string& mode, RobotsArgs& a) {
  a.remote.clear();
  a.all_remote = mode == "dds";
  if (mode == "sim" || mode == "dds") return "";
  if (!mode.starts_with("dds:") || mode.size() == 4)
    return "--robots is sim, dds or dds:ROBOT,ROBOT; not '" + mode + "'";
  for (std::size_t from = 4; from <= mode.size();) {
    const auto comma = std::min(mode.find(',', from), mode.size());
    if (comma == from) return "--robots dds: wants a robot's id between commas: '" + mode + "'";
    a.remote.push_back(mode.substr(from, comma - from));
    from = comma + 1;
  }
  return "";
}

namespace {

void add_robots(CLI::App& cmd, RobotsArgs& a) {
  // --robots is read into a.mode and parsed (parse_robots) once the command line is.
  cmd.add_option("--robots", a.mode,
                 "sim: the robots move in the simulation. dds: each robot is driven by a driver "
                 "process of its own (mrs robot SCENARIO --robot ROBOT), reached over DDS; "
                 "dds:ROBOT,ROBOT: only those (docs/dds.md)")
      ->default_val("sim")
      ->check([](const std::string& v) {
        RobotsArgs scratch;
        return parse_robots(v, scratch);
      });
  cmd.add_option("--domain", a.domain, "The DDS domain id (of --robots dds and --ros2)")
      ->check(CLI::Range(0, 232))
      ->default_val(0);
  cmd.add_option("--driver-wait", a.driver_wait_s,
                 "With --robots dds: seconds to wait for the drivers before the session begins")
      ->check(CLI::Range(0.0, 3600.0))
      ->default_val(30);
  cmd.add_option("--lease-ms", a.lease_ms,
                 "With --robots dds: the drivers' liveliness lease; a driver silent for longer "
                 "is gone and its robot unavailable (as the drivers' --lease-ms)")
      ->check(CLI::Range(20, 60000))
      ->default_val(500);
  cmd.add_option("--joint-prefix", a.joint_prefix,
                 "With --robots dds: the drivers' --joint-prefix (the same pattern for every "
                 "robot, e.g. {robot}_)");
}

void add_robot_controller(CLI::App& robot, RobotArgs& a) {
  robot
      .add_option("--controller", a.controller,
                  "What moves the arm: sim (the simulation's motion), or ros2_control"
                  "[:NAMESPACE/CONTROLLER], a ros2_control robot: each move a "
                  "trajectory_msgs/msg/JointTrajectory to NAMESPACE/CONTROLLER/joint_trajectory, "
                  "the arm followed on NAMESPACE/joint_states, done when every joint is within "
                  "--goal-tolerance (default NAMESPACE /ROBOT, CONTROLLER "
                  "joint_trajectory_controller; docs/ros2.md)")
      ->default_val("sim");
  robot
      .add_option("--goal-tolerance", a.goal_tolerance,
                  "ros2_control: how near its goal every joint must come (rad or m)")
      ->check(CLI::Range(1e-6, 1.0))
      ->default_val(0.01);
  robot
      .add_option("--goal-time", a.goal_time_s,
                  "ros2_control: seconds after the trajectory's end the joints may take to reach "
                  "the goal; then the step fails, naming the joints off it")
      ->check(CLI::Range(0.0, 600.0))
      ->default_val(0.5);
  robot
      .add_option("--gripper", a.gripper,
                  "ros2_control: the gripper's forward command controller's topic "
                  "(std_msgs/msg/Float64MultiArray), under NAMESPACE unless it starts with /; "
                  "none: no gripper command")
      ->default_val("gripper_controller/commands");
  robot
      .add_option("--gripper-closed", a.gripper_closed, "ros2_control: the grasp's command values")
      ->delimiter(',')
      ->default_str("1.0");
  robot.add_option("--gripper-open", a.gripper_open, "ros2_control: the release's command values")
      ->delimiter(',')
      ->default_str("0.0");
  robot
      .add_option("--gripper-time", a.gripper_s,
                  "ros2_control: seconds a grasp or release is given to close or open")
      ->check(CLI::Range(0.0, 60.0))
      ->default_val(0.5);
  robot
      .add_option("--torch", a.torch,
                  "ros2_control: the torch's topic (std_msgs/msg/Float64MultiArray, 1.0 on for "
                  "a weld's duration, then 0.0), under NAMESPACE unless it starts with /; none: "
                  "no torch command")
      ->default_val("torch_controller/commands");
}

void add_robot(CLI::App& app, CommandLine& cl) {
  RobotArgs& a = cl.robot;
  auto* robot = app.add_subcommand(
      "robot",
      "Run one robot's driver: it performs the primitives a session (mrs run or mrs serve with "
      "--robots dds) sends it over DDS, on the session's clock, moving the joints within the "
      "URDF's velocity limits; publishes its joint states (rt/ROBOT/joint_states, "
      "sensor_msgs/msg/JointState) from its start, the arm at the scenario's home until the "
      "first step, and asserts its liveliness. Runs until interrupted (docs/dds.md). The network "
      "is Cyclone DDS's own configuration (CYCLONEDDS_URI).");
  robot->add_option(
      "scenario", a.scenario,
      "Scenario file, the session's (default: the shipped case study, " + default_scenario() + ")");
  robot->add_option("--robot", a.robot, "The robot to drive (its id in the scenario)")->required();
  robot->add_option("--domain", a.domain, "The DDS domain id (the session's --domain)")
      ->check(CLI::Range(0, 232))
      ->default_val(0);
  robot
      ->add_option("--rate", a.rate_hz,
                   "Progress reports (with the joint state) per second of the session's clock; "
                   "the joint state is also published this often on the wall clock")
      ->check(CLI::Range(1.0, 10000.0))
      ->default_val(100);
  robot->add_option("--lease-ms", a.lease_ms, "The liveliness lease (the session's --lease-ms)")
      ->check(CLI::Range(20, 60000))
      ->default_val(500);
  robot->add_option("--joint-prefix", a.joint_prefix,
                    "Put before each joint's URDF name in the joint states, {robot} standing for "
                    "the robot's id: {robot}_ gives robot_1_joint_1, so that the robots of one "
                    "cell have joints of different names (default: the URDF's names)");
  add_robot_controller(*robot, a);
  robot->callback([&cl] { cl.command = CommandLine::Command::kRobot; });
}

void add_run(CLI::App& app, CommandLine& cl, std::vector<std::string>& crashes) {
  RunArgs& a = cl.run;
  auto* run = app.add_subcommand(
      "run",
      "Run a scenario: the operator's script (or a live operator, --operator) is deduced into "
      "tasks, each planned across the robots and executed in the simulation; what the cell "
      "cannot do becomes a request to the operator, which the script or the operator answers. "
      "Prints progress, then what was deduced, the plan trees, each robot's timeline, the "
      "requests and the final state.");
  run->add_option("scenario", a.scenario,
                  "Scenario file (default: the shipped case study, " + default_scenario() + ")");
  run->add_option("--seed", a.seed,
                  "Seed of the runtime, the physics and IK (default: the scenario's)");
  run->add_option("--threads", a.threads, "Threads of the thread-pool runtime")
      ->check(CLI::Range(1, 64))
      ->default_val(2);
  auto* det = run->add_flag("--deterministic", a.deterministic,
                            "Use the deterministic runtime (one thread, seeded delivery order)");
  run->add_flag("--realtime", a.realtime,
                "Pace simulated time to the wall clock (thread pool only)")
      ->excludes(det);
  run->add_option("--report", a.report, "Write the JSON report here (docs/report-format.md)");
  run->add_option(
      "--trace", a.trace,
      "Write Chrome trace events here: actor messages and robot steps (open in Perfetto)");
  run->add_option("--dot", a.dot,
                  "Write Graphviz DOT of the task nets, patterns and plan trees here");
  run->add_option("--alternatives", a.alternatives, "Other plans to keep per task, ranked by cost")
      ->check(CLI::Range(0, 20))
      ->default_val(3);
  add_plan_budget(*run, a.plan_budget, a.plan_seconds, a.no_arm_check);
  auto* live =
      run->add_option(
             "--operator", a.operator_io,
             "jsonl: a live operator: operator messages as JSON Lines on standard input, the "
             "session's on standard output (docs/operator-protocol.md); the script's events "
             "and commands are not played. Paced to the wall clock unless --unpaced; at the "
             "end of input the work in hand is finished")
          ->check(CLI::IsMember({"jsonl"}));
  run->add_flag("--unpaced", a.unpaced,
                "With --operator: run as fast as the cell allows, not paced to the wall clock")
      ->needs(live);
  run->add_flag("--approve", a.approve,
                "Every plan waits for the operator's approval (approve RANK or reject)");
  run->add_option("--max-attempts", a.max_attempts,
                  "Plans per task before a failed execution is handed to the operator")
      ->check(CLI::Range(1, 100))
      ->default_val(3);
  auto* dry = run->add_flag(
      "--dry-run-alternatives", a.dry_run_alternatives,
      "Execute every offered plan of each task in the simulation, each from the same state: the "
      "scenario runs once on the deterministic runtime, then once more per alternative of each "
      "task's first plan with that alternative executed instead of the best. Prints each plan's "
      "outcome; exit 1 if any failed");
  dry->excludes(live);
  run->add_option(
         "--inject-crash", crashes,
         "ACTOR:N: make the actor's handler throw on its Nth message (repeatable; with "
         "--deterministic). The supervisor restarts it; deduction, the planner and the session get "
         "the message again and carry on, the simulation loses its state "
         "(docs/architecture.md 3.1)")
      ->needs(det);
  add_robots(*run, a.robots);
  add_ros2_options(*run, a.ros2);
  run->callback([&cl] { cl.command = CommandLine::Command::kRun; });
}

// "HOST:PORT", "[V6]:PORT" or ":PORT" (loopback); false when it is none of these.
bool parse_listen(const std::string& text, ServeArgs& a) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos) return false;
  std::string host = text.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
    host = host.substr(1, host.size() - 2);
  if (host.empty()) host = "127.0.0.1";
  unsigned port = 0;
  const auto* b = text.data() + colon + 1;
  const auto* e = text.data() + text.size();
  const auto [p, ec] = std::from_chars(b, e, port);
  if (b == e || p != e || ec != std::errc{} || port > 65535) return false;
  a.host = host;
  a.port = static_cast<std::uint16_t>(port);
  return true;
}

void add_serve(CLI::App& app, CommandLine& cl, std::string& listen, bool& listen_given) {
  ServeArgs& a = cl.serve;
  auto* serve = app.add_subcommand(
      "serve",
      "Serve a live session of a scenario to browsers: the virtual model of the cell in 3-D, "
      "where the operator drags the wireframes of parts and answers the cell's requests, and "
      "watches the robots do it. Paced to the wall clock; prints the address to open (with the "
      "access token in it). Several browsers are several operators. Ctrl-C stops the session "
      "within seconds with its report: the work in hand gets 2 s, then what is not done counts "
      "as stopped (exit 130; twice: at once, no report). The scenario's script is not played.");
  serve->add_option("scenario", a.scenario,
                    "Scenario file (default: the shipped case study, " + default_scenario() + ")");
  serve
      ->add_option("--listen", listen,
                   "HOST:PORT to listen on (port 0: any free one). An address other than "
                   "loopback needs a token")
      ->default_str("127.0.0.1:8080")
      ->each([&listen_given](const std::string&) { listen_given = true; });
  serve->add_option("--token", a.token,
                    "The access token: a page that has it may act (drag, answer), one without it "
                    "may only watch (default: a random one, printed in the address). An empty "
                    "token makes every page watch-only (loopback only)");
  serve->add_option("--web-root", a.web_root,
                    "The page's folder (default: $MRS_WEB_ROOT, else " + web_root() + ")");
  serve->add_option("--seed", a.seed, "Seed of the runtime, the physics and IK");
  serve->add_option("--threads", a.threads, "Threads of the runtime")
      ->check(CLI::Range(1, 64))
      ->default_val(2);
  auto* unpaced = serve->add_flag("--unpaced", a.unpaced,
                                  "Run as fast as the cell allows, not paced to the wall clock");
  serve->add_option("--speed", a.speed, "Simulated seconds per wall-clock second")
      ->check(CLI::Range(0.01, 100.0))
      ->default_val(1.0)
      ->excludes(unpaced);
  serve->add_option("--alternatives", a.alternatives, "Other plans to keep per task")
      ->check(CLI::Range(0, 20))
      ->default_val(3);
  add_plan_budget(*serve, a.plan_budget, a.plan_seconds, a.no_arm_check);
  serve->add_flag("--approve", a.approve,
                  "Every plan waits for an operator's approval (its alternatives are shown)");
  serve
      ->add_option("--max-attempts", a.max_attempts,
                   "Plans per task before a failed execution is handed to the operator")
      ->check(CLI::Range(1, 100))
      ->default_val(3);
  serve->add_option("--report", a.report,
                    "At the end, write the JSON report here (with the server's counters)");
  add_robots(*serve, a.robots);
  add_ros2_options(*serve, a.ros2);
  serve->callback([&cl] { cl.command = CommandLine::Command::kServe; });
}

void add_check(CLI::App& app, CommandLine& cl) {
  auto* check =
      app.add_subcommand("check", "Check a scenario file and everything it names; run nothing");
  check->add_option("scenario", cl.check_path, "Scenario file")->required();
  check->callback([&cl] { cl.command = CommandLine::Command::kCheck; });
}

void add_generate(CLI::App& app, CommandLine& cl) {
  config::GenerateOptions& g = cl.generate;
  auto* gen = app.add_subcommand(
      "generate",
      "Write a scenario of weld stations on a grid (the case study's unit, 3.5 m apart): robots, "
      "parts within reach, welding locations (some blocked by an obstacle), pallets, parking "
      "places, "
      "and a script of operators building welded assemblies. The same options give the same file.");
  gen->add_option("--robots", g.robots, "Robots (3 per station)")
      ->check(CLI::Range(1, 3000))
      ->default_val(3);
  gen->add_option("--parts", g.parts, "Parts")->check(CLI::Range(0, 100000))->default_val(30);
  gen->add_option("--operators", g.operators, "Operators")
      ->check(CLI::Range(1, 1000))
      ->default_val(1);
  gen->add_option("--seed", g.seed, "Seed of the layout")->default_val(1);
  gen->add_option("-o,--output", cl.generate_output, "Output file (default: standard output)");
  gen->callback([&cl] { cl.command = CommandLine::Command::kGenerate; });
}

void add_nets(CLI::App& app, CommandLine& cl) {
  auto* nets = app.add_subcommand("nets", "Check and convert Petri nets (task nets and P/T nets)");
  nets->require_subcommand(1);

  NetsCheckArgs& c = cl.nets_check;
  auto* check = nets->add_subcommand(
      "check",
      "Explore the reachability graph of a net (PNML, or a YAML task net) and report states, "
      "edges, bounds, deadlocks, dead transitions, liveness and one-safety; for task nets also "
      "nondeterminism and unreachable states. With --deadlock, answer only whether a deadlock "
      "is reachable");
  check->add_option("file", c.file, "Net file: .pnml, or .yaml/.yml task net")
      ->required()
      ->check(CLI::ExistingFile);
  check->add_flag("--json", c.json, "Print a JSON object instead of the text report");
  check->add_flag("--deadlock", c.deadlock,
                  "Answer only whether a deadlock is reachable, with a witness if so, by a search "
                  "reduced with stubborn sets (it keeps every reachable deadlock, so the answer is "
                  "exact; the other figures are not computed)");
  check
      ->add_option("--max-states", c.max_states,
                   "Stop exploring (or, with --deadlock, searching) after this many markings, at "
                   "most 2^31 (the report then says it is incomplete)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 31));
  check
      ->add_option("--threads", c.threads,
                   "Threads exploring the reachability graph (the answer does not depend on it; "
                   "--deadlock searches on one)")
      ->capture_default_str()
      ->check(CLI::Range(1U, 64U));
  check->callback([&cl] { cl.command = CommandLine::Command::kNetsCheck; });

  NetsExportArgs& e = cl.nets_export;
  auto* exp =
      nets->add_subcommand("export", "Convert a net to strict standard PNML or Graphviz DOT");
  exp->add_option("file", e.file, "Net file: .pnml, or .yaml/.yml task net")
      ->required()
      ->check(CLI::ExistingFile);
  exp->add_option("--to", e.to, "Output format")->required()->check(CLI::IsMember({"pnml", "dot"}));
  exp->add_option("-o,--output", e.output, "Output file (default: standard output)");
  exp->callback([&cl] { cl.command = CommandLine::Command::kNetsExport; });
}

}  // namespace

std::variant<CommandLine, int> parse_command_line(int argc, const char* const* argv,
                                                  std::ostream& out, std::ostream& err) {
  CommandLine cl;
  CLI::App app{
      "MRS, the Multiple Robot Simulation runtime: deduces an operator's task from the moves of\n"
      "part wireframes, plans it across several robots and executes the plan in a physics\n"
      "simulation.\n\n"
      "Exit codes: 0 done; 1 a task cannot be planned at all (or something was lost); 2 bad\n"
      "input (usage, files); 4 a task waits on an open request to the operator; 130 stopped\n"
      "by Ctrl-C before the work in hand was done (the report says what was not finished).",
      "mrs"};
  app.set_version_flag("-V,--version", std::string("mrs ") + std::string(core::version()));
  app.require_subcommand(0, 1);
  app.fallthrough();  // -v and -q also after the subcommand: `mrs run -q`
  app.add_flag("-v,--verbose", cl.verbose, "More log output (-vv for trace)");
  app.add_flag("-q,--quiet", cl.quiet, "Only warnings and errors");

  std::vector<std::string> crashes;
  add_run(app, cl, crashes);
  std::string listen;
  bool listen_given = false;
  add_serve(app, cl, listen, listen_given);
  add_robot(app, cl);
  std::string replay_listen;
  bool replay_listen_given = false;
  add_replay(app, cl, replay_listen, replay_listen_given);
  add_check(app, cl);
  add_generate(app, cl);
  add_nets(app, cl);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version end here with 0; a usage error is bad input.
    return app.exit(e, out, err) == 0 ? kExitOk : kExitBadInput;
  }
  for (const auto& c : crashes) {
    auto crash = parse_crash(c);
    if (!crash) {
      err << "mrs run: --inject-crash wants ACTOR:N (N >= 1, e.g. task_interpreter:3), not '" << c
          << "'\n";
      return kExitBadInput;
    }
    cl.run.crashes.push_back(std::move(*crash));
  }
  for (auto* r : {&cl.run.robots, &cl.serve.robots}) (void)parse_robots(r->mode, *r);
  if (listen_given && !parse_listen(listen, cl.serve)) {
    err << "mrs serve: --listen wants HOST:PORT (e.g. 127.0.0.1:8080, [::1]:8080, :0), not '"
        << listen << "'\n";
    return kExitBadInput;
  }
  if (ServeArgs at; replay_listen_given) {
    if (!parse_listen(replay_listen, at)) {
      err << "mrs replay: --listen wants HOST:PORT (e.g. 127.0.0.1:8080, :0), not '"
          << replay_listen << "'\n";
      return kExitBadInput;
    }
    cl.replay.host = at.host;
    cl.replay.port = at.port;
  }
  if (cl.command == CommandLine::Command::kNone) cl.help = app.help();
  return cl;
}

}  // namespace mrs::app
