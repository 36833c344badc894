#pragma once

/// A robot driven through ros2_control (docs/ros2.md): each move becomes a
/// `trajectory_msgs/msg/JointTrajectory` for the robot's `joint_trajectory_controller`, and the
/// step is done when the robot's own joint states (its `joint_state_broadcaster`) show the
/// joints within the goal tolerance, or failed, naming the joints, when they are not by the
/// trajectory's end plus the goal-time margin. A grasp or release is a command to the gripper's
/// forward command controller (`std_msgs/msg/Float64MultiArray`), a weld switches the torch's on
/// for its duration.
///
/// Plain C++: what carries the messages is a `Ros2ControlPort` (over Cyclone DDS in `mrs robot`,
/// cyclone_link.hpp; a recording one in the tests), and the time is the caller's clock, so a
/// test runs it deterministically.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mrs/core/result.hpp"
#include "mrs/dds/driver.hpp"

namespace mrs::dds {

/// What a user configures for a cell's robot (`mrs robot --controller ros2_control:...`).
struct Ros2ControlOptions {
  /// The robot's namespace ("/robot_2"); its controller's topics are under it.
  std::string ns;
  /// The joint_trajectory_controller's name: it takes trajectories on
  /// `<ns>/<controller>/joint_trajectory`.
  std::string controller = "joint_trajectory_controller";
  /// Where the robot's joint states come from, under `ns` (joint_state_broadcaster).
  std::string joint_states = "joint_states";
  /// How near the goal every joint must come (rad or m), as the controller's
  /// `constraints.<joint>.goal`.
  double goal_tolerance = 0.01;
  /// How long after the trajectory's end the joints may take to get there (s), as the
  /// controller's `constraints.goal_time` (0 would never wait).
  double goal_time_s = 0.5;
  /// The time between the trajectory's points (s): the sampled cubic time scaling of the
  /// simulation's motion, positions and velocities, within the URDF's velocity limits.
  double point_period_s = 0.1;
  /// The gripper's forward command controller's commands topic under `ns` (empty: none),
  /// the values that close and open it, and how long it takes.
  std::string gripper = "gripper_controller/commands";
  std::vector<double> gripper_closed{1.0};
  std::vector<double> gripper_open{0.0};
  double gripper_s = 0.5;
  /// The torch's commands topic under `ns` (empty: none): on while a weld lasts.
  std::string torch = "torch_controller/commands";
  std::vector<double> torch_on{1.0};
  std::vector<double> torch_off{0.0};

  /// A topic's full ROS 2 name under `ns` ("" stays "").
  [[nodiscard]] std::string under_ns(const std::string& name) const;
  /// Whether `name` is a ROS 2 name (tokens of letters, digits and '_', none starting with a
  /// digit, joined by '/'; absolute with a leading '/').
  [[nodiscard]] static bool valid_name(const std::string& name);
  /// `ros2_control[:NAMESPACE/CONTROLLER]` of `--controller` for `robot`: the namespace is
  /// "/<robot>" and the controller "joint_trajectory_controller" unless given;
  /// `ros2_control:CONTROLLER` is that controller in the root namespace ("/").
  [[nodiscard]] static core::Result<Ros2ControlOptions> parse(const std::string& spec,
                                                              const std::string& robot);
};

/// One point of a joint trajectory (trajectory_msgs/msg/JointTrajectoryPoint).
struct TrajectoryPoint {
  std::vector<double> positions, velocities;
  double time_from_start_s = 0;
};
/// A joint trajectory (trajectory_msgs/msg/JointTrajectory): header stamp zero, that is, "start
/// when received".
struct JointTrajectory {
  std::vector<std::string> joint_names;
  std::vector<TrajectoryPoint> points;
};

/// What carries the controller's messages.
class Ros2ControlPort {
 public:
  virtual ~Ros2ControlPort() = default;
  /// To `<ns>/<controller>/joint_trajectory`.
  virtual void send(const JointTrajectory& trajectory) = 0;
  /// A `std_msgs/msg/Float64MultiArray` to `topic` (a full name: the gripper's, the torch's).
  virtual void command(const std::string& topic, const std::vector<double>& values) = 0;
};

class Ros2ControlController final : public Controller {
 public:
  /// `joint_names`: the robot's joints as its controller names them (the URDF's, after the
  /// driver's --joint-prefix), in the model's order. `now` is the clock (seconds) the joint
  /// states' arrival is measured on.
  Ros2ControlController(std::shared_ptr<const sim::RobotModel> model,
                        std::vector<std::string> joint_names, Ros2ControlOptions options,
                        Ros2ControlPort& port, std::function<double()> now);

  core::Result<double> begin(const sim::DriveStep& step) override;
  [[nodiscard]] Eigen::VectorXd joints_at(double t_s) const override;
  [[nodiscard]] double known_s() const override;
  [[nodiscard]] std::optional<Ending> ending() const override;
  void stop(const Eigen::VectorXd& joints) override;

  /// A joint state of the robot (sensor_msgs/msg/JointState's names and positions), as it
  /// arrives; a state that lacks one of the arm's joints is ignored.
  void on_joint_state(const std::vector<std::string>& names, const std::vector<double>& positions);
  /// When the robot's last joint state came (the clock's seconds; negative: none yet). The
  /// driver asserts its liveliness only as the robot's joint states come, so a robot whose
  /// controller is gone makes its driver's lease lapse.
  [[nodiscard]] double last_state_at() const noexcept { return measured_at_; }
  /// The joint names of the last state ignored for lacking one of the arm's joints, and how
  /// many were (a robot whose joints are named otherwise: another --joint-prefix).
  [[nodiscard]] const std::vector<std::string>& ignored_names() const noexcept { return ignored_; }
  [[nodiscard]] std::uint64_t ignored_count() const noexcept { return ignored_count_; }
  [[nodiscard]] const std::vector<std::string>& joint_names() const noexcept { return names_; }
  /// The arm as the robot last reported it (empty before its first joint state).
  [[nodiscard]] const Eigen::VectorXd& measured() const noexcept { return measured_; }
  [[nodiscard]] const Ros2ControlOptions& options() const noexcept { return options_; }
  /// The trajectory a move from `from` to `goal` is sent as.
  [[nodiscard]] JointTrajectory trajectory(const Eigen::VectorXd& from,
                                           const Eigen::VectorXd& goal) const;

 private:
  /// Whether the step has ended by the state just taken (at `t_s` into it).
  void check_end(double t_s);
  [[nodiscard]] std::string off_goal() const;

  std::shared_ptr<const sim::RobotModel> model_;
  std::vector<std::string> names_;
  Ros2ControlOptions options_;
  Ros2ControlPort& port_;
  std::function<double()> now_;
  Eigen::VectorXd measured_;
  double measured_at_ = -1;
  std::vector<std::string> ignored_;
  std::uint64_t ignored_count_ = 0;  // when the last joint state came (the clock's seconds)
  struct Step {
    sim::DriveStep step;
    double began_at = 0;   // the clock's seconds
    double planned_s = 0;  // the trajectory's (or the primitive's) duration
    std::vector<std::pair<double, Eigen::VectorXd>> states;  // seconds into the step, arm
    std::optional<Ending> end;
  };
  std::optional<Step> step_;
};

}  // namespace mrs::dds
