#pragma once

/// The transport between the session and the robots' drivers, apart from what carries it: DDS
/// between processes (cyclone_link.hpp), or memory on one runtime (memory_link.hpp), where the
/// deterministic runtime runs the proxies and the drivers as actors. The messages are the
/// simulation's drive protocol (sim/execution.hpp: DriveStep, DriveStop, DriveClock,
/// DriveReport). docs/dds.md names the topics.

#include <Eigen/Core>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "mrs/sim/execution.hpp"

namespace mrs::dds {

/// The session's side: one for all the remote robots.
class SessionLink {
 public:
  struct Handlers {
    /// A report of the robot's driver (called on any thread, one call at a time per robot).
    std::function<void(sim::DriveReport)> report;
    /// The driver is there and alive (true) or gone: dead, cut off, or stopped (false, why).
    std::function<void(bool alive, std::string why)> liveliness;
  };
  virtual ~SessionLink() = default;
  /// Where the reports and liveliness changes of `robot`'s driver go. Before the first send.
  virtual void attach(const std::string& robot, Handlers handlers) = 0;
  /// A step or a stop goes to its robot's driver; the clock goes to every driver.
  virtual void send(const sim::ToDriver& message) = 0;
  /// Waits until the drivers of `robots` are there and alive, for at most `timeout`; returns
  /// the robots whose drivers are still missing.
  [[nodiscard]] virtual std::vector<std::string> wait_for(const std::vector<std::string>& robots,
                                                          std::chrono::milliseconds timeout) = 0;
};

/// A driver's side: one per robot driver.
class DriverLink {
 public:
  struct Handlers {
    std::function<void(sim::DriveStep)> step;
    std::function<void(sim::DriveStop)> stop;
    std::function<void(sim::DriveClock)> clock;
    /// A new session begins (another than the last one's): its steps and clock start afresh.
    std::function<void()> session;
  };
  virtual ~DriverLink() = default;
  virtual void attach(Handlers handlers) = 0;
  /// Where a step is (MRS's own feedback topic).
  virtual void report(const sim::DriveReport& report) = 0;
  /// The arm's joints at `stamp_s` for whoever listens (ROS 2's `sensor_msgs/msg/JointState`).
  virtual void joint_state(double stamp_s, const std::vector<std::string>& names,
                           const Eigen::VectorXd& positions) = 0;
};

}  // namespace mrs::dds
