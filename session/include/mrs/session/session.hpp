#pragma once

/// A cell session: the whole pipeline on one runtime, with the operator in the loop. The
/// operator's messages (the scenario's script, or a live source) drive deduction; each deduced
/// task is planned against a description of the physical workcell and executed by the robots in
/// the simulation; what the operator must decide becomes an open request that an answer closes.
/// `mrs run` is a session (docs/architecture.md section 2).

#include <Eigen/Core>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "mrs/actors/types.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/core/events.hpp"
#include "mrs/dds/link.hpp"
#include "mrs/dds/memory_link.hpp"
#include "mrs/planner/solver.hpp"
#include "mrs/session/policy.hpp"
#include "mrs/session/protocol.hpp"
#include "mrs/sim/execution.hpp"
#include "mrs/sim/world_snapshot.hpp"

namespace mrs::session {

/// Where a live session's operator messages come from (the scenario's script is the other
/// source). `next` blocks until a message has come, and returns nullopt once the source has
/// ended; it is called from the session loop's thread only.
class OperatorSource {
 public:
  struct Item {
    std::optional<OperatorMessage> message;  ///< or, when it could not be read:
    std::optional<ProtocolError> error;
    /// The message's line in a JSONL source (1, 2, ...), for errors; 0 where the source has
    /// no lines (the server's connections: their errors go back to the connection instead).
    std::uint64_t line = 0;
  };
  virtual ~OperatorSource() = default;
  virtual std::optional<Item> next() = 0;
};

/// Where the session's messages to the operator go (one JSON message at a time; called from
/// the runtime's threads, one call at a time).
using OperatorOutput = std::function<void(const nlohmann::json&)>;

struct RunOptions {
  std::optional<std::uint64_t> seed;  ///< default: the scenario's
  bool deterministic = false;         ///< the deterministic runtime instead of the thread pool
  int threads = 2;
  bool realtime = false;  ///< pace simulated time to the wall clock
  double speed = 1.0;     ///< paced: simulated seconds per wall-clock second
  /// Where the simulation publishes its snapshots (for a viewer to read from any thread); the
  /// session makes its own if not set.
  std::shared_ptr<sim::PublishedWorld> world;
  std::string trace_file;  ///< Chrome trace events, if set
  /// Called with each delivery (actors::Runtime::set_trace_hook; from several threads at once
  /// on the thread pool). RunResult::metrics names the actors by id.
  actors::TraceHook on_delivery;
  std::string dot_dir;  ///< DOT of nets, patterns and plan trees, if set
  planner::SolverOptions solver;
  /// Every plan waits for the operator's approval (per operator: the `approval` command).
  bool approval = false;
  /// Plans per task before a failed execution goes to the operator.
  int max_attempts = 3;
  /// A live operator instead of the scenario's script (its physical events and commands are
  /// then not played; its faults are). Not owned.
  OperatorSource* live = nullptr;
  /// The session's messages to the operators (docs/operator-protocol.md), if set.
  OperatorOutput output;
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
  /// wait after each). A burst reaches the detector as fast as the session loop can send.
  bool bursts = false;
  /// Robots whose drivers run elsewhere, reached over `drivers` (docs/dds.md): each gets a
  /// proxy actor instead of moving in the simulation. Empty: every robot is in the process.
  std::set<std::string> remote_robots;
  std::shared_ptr<dds::SessionLink> drivers;
  /// Instead of `drivers`: the remote robots' drivers run as actors on the session's runtime,
  /// over this bus in memory (on the deterministic runtime, a replayable stand-in for `mrs
  /// robot` processes).
  std::shared_ptr<dds::MemoryBus> memory_drivers;
  /// How long the session waits for the remote robots' drivers before it begins.
  std::chrono::milliseconds driver_wait{30'000};
  /// Task seq -> rank: that task's first plan executes its rank-N plan (`dry_run_alternatives`).
  std::map<std::uint64_t, int> execute_rank;
  /// Set (e.g. on Ctrl-C) to end a live session soon: once the live source has ended, the work
  /// in hand gets `stop_grace` of wall time to finish, then the session stops where it is and
  /// the tasks not finished count as stopped (`RunResult::stopped`).
  std::shared_ptr<const std::atomic<bool>> stop;
  std::chrono::milliseconds stop_grace{2000};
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
  /// The session was stopped (RunOptions::stop) before the work in hand was done: the tasks not
  /// finished count as stopped, and the exit code is 130.
  bool stopped = false;
  /// The robots driven by drivers elsewhere (RunOptions::remote_robots), and over what:
  /// "dds" or "memory"; empty: every robot moved in the simulation.
  std::vector<std::string> remote_robots;
  std::string drivers_over;
  int threads = 1;
  std::uint64_t trace_digest = 0;
  std::vector<core::LocationSpec> locations;
  std::vector<core::TaskDescription> deduced;
  std::vector<core::RejectedEvent> rejected;
  std::vector<TaskRun> tasks;  ///< every plan made or executed, in the order it was
  std::map<std::uint64_t, TaskState> task_states;  ///< how each deduced task ended
  std::vector<Request> requests;
  std::vector<Reload> reloads;
  /// Operator messages the session could not take (malformed, or commands it refused).
  std::uint64_t operator_errors = 0;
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
/// deduced task ends done (executed: its goal holds), cancelled by the operator, waiting on an
/// open request to the operator, or failed (it cannot be planned at all). The unaccounted
/// counts are what is left over; anything but 0 means something was lost.
struct Balance {
  std::uint64_t events_in = 0, events_handled = 0, events_rejected = 0;
  std::int64_t events_unaccounted = 0;
  std::uint64_t tasks_deduced = 0, tasks_done = 0, tasks_cancelled = 0, tasks_needing_operator = 0,
                tasks_failed = 0;
  /// Drags folded into another task: corrections of its goal, or overtaken by its weld.
  std::uint64_t tasks_merged = 0;
  /// Tasks not finished when the session was stopped (Ctrl-C; `RunResult::stopped`).
  std::uint64_t tasks_stopped = 0;
  std::int64_t tasks_unaccounted = 0;
  std::uint64_t requests_opened = 0, requests_open = 0;
};
[[nodiscard]] Balance balance(const RunResult& r);

/// What `mrs run` exits with: 130 if the session was stopped before its work was done, else 1
/// if a task failed (it cannot be planned at all), else 4 if a task waits on the operator (an
/// open request), else 0.
[[nodiscard]] int exit_code(const RunResult& r);

/// Runs the session to the end: the script's last event (or the live source's end), then the
/// work in hand. Fails (with a message) only when the runtime itself cannot be set up (e.g. the
/// workcell cannot be built, or a crash is asked of an actor that does not exist: the message
/// then starts with kNoSuchActor); a task that cannot be planned or executed is part of the
/// result.
inline constexpr std::string_view kNoSuchActor = "no actor named";
[[nodiscard]] core::Result<RunResult> run(const config::Scenario& scenario,
                                          const RunOptions& options);

/// One offered plan of a task, executed in the simulation from the state the task was planned
/// in (`mrs run --dry-run-alternatives`).
struct DryRun {
  std::uint64_t task_seq = 0;
  std::string action;
  int rank = 1;            ///< 1: the planner's best
  double estimated_s = 0;  ///< its estimated makespan
  bool executed = false;   ///< it ran (false: the session did not get to it)
  bool ok = false;         ///< every step of it succeeded
  double makespan_s = 0;   ///< executed
  std::string failure;     ///< the first failed step, or why it did not run
};

/// Runs the scenario on the deterministic runtime, then again once for each alternative of each
/// task's first plan with that alternative executed instead of the best (the same seed, so the
/// same state when it is planned). Rank 1 of each task is the first run's. `progress` is called
/// for each plan executed.
///
/// `by_rank`: instead, one run per rank N >= 2 in which every task's first plan executes its
/// rank-N plan (fewer runs for large cells). Each plan still executes from the state it was
/// planned in, but a task's state then follows the other tasks' rank-N plans, so the plans
/// offered can differ from the first run's.
[[nodiscard]] core::Result<std::vector<DryRun>> dry_run_alternatives(
    const config::Scenario& scenario, RunOptions options,
    const std::function<void(const DryRun&)>& progress = {}, bool by_rank = false);

}  // namespace mrs::session
