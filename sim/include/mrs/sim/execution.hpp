#pragma once

/// Robots executing planned primitives concurrently in simulated time.
///
///   session --(ExecutePlan, Interrupt)--> SimulationActor (owns the Workcell and the Schedule)
///       ^                                     | releases each step when the steps it waits
///       '--(StepDone per step, ExecutionReport)-' for are done, performs it, steps the world
///
/// The simulation's actor owns the plans' partial order (`Schedule`, schedule.hpp, plain C++)
/// and the primitives together: a step released by a completion starts at that completion's
/// simulated time, in the same handler, so independent steps of different robots run side by
/// side with no message between an outcome and the steps it releases. The motion itself
/// (`Motion`) is plain C++.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <atomic>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "mrs/actors/actor.hpp"
#include "mrs/actors/sink.hpp"
#include "mrs/core/workcell_model.hpp"
#include "mrs/sim/schedule.hpp"
#include "mrs/sim/time_gate.hpp"
#include "mrs/sim/workcell.hpp"
#include "mrs/sim/world_snapshot.hpp"

namespace mrs::sim {

/// A joint-space motion from `from` to `to`: straight in joint space with a cubic time scaling,
/// as fast as the URDF velocity limits allow (peak speed 1.5 x the mean).
class Motion {
 public:
  Motion(Eigen::VectorXd from, Eigen::VectorXd to, const RobotModel& model);
  [[nodiscard]] double duration_s() const noexcept { return duration_s_; }
  [[nodiscard]] Eigen::VectorXd at(double t_s) const;
  /// The joints' velocities `t_s` into the motion (zero at both ends).
  [[nodiscard]] Eigen::VectorXd velocity_at(double t_s) const;

