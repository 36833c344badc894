#pragma once

/// The transport over Eclipse Cyclone DDS (docs/dds.md): the session's link and a driver's
/// link, each with a DDS participant of its own on `domain`. The network configuration comes
/// from Cyclone's own `CYCLONEDDS_URI` (config/dds/loopback.xml keeps a test on this machine).
///
/// Topics, per robot R:
///   rt/clock               rosgraph_msgs/msg/Clock        session -> drivers  (ROS 2)
///   rt/R/joint_states      sensor_msgs/msg/JointState     driver -> anyone    (ROS 2)
///   mrs/R/command          mrs::msg::PrimitiveCommand     session -> driver   (MRS's own)
///   mrs/R/feedback         mrs::msg::PrimitiveFeedback    driver -> session   (MRS's own)
/// The driver's feedback writer asserts its liveliness by participant with a lease of `lease`;
/// a driver whose lease lapses (dead, hung or cut off) or that leaves is reported gone.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mrs/core/result.hpp"
#include "mrs/dds/link.hpp"
#include "mrs/dds/ros2_control.hpp"

namespace mrs::dds {

struct CycloneOptions {
  std::uint32_t domain = 0;
  std::chrono::milliseconds lease{500};
};

/// The session's side, for the drivers of `robots`; a move's trajectory names the joints of
/// `joint_names[robot]`.
[[nodiscard]] core::Result<std::shared_ptr<SessionLink>> make_session_link(
    const CycloneOptions& options, const std::vector<std::string>& robots,
    std::map<std::string, std::vector<std::string>> joint_names = {});

/// A driver's side: messages are taken on the caller's thread (`spin`), so the driver needs no
/// lock.
class CycloneDriverLink : public DriverLink {
 public:
  /// `present` false: the driver is not there for a session until `present(true)` (its
  /// feedback writer, by which a session knows its drivers, is not made before).
  [[nodiscard]] static core::Result<std::unique_ptr<CycloneDriverLink>> make(
      const CycloneOptions& options, const std::string& robot, bool present = true);
  ~CycloneDriverLink() override;
  CycloneDriverLink(const CycloneDriverLink&) = delete;
  CycloneDriverLink& operator=(const CycloneDriverLink&) = delete;

  void attach(Handlers handlers) override;
  void report(const sim::DriveReport& report) override;
  void joint_state(double stamp_s, const std::vector<std::string>& names,
                   const Eigen::VectorXd& positions) override;
  /// Publishes the robot's URDF on rt/<robot>/robot_description (std_msgs/msg/String;
  /// reliable, transient local, the last one kept, as ROS 2's robot_state_publisher offers it).
  void describe(const std::string& urdf);
  /// Asserts the driver's liveliness (unless `alive` is false: the driver lets its lease lapse,
  /// as when the robot's own controller is gone), then waits up to `timeout` for messages and
  /// hands each to its handler (and wakes for the readers of `add_to_node`).
  void spin(std::chrono::milliseconds timeout, bool alive = true);
  /// Whether the driver is there for a session: its feedback writer made (a session waiting for
  /// it goes on), or deleted (a session takes the robot for gone at once, and back when it is
  /// made again). A ros2_control robot's driver is there while the robot's joint states come.
  void present(bool there);
  /// Off: the driver writes no rt/<robot>/joint_states (the robot's own controller publishes
  /// them, as a ros2_control robot's joint_state_broadcaster does).
  void publish_joint_states(bool on);
  /// The DDS participant (a `dds_entity_t`), for more topics of the driver's node.
  [[nodiscard]] std::int32_t participant() const;
  /// Readers and writers made on `participant()` become the driver's node's (announced again);
  /// a sample for one of the readers ends `spin`'s wait.
  void add_to_node(const std::vector<std::int32_t>& readers,
                   const std::vector<std::int32_t>& writers);
  /// Whether the session's command writer has been seen.
  [[nodiscard]] bool session_seen() const;

 private:
  CycloneDriverLink() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A ros2_control robot's topics on a driver's participant, as its driver's node's (docs/ros2.md):
///   rt/<ns>/<controller>/joint_trajectory  trajectory_msgs/msg/JointTrajectory  driver -> robot
///   rt/<ns>/<joint_states>                 sensor_msgs/msg/JointState           robot -> driver
///   rt/<ns>/<gripper>, rt/<ns>/<torch>     std_msgs/msg/Float64MultiArray       driver -> robot
/// Writers reliable, volatile, the last 10 kept (ROS 2's default); the joint-state reader best
/// effort, so that it matches a broadcaster of either reliability.
class CycloneRos2ControlPort final : public Ros2ControlPort {
 public:
  [[nodiscard]] static core::Result<std::unique_ptr<CycloneRos2ControlPort>> make(
      CycloneDriverLink& link, const Ros2ControlOptions& options);
  ~CycloneRos2ControlPort() override;
  CycloneRos2ControlPort(const CycloneRos2ControlPort&) = delete;
  CycloneRos2ControlPort& operator=(const CycloneRos2ControlPort&) = delete;

  void send(const JointTrajectory& trajectory) override;
  void command(const std::string& topic, const std::vector<double>& values) override;
  /// Hands each joint state come since (names, positions), oldest first.
  void take(const std::function<void(const std::vector<std::string>&, const std::vector<double>&)>&
                handler);
  /// The topics' full ROS 2 names, for the log.
  [[nodiscard]] std::string describe() const;

 private:
  CycloneRos2ControlPort() = default;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mrs::dds
