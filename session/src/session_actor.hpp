#pragma once

// The session's actor: the policy (policy.hpp) on a strand, wired to the simulation (which
// executes the plans), the planner and deduction. Internal to the session module.

#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "mrs/actors/actor.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/dds/proxy.hpp"
#include "mrs/deduction/deduction_actors.hpp"
#include "mrs/planner/planner_actors.hpp"
#include "mrs/session/policy.hpp"
#include "mrs/session/protocol.hpp"
#include "mrs/session/session.hpp"
#include "mrs/sim/execution.hpp"
#include "mrs/sim/world_snapshot.hpp"

namespace mrs::session {

/// A message from an operator (a source's, or the script's), for the session actor.
struct FromOperator {
  OperatorMessage message;
};

using SessionProtocol =
    std::variant<core::TaskDescription, core::RejectedEvent, planner::PlanReady,
                 sim::ExecutionReport, sim::StepDone, FromOperator, dds::DriverLiveliness>;

/// What the session keeps; outlives a restart of its actor, and is read by the driver once the
/// runtime is idle (and `idle`, from any thread, while pacing).
struct SessionState {
  explicit SessionState(Policy::Options o) : policy(std::move(o)) {}
  Policy policy;
  std::vector<core::RejectedEvent> rejected;
  std::atomic<bool> idle{true};
  std::chrono::steady_clock::time_point wall0;
  std::uint64_t operator_errors = 0;
  // physical events
  std::uint64_t next_event_seq = 0;
  std::size_t events_sent = 0;
  std::atomic<std::size_t> events_refused{0};  // by the driver (admission) or here (mailbox)
  std::vector<double> event_sent_wall_s;
  std::map<std::string, Eigen::Vector3d> wireframe;  // where each wireframe's box centre is
  std::deque<OperatorEvent> pending;                 // waiting for the event before them
  bool busy = false;                                 // an event waits for the simulation
  // execution reports of one instant, gathered until the simulation is quiescent
  std::vector<sim::ExecutionReport> reports;
  bool syncing = false;
  // script answers given "when request N opens"
  std::multimap<std::uint64_t, core::OperatorCommand> on_request;
  // reloads read and checked, until they are put in force
  std::map<std::uint64_t, config::Rules> reloads;
  std::uint64_t reloads_checked = 0;
};

struct SessionWiring {
  const config::Scenario* scenario = nullptr;
  actors::Address<sim::SimulationProtocol> sim;
  actors::Address<planner::ControllerProtocol> planner;
  std::shared_ptr<planner::PatternSlot> patterns;
  actors::Address<deduction::DetectorProtocol> detector;
  actors::Address<deduction::ManagerProtocol> manager;
  std::shared_ptr<deduction::Admission> admission;
  std::shared_ptr<const sim::PublishedWorld> world;  ///< the simulated time, from any thread
  OperatorOutput output;                             ///< may be empty
};

class SessionActor : public actors::Actor<SessionProtocol> {
 public:
  SessionActor(std::shared_ptr<SessionState> state, std::shared_ptr<SessionWiring> wiring)
      : s_(std::move(state)), w_(std::move(wiring)) {}

  void on(core::TaskDescription t);
  void on(core::RejectedEvent r);
  void on(planner::PlanReady r);
  void on(sim::ExecutionReport e);
  void on(sim::StepDone d);
  void on(FromOperator m);
  void on(dds::DriverLiveliness l);

 private:
  [[nodiscard]] double now_s() const;
  [[nodiscard]] double wall_s() const;
  void emit(const nlohmann::json& j) const;
  /// The tasks, their latest plans and executions, and the open requests, into a scene.
  void add_work(nlohmann::json& j) const;
  /// Carries out the policy's commands, in order; answers scripted for requests they open are
  /// given at once. A robot's availability is in force in the simulation before the commands
  /// after it are carried out. Pauses given back are sent last (`flush`), after every pause the
  /// commands took, once nothing is left to do.
  void run(Commands cmds);
  void drain();
  void carry_out(Command& cmd);
  void flush();
  void command(const core::OperatorCommand& c);
  void reload(const core::OperatorCommand& c);
  void next_event();
  /// Asks the simulation where `e`'s wireframe is (`sim::Drag` or `sim::WireframeOf`), then
  /// sends `e` with it and goes on with the events behind it.
  template <typename Ask>
  void locate(Ask ask, OperatorEvent e);
  void send_event(const OperatorEvent& e, const Eigen::Vector3d& position);
  void update_idle();

  std::shared_ptr<SessionState> s_;
  std::shared_ptr<SessionWiring> w_;
  int give_back_planning_ = 0;  // pauses to give back at the end of the handler
  int give_back_reports_ = 0;
  std::deque<Command> todo_;                   // commands not carried out yet
  std::deque<core::OperatorCommand> answers_;  // scripted answers to requests just opened
  bool waiting_ = false;                       // for the simulation to confirm a change
};

}  // namespace mrs::session