 private:
  Eigen::VectorXd from_, to_;
  double duration_s_ = 0;
};

// ---- SimulationActor

/// Perform `primitive` with `robot`, outside any plan; the reply comes when it is done in
/// simulated time.
struct Perform {
  using Reply = StepOutcome;
  std::string robot;
  Primitive primitive;
};
/// Someone moves an object by hand: its solid goes to `position` (its box centre there, its
/// orientation kept; the wireframe, the operator's goal, stays). Taken out of a gripper, it is no
/// longer held, and the holding robot's step under way fails.
struct MoveByHand {
  std::string object;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};
/// Internal: advance the world (the actor sends it to itself while anything is in motion).
struct Advance {};
/// Read the workcell (on the simulation's strand): poses for reports and tests, and the robots
/// out of use now (taken out by the operator, a fault or the scenario, or their driver gone).
struct ReadCell {
  struct Object {
    std::string id;
    Eigen::Vector3d solid;
    Eigen::Vector3d wireframe;
  };
  struct Reply {
    std::vector<Object> objects;
    std::set<std::string> unavailable;
  };
};
/// Advance the world to `time_s` and hold it there (even with robots mid-motion) until the next
/// RunUntil: how a runner keeps the operator's script and the robots on one clock. While no arm
/// moves and every object is at rest, the clock jumps instead of stepping. +infinity: run while
/// anything moves, then stop (the default).
struct RunUntil {
  double time_s = 0;
};
/// The operator moved an object's wireframe: its box centre is now at `position`, and it is
/// turned as `orientation` says (none: as it was).
struct SetWireframe {
  std::string object;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::optional<Eigen::Matrix3d> orientation;
};
/// The operator drags an object's wireframe onto `location` (resting on its floor, at its
/// centre + `offset`), or to `point` + `offset` when no location is named: the rule is
/// core::drag_destination's, with the object's box and orientation as it stands now. With
/// `yaw_rad`, the wireframe is also turned about the cell's vertical axis to that heading
/// (core::with_yaw: its tilt kept); without, its orientation is kept. Answered with the pose of
/// the wireframe's box (its centre, how it is turned), or an error for an unknown object or
/// location (and nothing changes).
struct Drag {
  using Reply = core::Result<Eigen::Isometry3d>;
  std::string object;
  std::string location;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::optional<double> yaw_rad;
};
/// The workcell as the planner sees it (`describe()`, world_model.hpp), from the physics.
struct Describe {
  using Reply = core::WorkcellModel;
  /// For a plan: simulated time stands still from now (`Pause::kPlanning`) until the sender
  /// gives the pause back, with the plan's `ExecutePlan` or with a `Gate`.
  bool planning = false;
};
/// A robot becomes unavailable (a fault) or available again. An unavailable robot's running
/// primitive fails at once, and every primitive it is asked to perform fails, with the reason.
struct SetAvailable {
  std::string robot;
  bool available = false;
  /// The robot's driver (docs/dds.md) went or came back. Kept apart from the robot's own
  /// availability (faults, the operator, the scenario): a driver that comes back does not make
  /// available a robot that is unavailable for another reason.
  bool driver = false;
};
/// Faults to inject: `robot` becomes unavailable once it has completed `after_steps`
/// primitives; the next grasp of `slips` fails (the part slipped).
struct InjectFault {
  std::string robot;
  int after_steps = 0;
  std::string slips;
};
/// Answered (with the simulated time) once the messages the sender sent before it are applied:
/// a sender that must know a change is in force (a robot available again) before it goes on.
/// After an `ExecutionReport`, the answer comes after every other report the simulation has
/// sent so far: whoever asks has every report of the instant and can act on them together.
struct Sync {
  using Reply = double;
};
/// The pose of `object`'s wireframe's box: where its centre is, how it is turned.
struct WireframeOf {
  using Reply = core::Result<Eigen::Isometry3d>;
  std::string object;
};
// ---- Robots whose primitives a driver performs (docs/dds.md)
//
// For such a robot the simulation keeps the twin and the driver keeps the time of the motion:
// the simulation resolves a primitive (the goal of a move) and sends it to the robot's driver
// (`DriveStep`, through a proxy actor), grants the drivers simulated time a turn at a time
// (`DriveClock`), and steps the world only as far as every driver with a step under way has
// reported (`DriveReport`); between two reports the arm follows the reported joints linearly. A
// grasp, release or weld takes effect in the twin when the driver reports it done.

/// Perform `primitive` from simulated time `start_s`, the arm starting at `from` (the twin's
/// joints); a move goes to `goal`.
struct DriveStep {
  std::uint64_t id = 0;
  std::string robot;
  Primitive primitive;
  double start_s = 0;
  Eigen::VectorXd from;
  Eigen::VectorXd goal;  ///< move_to only
};
/// The twin ended step `id` at `at_s` (a collision, a part taken by hand, the robot
/// unavailable): the arm stays at `joints`.
struct DriveStop {
  std::uint64_t id = 0;
  std::string robot;
  double at_s = 0;
  Eigen::VectorXd joints;
};
/// The drivers may run their controllers up to simulated time `until_s`.
struct DriveClock {
  double until_s = 0;
};
using ToDriver = std::variant<DriveStep, DriveStop, DriveClock>;
/// Where step `id` of `robot` is at simulated time `stamp_s`: running with the arm at `joints`,
/// done, or failed (with `reason`).
struct DriveReport {
  enum class Status { kRunning, kDone, kFailed };
  std::string robot;
  std::uint64_t id = 0;
  Status status = Status::kRunning;
  double stamp_s = 0;
  Eigen::VectorXd joints;
  std::string reason;
};

using SimulationProtocol = std::variant<ExecutePlan, Interrupt, Perform, Advance, ReadCell, Gate,
                                        RunUntil, SetWireframe, Drag, WireframeOf, Sync, Describe,
                                        SetAvailable, InjectFault, MoveByHand, DriveReport>;

/// Owns the Workcell and the plans' schedule: every ODE call happens on this actor's strand.
/// Runs any number of plans at once, each reported on its own when its steps have ended (the
/// steps that depend on a failed one are not started). Steps the world at a fixed step while
/// any robot is moving, as fast as possible, and answers each Perform when its primitive is
/// complete.
class SimulationActor : public actors::Actor<SimulationProtocol> {
 public:
  struct Options {
    double step_s = 0.001;
    int steps_per_turn = 200;  ///< world steps per handler before other messages get a turn
    std::uint64_t ik_seed = 1;
    /// Where to publish a snapshot of the world after every turn (none: no publishing).
    std::shared_ptr<PublishedWorld> publish_to;
    /// Pace simulated time to the runtime's clock (the wall clock on the thread-pool runtime)
    /// instead of running as fast as possible.
    bool realtime = false;
    /// Paced: simulated seconds per wall-clock second.
    double speed = 1.0;
    /// The scenario's workcell, for `Describe` (robots' tools and payloads, objects' specs).
    std::shared_ptr<const core::WorkcellModel> model;
    /// Robots whose primitives a driver performs, and where their drive messages go (the
    /// robot's proxy). Others move in the simulation.
    std::map<std::string, actors::Sink<ToDriver>> drivers;
    /// Set to 1 while the world waits for a driver's report, 0 otherwise: a runner on the
    /// thread pool, whose actors are idle then, knows that the work is not over.
    std::shared_ptr<std::atomic<int>> waiting_for_drivers;
    /// Where each plan's report goes, and each step's outcome as it comes (either may be
    /// unconnected).
    actors::Sink<ExecutionReport> reports;
    actors::Sink<StepDone> progress;
  };
  SimulationActor(std::shared_ptr<Workcell> world, Options options);
  void on(ExecutePlan p);
  void on(Interrupt i);
  void on(Perform p, actors::Promise<StepOutcome> done);
  void on(Advance);
  ReadCell::Reply on(ReadCell) const;
  void on(Gate g);
  void on(RunUntil r);
  void on(SetWireframe w);
  Drag::Reply on(Drag d);
  WireframeOf::Reply on(WireframeOf w) const;
  Sync::Reply on(Sync) const { return world_->time_s(); }
  Describe::Reply on(Describe);
  void on(SetAvailable a);
  void on(InjectFault f);
  void on(MoveByHand m);
  void on(DriveReport r);
  /// Simulated time, for whoever owns the actor (read it when the runtime is idle).
  [[nodiscard]] double time_s() const noexcept { return world_->time_s(); }

