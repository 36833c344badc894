#pragma once

// The parts of `session::run`, each in its own file:
// - cell.cpp: building the cell's actors on a runtime (`build_cell`) and waiting for them
//   (`Cell::settle`);
// - script.cpp: playing the scenario's script, commands and faults at their times;
// - live_feed.cpp: taking a live operator's messages as they come;
// - collect.cpp: ending the run (the grace period of a stop) and collecting the result.

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <vector>

#include "mrs/actors/deterministic_runtime.hpp"
#include "mrs/actors/thread_pool_runtime.hpp"
#include "mrs/actors/trace.hpp"
#include "mrs/deduction/deduction_actors.hpp"
#include "mrs/session/session.hpp"
#include "mrs/sim/execution.hpp"
#include "mrs/sim/kinematics_cache.hpp"
#include "mrs/sim/world_snapshot.hpp"
#include "session_actor.hpp"

namespace mrs::session {

/// The running cell of one session: its runtime and every actor on it, the simulated workcell,
/// the session's state, and the link to remote drivers. Members are in the order of their
/// lifetimes: what the actors use outlives the runtimes, which are destroyed first.
struct Cell {
  Cell(const config::Scenario& scenario, const RunOptions& options) : s(scenario), o(options) {}
  Cell(const Cell&) = delete;
  Cell& operator=(const Cell&) = delete;

  const config::Scenario& s;
  const RunOptions& o;

  // Used by the actors and the trace hook, so declared before the runtimes.
  actors::ChromeTraceRecorder recorder;
  std::mutex digest_mu;
  actors::TraceDigest thread_digest;  ///< the thread pool's deliveries (the other digests itself)
  std::shared_ptr<sim::Workcell> workcell;
  std::unique_ptr<sim::KinematicsCache> kinematics;
  std::shared_ptr<const deduction::TaskDBase> db;
  std::shared_ptr<dds::SessionLink> link;  ///< to remote drivers, if any

  std::unique_ptr<actors::DeterministicRuntime> det;
  std::unique_ptr<actors::ThreadPoolRuntime> pool;
  actors::Runtime* rt = nullptr;  ///< the one of the two that runs

  std::shared_ptr<sim::PublishedWorld> published;
  std::shared_ptr<std::atomic<int>> waiting_for_drivers;
  std::shared_ptr<SessionState> state;
  std::shared_ptr<SessionWiring> wiring;
  actors::Address<SessionProtocol> session;
  deduction::DeductionPipeline deduction;
  std::uint64_t state_errors = 0;  ///< messages the live source could not read

  /// Waits until the cell has nothing left to do now: on the deterministic runtime, until it
  /// is idle; on threads, also for drivers' reports and, when paced, for the clock to reach
  /// `until` (or the work in hand to end, for an infinite `until`).
  void settle(double until);
  /// An operator's message into the session; a physical event first passes deduction's
  /// admission control (refused, the operator is told).
  void to_session(OperatorMessage m);
  /// Asks the simulation to run to `until` and waits for it.
  void run_until(double until);
};

/// Builds the cell of `s`, its actors spawned and the scenario's objects announced to deduction;
/// waits for the remote drivers. Fills `r`'s description of the run.
/// `wall0`: when the run began, on the wall clock.
[[nodiscard]] core::Result<std::unique_ptr<Cell>> build_cell(
    const config::Scenario& s, const RunOptions& o, std::chrono::steady_clock::time_point wall0,
    RunResult& r);

/// Plays the scenario's script: its physical events, timed commands and faults, each at its
/// time.
void play_script(Cell& c);
/// Makes `fault` happen now (`t`, for the log): a robot out, a grasp that will fail, an object
/// moved by hand.
void apply_fault(const config::FaultEvent& fault,
                 const actors::Address<sim::SimulationProtocol>& sim, double t);
/// Takes the live operator's messages (`RunOptions::live`) until the input ends.
void play_live(Cell& c);

/// The end of the input: the work in hand is finished (or, stopped, given its grace period),
/// then the result is collected into `r`.
void finish(Cell& c, RunResult& r);

}  // namespace mrs::session
