#pragma once

/// One robot's driver: performs the primitives the session sends it on the session's clock,
/// reports where each step is, and publishes the arm's joint states. The controller that moves
/// the arm is one interface (`Controller`): `SimulatedController` moves the joints within the
/// URDF's velocity limits as the in-process simulation does; a real robot's controller would be
/// called in its place.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mrs/core/result.hpp"
#include "mrs/dds/link.hpp"
#include "mrs/sim/execution.hpp"
#include "mrs/sim/robot_model.hpp"

namespace mrs::dds {

/// What moves the arm: the simulated controller, or a real robot's (ros2_control.hpp).
class Controller {
 public:
  /// How a step ends, in seconds into it: done, or failed (why).
  struct Ending {
    double at_s = 0;
    bool failed = false;
    std::string reason;
  };
  virtual ~Controller() = default;
  /// Begins `step`, the arm at `step.from`: how long it is planned to take (seconds), or why it
  /// cannot be performed.
  virtual core::Result<double> begin(const sim::DriveStep& step) = 0;
  /// The arm's joints `t_s` seconds into the step begun last.
  [[nodiscard]] virtual Eigen::VectorXd joints_at(double t_s) const = 0;
  /// How far into the step the controller can tell where the arm is: without bound for one
  /// that computes the motion; for a real robot, as far as its joint states have come.
  [[nodiscard]] virtual double known_s() const;
  /// When the step ends, once that is known (a real robot's step ends when its joints reach
  /// the goal, or fails when they have not by a deadline).
  [[nodiscard]] virtual std::optional<Ending> ending() const = 0;
  /// The session ended the step: the arm stays at `joints`.
  virtual void stop(const Eigen::VectorXd& joints) = 0;
};

/// Whether `model` can begin `step`: the arm's joints as many as the model's, a move's goal
/// within the joints' limits.
[[nodiscard]] core::Status check_step(const sim::RobotModel& model, const sim::DriveStep& step);

/// Moves the joints as the in-process simulation does (sim::Motion: straight in joint space,
/// cubic time scaling, the slowest joint at its URDF velocity limit). A grasp or release takes
/// no time; a hold or weld takes its duration.
class SimulatedController final : public Controller {
 public:
  explicit SimulatedController(std::shared_ptr<const sim::RobotModel> model);
  core::Result<double> begin(const sim::DriveStep& step) override;
  [[nodiscard]] Eigen::VectorXd joints_at(double t_s) const override;
  [[nodiscard]] std::optional<Ending> ending() const override;
  void stop(const Eigen::VectorXd& joints) override;

 private:
  std::shared_ptr<const sim::RobotModel> model_;
  double duration_s_ = 0;              // of the step begun last
  Eigen::VectorXd at_;                 // where the arm is between motions
  std::optional<sim::Motion> motion_;  // the move under way
};

/// Runs steps on the clock it is given: a step runs up to the latest clock and no further, and
/// is reported at `rate_hz` of simulated time, at the clock's time, and when it ends. Plain
/// C++, driven by whoever receives the messages (the `mrs robot` process, or an actor).
class RobotDriver {
 public:
  RobotDriver(std::string robot, std::vector<std::string> joint_names, Controller& controller,
              DriverLink& link, double rate_hz = 100);
  void on(const sim::DriveStep& step);
  void on(const sim::DriveStop& stop);
  void on(const sim::DriveClock& clock);
  /// Reports what the controller has learnt since (a real robot's joint states).
  void poll() { report_until_clock(); }
  /// A new session: the last one's step, clock and step numbers are forgotten.
  void reset();
  /// The arm as it stands before the first step (the scenario's home): published from now on
  /// (stamped 0, the start of a session's clock), so that a listener sees the robot at once.
  void start_at(const Eigen::VectorXd& joints);
  /// Publishes the arm's joint state as it was last reported (stamped with that report's time),
  /// for listeners that want it at a fixed rate of the wall clock whether or not the session's
  /// clock runs; nothing before `start_at` or the first step (the arm is not known before).
  void republish_state();
  [[nodiscard]] double clock_s() const noexcept { return clock_s_; }
  [[nodiscard]] std::uint64_t steps_done() const noexcept { return steps_done_; }

 private:
  /// Reports the step under way up to the clock granted (and its end, if it ends by then).
  void report_until_clock();
  void report(sim::DriveReport::Status status, double stamp_s, const Eigen::VectorXd& q,
              std::string reason = "");

  struct Current {
    sim::DriveStep step;
    double reported_s = 0;  // the last report's time
  };
  std::string robot_;
  std::vector<std::string> names_;
  Controller& controller_;
  DriverLink& link_;
  double period_s_;
  double clock_s_ = 0;
  std::optional<Current> current_;
  std::uint64_t last_id_ = 0;  // the step begun last (a stop names it)
  std::uint64_t steps_done_ = 0;
  double state_s_ = 0;  // the last joint state published: when, and the arm
  Eigen::VectorXd state_;
};

}  // namespace mrs::dds

#include "mrs/actors/actor.hpp"

namespace mrs::dds {

/// A driver as an actor on a runtime, over any `DriverLink` (the in-memory one in tests).
using DriverProtocol = std::variant<sim::DriveStep, sim::DriveStop, sim::DriveClock>;
class DriverActor : public actors::Actor<DriverProtocol> {
 public:
  DriverActor(std::string robot, std::shared_ptr<const sim::RobotModel> model,
              std::shared_ptr<DriverLink> link, double rate_hz = 100);
  void on_start() override;
  void on(sim::DriveStep s) { driver_.on(s); }
  void on(sim::DriveStop s) { driver_.on(s); }
  void on(sim::DriveClock c) { driver_.on(c); }

 private:
  std::shared_ptr<DriverLink> link_;
  SimulatedController controller_;
  RobotDriver driver_;
};

/// The joint names of `model`'s chain, in order, each after `prefix` (empty: the URDF's names).
[[nodiscard]] std::vector<std::string> joint_names(const sim::RobotModel& model,
                                                   const std::string& prefix = "");

/// The prefix `--joint-prefix PATTERN` gives `robot`'s joints: the pattern with each "{robot}"
/// replaced by the robot's id ("{robot}_" -> "robot_1_"; "left_" stays "left_").
[[nodiscard]] std::string joint_prefix(const std::string& pattern, const std::string& robot);

}  // namespace mrs::dds
