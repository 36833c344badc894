#pragma once

// The `mrs` command line as values: parsing is separate from doing, so the parser can be tested
// and fuzzed on its own (tests/fuzz/fuzz_command_line.cpp) and main() only dispatches.

#include <algorithm>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

#include "mrs/config/generate.hpp"
#include "mrs/deduction/reachability.hpp"

namespace mrs::app {

// Exit codes (also in --help).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;     // a task cannot be planned at all, or something was lost
inline constexpr int kExitBadInput = 2;   // usage errors, scenario files with problems
inline constexpr int kExitNeedsUser = 4;  // a task waits on an open request to the operator

/// The folder of the shipped configuration: `$MRS_CONFIG_DIR`, else the source tree's config/.
[[nodiscard]] std::string config_dir();
/// The shipped case study, run when `mrs run` names no scenario.
[[nodiscard]] std::string default_scenario();

/// Where the robots move: in the simulation (`--robots sim`), or each in a driver process of its
/// own that the session reaches over DDS (`--robots dds`, or `dds:ROBOT,ROBOT` for some).
struct RobotsArgs {
  std::string mode = "sim";
  std::vector<std::string> remote;  ///< dds:...: the robots named; empty with plain dds: all
  bool all_remote = false;          ///< --robots dds
  std::uint32_t domain = 0;         ///< --domain: the DDS domain id
  double driver_wait_s = 30;        ///< --driver-wait
  int lease_ms = 500;               ///< --lease-ms: the drivers' liveliness lease
  std::string joint_prefix;         ///< --joint-prefix: the drivers' (dds::joint_prefix)
};

/// Reads `--robots MODE` into `a`: "" if it is valid, else why not.
[[nodiscard]] std::string parse_robots(const std::string& mode, RobotsArgs& a);

/// `mrs robot`: one robot's driver process.
struct RobotArgs {
  std::string scenario;  ///< empty: default_scenario()
  std::string robot;
  std::uint32_t domain = 0;
  double rate_hz = 100;
  int lease_ms = 500;
  std::string joint_prefix;  ///< --joint-prefix (dds::joint_prefix)
  /// "sim", or "ros2_control[:NAMESPACE/CONTROLLER]" (dds::Ros2ControlOptions::parse), with
  /// what the ros2_control one takes (its defaults: dds::Ros2ControlOptions).
  std::string controller = "sim";
  double goal_tolerance = 0.01;
  double goal_time_s = 0.5;
  std::string gripper = "gripper_controller/commands";
  std::vector<double> gripper_closed{1.0}, gripper_open{0.0};
  double gripper_s = 0.5;
  std::string torch = "torch_controller/commands";
};

/// The cell for ROS 2 tools (docs/ros2.md), for `run` and `serve`: over DDS on the robots'
/// `--domain`, and into a rosbag2 bag.
struct Ros2Args {
  bool publish = false;  ///< --ros2
  std::string record;    ///< --record DIR
  [[nodiscard]] bool any() const { return publish || !record.empty(); }
};

struct RunArgs {
  std::string scenario;  ///< empty: default_scenario()
  std::optional<std::uint64_t> seed;
  int threads = 2;
  bool deterministic = false;
  bool realtime = false;
  std::string report;
  std::string trace;
  std::string dot;
  int alternatives = 3;
  long plan_budget = 20000;                                    ///< search nodes per plan
  double plan_seconds = 0;                                     ///< wall-clock cap per plan; 0: none
  bool no_arm_check = false;                                   ///< --no-arm-check
  std::vector<std::pair<std::string, std::uint64_t>> crashes;  ///< --inject-crash ACTOR:N
  std::string operator_io;  ///< "jsonl": a live operator on standard input and output
  bool unpaced = false;     ///< live: as fast as the cell allows instead of the wall clock
  bool approve = false;     ///< every plan waits for the operator's approval
  int max_attempts = 3;
  bool dry_run_alternatives = false;  ///< --dry-run-alternatives
  RobotsArgs robots;
  Ros2Args ros2;
};

/// The folder of the page `mrs serve` serves: `$MRS_WEB_ROOT`, else the source tree's serve/web.
[[nodiscard]] std::string web_root();
/// A fresh access token for `mrs serve` (24 hex digits from std::random_device).
[[nodiscard]] std::string random_token();

struct ServeArgs {
  std::string scenario;  ///< empty: default_scenario()
  std::string host = "127.0.0.1";
  std::uint16_t port = 8080;
  std::optional<std::string> token;  ///< nullopt: random_token()
  std::string web_root;              ///< empty: web_root()
  std::optional<std::uint64_t> seed;
  int threads = 2;
  bool unpaced = false;
  double speed = 1.0;
  int alternatives = 3;
  long plan_budget = 20000;
  double plan_seconds = 1.0;
  bool no_arm_check = false;
  bool approve = false;
  int max_attempts = 3;
  std::string report;
  RobotsArgs robots;
  Ros2Args ros2;
};

/// `mrs replay`: a recorded bag played into the page of `mrs serve`, watch-only.
struct ReplayArgs {
  std::string dir;
  std::string host = "127.0.0.1";
  std::uint16_t port = 8080;
  double speed = 1.0;
  std::string web_root;  ///< empty: web_root()
};

struct NetsCheckArgs {
  std::string file;
  bool json = false;
  bool deadlock = false;  ///< Answer only the deadlock question, by the reduced search.
  std::uint64_t max_states = deduction::ReachabilityOptions{}.max_states;
  unsigned threads = std::max(1U, std::thread::hardware_concurrency());
};

struct NetsExportArgs {
  std::string file;
  std::string to;      ///< "pnml" or "dot"
  std::string output;  ///< empty or "-": standard output
};

/// One parsed invocation of `mrs`.
struct CommandLine {
  enum class Command {
    kNone,
    kRun,
    kServe,
    kRobot,
    kReplay,
    kCheck,
    kGenerate,
    kNetsCheck,
    kNetsExport
  };
  Command command = Command::kNone;
  int verbose = 0;
  bool quiet = false;
  RunArgs run;
  ServeArgs serve;
  RobotArgs robot;
  ReplayArgs replay;
  std::string check_path;
  config::GenerateOptions generate;
  std::string generate_output;
  NetsCheckArgs nets_check;
  NetsExportArgs nets_export;
  std::string help;  ///< the top-level help, printed when no subcommand is given
};

/// Parses `argv`. `--help`, `--version` and usage errors are answered here: their text goes to
/// `out` or `err` and the exit code (0, or kExitBadInput) is returned instead of a CommandLine.
/// Opens no file and changes nothing, whatever the arguments.
[[nodiscard]] std::variant<CommandLine, int> parse_command_line(int argc, const char* const* argv,
                                                                std::ostream& out,
                                                                std::ostream& err);

}  // namespace mrs::app
