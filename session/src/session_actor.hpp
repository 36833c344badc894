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

using SessionProtocol = std::variant<core::TaskDescription, core::RejectedEvent, planner::PlanReady,
                                     sim::ExecutionReport, sim::StepDone, FromOperator,
                                     dds::DriverLiveliness, core::ObjectTaskState>;

/// Where an operator event's wireframe is asked for (the event waits for the answer).
using Locate = std::variant<sim::Drag, sim::WireframeOf>;

/// What the session keeps; outlives a restart of its actor, and is read by the session loop once
/// the runtime is idle (and `idle`, from any thread, while pacing). A fresh instance (after a
/// handler threw) carries on from it: the answers the old instance waited for are lost with it,
/// so the new one asks again for each (`SessionActor::on_start`), without taking the pauses
/// the first asks took.
struct SessionState {
  explicit SessionState(Policy::Options o) : policy(std::move(o)) {}
  Policy policy;
  std::vector<core::RejectedEvent> rejected;
  std::map<std::string, core::ObjectTaskState> task_states;  // each object's, in its task net
  std::atomic<bool> idle{true};
  std::chrono::steady_clock::time_point wall0;
  std::uint64_t operator_errors = 0;
  // physical events
  std::uint64_t next_event_seq = 0;
  std::size_t events_sent = 0;
  std::atomic<std::size_t> events_refused{0};  // by the session loop (admission) or here (mailbox)
  std::vector<double> event_sent_wall_s;
  std::map<std::string, Eigen::Isometry3d> wireframe;  // each wireframe's box: centre, turn
  std::deque<OperatorEvent> pending;                   // waiting for the event before them
  bool busy = false;                                   // an event waits for the simulation
  // execution reports of one instant, gathered until the simulation is quiescent
  std::vector<sim::ExecutionReport> reports;
  bool syncing = false;
  // script answers given "when request N opens"
  std::multimap<std::uint64_t, core::OperatorCommand> on_request;
  // reloads read and checked, until they are put in force
  std::map<std::uint64_t, config::Rules> reloads;
  std::uint64_t reloads_checked = 0;
  // the actor's work in hand
  int give_back_planning = 0;  // pauses to give back at the end of the handler
  int give_back_reports = 0;
  std::deque<Command> todo;                   // commands not carried out yet
  std::deque<core::OperatorCommand> answers;  // scripted answers to requests just opened
  bool waiting = false;  // for the simulation to confirm a robot's availability (Sync)
  // answers asked of the simulation and not come yet
  std::map<std::uint64_t, PlanCmd> describing;  // by task: the plan's description
  std::optional<std::pair<Locate, OperatorEvent>> locating;
  std::uint64_t next_look = 0;
  std::map<std::uint64_t, std::variant<Hello, StateQuery>> looking;  // a snapshot for these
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
  void on(core::ObjectTaskState st);
  /// A fresh instance asks again what the one before it waited for.
  void on_start() override;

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
  void perform(Commands cmds);
  void drain();
  void carry_out(Command& cmd);
  // One per policy command (policy.hpp): a command without one does not compile.
  void apply(PlanCmd c);
  void apply(ExecuteCmd c);
  void apply(EndPlanningCmd c);
  void apply(AnnounceCmd c);
  void apply(SetAvailableCmd c);
  void apply(InterruptCmd c);
  void apply(ApplyReloadCmd c);
  void apply(TaskNotice c);
  void apply(PlanNotice c);
  void apply(ExecutionNotice c);
  void apply(RequestOpened c);
  void apply(RequestClosed c);
  void apply(CommandReply c);
  // One per operator message (protocol.hpp).
  void take(Hello msg);
  void take(StateQuery msg);
  void take(MoveByHand msg);
  void take(OperatorEvent msg);
  void take(core::OperatorCommand msg);
  void flush();
  void command(const core::OperatorCommand& c);
  void reload(const core::OperatorCommand& c);
  void next_event();
  /// Asks the simulation where `e`'s wireframe is (`sim::Drag` or `sim::WireframeOf`), then
  /// sends `e` with it and goes on with the events behind it.
  void locate(Locate ask, OperatorEvent e);
  void ask_location();
  /// Asks for the description task `seq`'s plan is made from (`describing`).
  void ask_description(std::uint64_t seq, bool planning);
  void described(std::uint64_t seq, actors::Reply<core::WorkcellModel> m);
  /// Asks for the end of the instant's reports (`syncing`), then hands them to the policy.
  void ask_reports_synced();
  /// Waits until a robot's availability is in force (`waiting`).
  void ask_available_synced();
  /// Asks for a snapshot of the world for a welcome or a scene (`looking`).
  void ask_snapshot(std::uint64_t look);
  void send_event(const OperatorEvent& e, const Eigen::Isometry3d& box);
  void update_idle();

  std::shared_ptr<SessionState> s_;
  std::shared_ptr<SessionWiring> w_;
};

}  // namespace mrs::session