 private:
  /// Whom a step's outcome goes to: a `Perform`'s sender, or the schedule.
  struct Scheduled {
    std::uint64_t plan = 0;
    std::string step;
  };
  using Requester = std::variant<actors::Promise<StepOutcome>, Scheduled>;
  struct Active {
    std::string robot;
    Primitive primitive;
    std::optional<Motion> motion;
    double start_s;
    double end_s;
    Requester done;
    // A driver performs it (Options::drivers): its step id, its last two reports and the end
    // it reported.
    std::uint64_t drive = 0;
    std::deque<std::pair<double, Eigen::VectorXd>> reported;  // (time, joints), from the start
    std::optional<DriveReport> ended;
  };
  void resume();
  void publish();
  void continue_advancing();
  [[nodiscard]] bool may_advance() const noexcept { return gate_.open(); }
  void start(const std::string& robot, const Primitive& prim, Requester done);
  /// Why `robot` cannot start `prim` now (unavailable, its part taken by hand), if it cannot.
  std::optional<std::string> refusal(const std::string& robot, const Primitive& prim);
  /// The joint values a move ends at: the plan's, when they put the tool on the target; else
  /// a solution of the inverse kinematics from where the arm is; none if it has none.
  std::optional<Eigen::VectorXd> move_goal(const std::string& robot, const Primitive& prim);
  // One physics step's work for the primitives under way (on(Advance)).
  void follow_arms(double t);       ///< arms to their motions' or drivers' joint values
  void stop_collided(double t);     ///< a moving arm that touched something fails its move
  void finish_completed(double t);  ///< primitives whose time is up take effect
  /// Lets the drivers run up to `steps` physics steps ahead (DriveClock).
  void grant_drivers(int steps);
  void finish(Active& a, bool ok, std::string reason, std::optional<Composite> made = std::nullopt,
              std::string touched_robot = "");
  /// Gives `out` to whoever asked for the step: a Perform's reply, or an outcome the schedule
  /// takes in `settle`.
  void deliver(const std::string& robot, Requester& to, StepOutcome out);
  /// Acts on the steps' outcomes (the schedule's next steps start now, plans that ended are
  /// reported), until none is left. Called at the end of every handler that ends steps.
  void settle();
  void start_ready(std::uint64_t plan);
  void report(ExecutionReport r);
  void completed(const std::string& robot);
  /// The grasp, release or weld of `a` in the twin, as it completes; the reason if it failed.
  std::optional<std::string> take_effect(const std::string& robot, const Primitive& prim,
                                         std::optional<Composite>& made);
  /// `a` ends in the twin before its driver said so: tell the driver where the arm stays.
  void stop_driver(const Active& a);
  /// Every step a driver performs has been reported up to `t_s` (or has ended).
  [[nodiscard]] bool drivers_reached(double t_s) const;
  void wait_for_drivers(bool waiting);
  /// Unavailable for either reason (robot_out_, driver_gone_).
  [[nodiscard]] bool unavailable(const std::string& robot) const {
    return robot_out_.count(robot) > 0 || driver_gone_.count(robot) > 0;
  }
  [[nodiscard]] std::set<std::string> unavailable() const;

  std::shared_ptr<Workcell> world_;
  Options options_;
  std::mt19937_64 ik_rng_;
  std::vector<Active> active_;
  bool advancing_ = false;
  TimeGate gate_;  // why time stands still (time_gate.hpp)
  std::optional<std::pair<actors::Duration, double>>
      pace_origin_;  // (clock, sim time) when pacing began
  double horizon_ = std::numeric_limits<double>::infinity();
  std::map<std::string, core::ObjectSpec> composites_;  // described so far (describe())
  std::set<std::string> directed_;         // objects whose wireframe the operator has moved
  std::set<std::string> robot_out_;        // faults, the operator, the scenario
  std::set<std::string> driver_gone_;      // its driver is not there
  std::map<std::string, int> lose_after_;  // robot -> completed primitives before it is lost
  std::map<std::string, int> completed_;
  std::set<std::string> slips_;  // objects whose next grasp fails
  std::map<std::string, std::string>
      emptied_;  // robot -> why its next step fails (a part taken from it)
  Schedule schedule_;
  std::deque<StepDone> outcomes_;    // of scheduled steps, not acted on yet (settle)
  std::set<std::uint64_t> reading_;  // plans whose report takes a kReportUnread
  std::uint64_t drive_ids_ = 0;
  double granted_s_ = 0;  // the drivers may run up to here (DriveClock)
};

}  // namespace mrs::sim
