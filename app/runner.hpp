#pragma once

// `mrs run`: the whole pipeline on one runtime. The operator's script drives deduction; each
// deduced task is planned against a description of the physical workcell and executed by the
// robots in the simulation; a composite a weld makes is announced to deduction.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mrs/actors/types.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/core/events.hpp"
#include "mrs/planner/solver.hpp"
#include "mrs/sim/execution.hpp"

namespace mrs::app {

struct RunOptions {
  std::optional<std::uint64_t> seed;  ///< default: the scenario's
  bool deterministic = false;         ///< the deterministic runtime instead of the thread pool
  int threads = 2;
  bool realtime = false;   ///< pace simulated time to the wall clock
  std::string trace_file;  ///< Chrome trace events, if set
  std::string dot_dir;     ///< DOT of nets, patterns and plan trees, if set
  planner::SolverOptions solver;
  /// Deterministic runtime only: make the handler of actor `actor` (by name, e.g.
  /// "task_interpreter") throw on its nth user message, to see its supervisor restart it.
  struct Crash {
    std::string actor;
    std::uint64_t nth_message = 1;
  };
  std::vector<Crash> crashes;
  /// Bound on the detector's mailbox (0: unbounded). A physical event it refuses is counted in
  /// `RunResult::events_refused`, and never half-handled.
  std::size_t detector_mailbox = 0;
  /// Admission limit of deduction (deduction::Admission; 0: none): at most this many physical
  /// events in the pipeline; one more is refused and counted in `RunResult::events_refused`.
  std::uint64_t max_in_flight = 0;
  /// Send all the script's events of one instant before waiting for the pipeline (default:
  /// wait after each). A burst reaches the detector as fast as the driver can send.
  bool bursts = false;
};

/// One task's planning and execution.
struct TaskRun {
  core::TaskDescription task;
  planner::Plan plan;
  std::optional<sim::ExecutionReport> execution;
  double planned_at_s = 0;  ///< simulated time
  int attempt = 1;          ///< 2, 3: a repair, planned again from the state the failure left
  std::string repairs;      ///< the failure this attempt repairs
  double ready_wall_s = 0;  ///< wall time since the run began when the plan was ready
};

struct ObjectState {
  std::string id;
  Eigen::Vector3d solid = Eigen::Vector3d::Zero();
  Eigen::Vector3d wireframe = Eigen::Vector3d::Zero();
  std::string state;  ///< "free", "on <location>", "held by <robot>"
};

struct RunResult {
  std::string scenario;
  std::string file;
  std::uint64_t seed = 0;
  std::string runtime;  ///< "deterministic" or "threads"
  int threads = 1;
  std::uint64_t trace_digest = 0;
  std::vector<core::LocationSpec> locations;
  std::vector<core::TaskDescription> deduced;
  std::vector<core::RejectedEvent> rejected;
  std::vector<TaskRun> tasks;
  std::vector<ObjectState> objects;
  std::vector<std::pair<std::string, std::vector<std::string>>> composites;
  std::vector<actors::ActorMetrics> metrics;
  std::size_t events_sent = 0;     ///< physical events the detector's mailbox took
  std::size_t events_refused = 0;  ///< refused: admission limit or bounded mailbox (RunOptions)
  /// What deduction did with the events it took (see `balance`).
  std::uint64_t events_dragged = 0, events_traced = 0;
  /// Wall time since the run began at which each physical event was sent, by event seq (from 1).
  std::vector<double> event_sent_wall_s;
  double sim_time_s = 0;
  double wall_s = 0;
  std::vector<std::string> files_written;
  /// Sum over tasks of each execution's makespan, and of every step's duration.
  double makespan_s = 0;
  double sequential_s = 0;
};

/// Where every event and task went. Each physical event deduction took ends as a drag (it
/// moves the wireframe), a logical event a net took, or a rejection with a reason; each
/// deduced task ends planned (and executed), needing the operator, or failed to plan. The
/// unaccounted counts are what is left over; anything but 0 means something was lost.
struct Balance {
  std::uint64_t events_in = 0, events_handled = 0, events_rejected = 0;
  std::int64_t events_unaccounted = 0;
  std::uint64_t tasks_deduced = 0, tasks_planned = 0, tasks_needing_operator = 0, tasks_failed = 0;
  std::int64_t tasks_unaccounted = 0;
};
[[nodiscard]] Balance balance(const RunResult& r);

/// Runs `scenario` to the end. Fails (with a message) only when the runtime itself cannot be
/// set up (e.g. the workcell cannot be built, or a crash is asked of an actor that does not
/// exist: the message then starts with kNoSuchActor); a task that cannot be planned or executed
/// is part of the result.
inline constexpr std::string_view kNoSuchActor = "no actor named";
[[nodiscard]] core::Result<RunResult> run(const config::Scenario& scenario,
                                          const RunOptions& options);

/// The report (docs/report-format.md).
[[nodiscard]] nlohmann::json report_json(const RunResult& r);
/// What a person reads at the end of `mrs run`.
[[nodiscard]] std::string summary_text(const RunResult& r);

}  // namespace mrs::app
