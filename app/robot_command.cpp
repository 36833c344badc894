#include "robot_command.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <iostream>

#include "mrs/dds/cyclone_link.hpp"
#include "mrs/dds/driver.hpp"
#include "mrs/dds/ros2_control.hpp"

namespace mrs::app {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int /*sig*/) { g_stop.store(true); }

std::string robots_of(const config::Scenario& s) {
  std::string out;
  for (const auto& r : s.model.robots) out += (out.empty() ? "" : ", ") + r.id;
  return out;
}

/// The ros2_control controller's options from the command line.
core::Result<dds::Ros2ControlOptions> ros2_control_options(const RobotArgs& a) {
  auto o = dds::Ros2ControlOptions::parse(a.controller, a.robot);
  if (!o) return o;
  o->goal_tolerance = a.goal_tolerance;
  o->goal_time_s = a.goal_time_s;
  o->gripper = a.gripper == "none" ? "" : a.gripper;
  o->gripper_closed = a.gripper_closed;
  o->gripper_open = a.gripper_open;
  o->gripper_s = a.gripper_s;
  o->torch = a.torch == "none" ? "" : a.torch;
  return o;
}

/// What moves the arm: the simulated controller, or a ros2_control robot over `link`.
struct Arm {
  std::unique_ptr<dds::Controller> controller;
  std::unique_ptr<dds::CycloneRos2ControlPort> port;
  dds::Ros2ControlController* ros2 = nullptr;  // the controller, if it is ros2_control's
  double asserted_at = -1;  // the robot's joint state the liveliness was last asserted for
  bool robot_heard = false;

  /// Takes the robot's joint states; whether one came since the last call (the driver is
  /// then alive: its lease runs from the robot's last joint state). Always, for the simulated.
  bool take_states(const std::string& robot, std::chrono::milliseconds lease) {
    if (ros2 == nullptr) return true;
    port->take(
        [&](const auto& names, const auto& positions) { ros2->on_joint_state(names, positions); });
    const double at = ros2->last_state_at();
    const bool fresh = at > asserted_at;
    const double quiet = seconds_now() - at;
    if (fresh != robot_heard && (fresh || quiet * 1000 > static_cast<double>(lease.count()))) {
      robot_heard = fresh;
      if (fresh) {
        spdlog::info("{}: the robot's joint states come ({})", robot, port->describe());
      } else {
        spdlog::warn(
            "{}: no joint state from the robot for {:.2f} s: the driver lets its lease "
            "lapse, and the session takes the robot for unavailable",
            robot, quiet);
      }
    }
    asserted_at = at;
    return fresh;
  }
  static double seconds_now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};

core::Result<Arm> make_arm(const RobotArgs& a, std::shared_ptr<const sim::RobotModel> model,
                           const std::vector<std::string>& names, dds::CycloneDriverLink& link) {
  Arm arm;
  if (a.controller == "sim") {
    arm.controller = std::make_unique<dds::SimulatedController>(std::move(model));
    return arm;
  }
  auto options = ros2_control_options(a);
  if (!options) return core::Failure{options.error()};
  auto port = dds::CycloneRos2ControlPort::make(link, *options);
  if (!port) return core::Failure{port.error()};
  arm.port = std::move(*port);
  auto ros2 = std::make_unique<dds::Ros2ControlController>(std::move(model), names, *options,
                                                           *arm.port, &Arm::seconds_now);
  arm.ros2 = ros2.get();
  arm.controller = std::move(ros2);
  link.publish_joint_states(false);  // the robot's joint_state_broadcaster does
  spdlog::info("{}: driven through ros2_control: {}", a.robot, arm.port->describe());
  return arm;
}

/// Runs the driver until a signal: the liveliness asserted at least four times a lease (for a
/// ros2_control robot, as its joint states come), the joint state published at --rate of the
/// wall clock at least (more while the session's clock runs a step).
void drive(const RobotArgs& a, dds::CycloneDriverLink& link, dds::RobotDriver& driver, Arm& arm) {
  using Clock = std::chrono::steady_clock;
  const auto lease = std::chrono::milliseconds(a.lease_ms);
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / a.rate_hz));
  const auto spin = std::min(std::chrono::duration_cast<std::chrono::milliseconds>(period),
                             std::chrono::milliseconds(std::max(1, a.lease_ms / 4)));
  auto next_state = Clock::now() + period;
  bool seen = false;
  while (!g_stop.load()) {
    const bool alive = arm.take_states(a.robot, lease);
    driver.poll();
    link.spin(std::max(spin, std::chrono::milliseconds(1)), alive);
    if (Clock::now() >= next_state) {
      driver.republish_state();
      next_state = Clock::now() + period;
    }
    if (link.session_seen() != seen) {
      seen = !seen;
      spdlog::info("{}: {}", a.robot, seen ? "a session is connected" : "the session left");
    }
  }
}

}  // namespace

int robot_driver(const RobotArgs& a) {
  const std::string path = a.scenario.empty() ? default_scenario() : a.scenario;
  auto scenario = config::load_scenario(path);
  if (!scenario) {
    std::cerr << scenario.error().to_string();
    return kExitBadInput;
  }
  const auto model = scenario->robot_models.find(a.robot);
  if (model == scenario->robot_models.end()) {
    std::cerr << fmt::format("mrs robot: {} has no robot '{}'; its robots are: {}\n", path, a.robot,
                             robots_of(*scenario));
    return kExitBadInput;
  }
  if (a.controller != "sim") {
    if (auto o = ros2_control_options(a); !o) {
      std::cerr << "mrs robot: " << o.error().message << "\n";
      return kExitBadInput;
    }
  }
  dds::CycloneOptions options;
  options.domain = a.domain;
  options.lease = std::chrono::milliseconds(a.lease_ms);
  auto link = dds::CycloneDriverLink::make(options, a.robot);
  if (!link) {
    std::cerr << "mrs robot: " << link.error().message << "\n";
    return kExitFailed;
  }
  const auto prefix = dds::joint_prefix(a.joint_prefix, a.robot);
  const auto names = dds::joint_names(*model->second, prefix);
  auto arm = make_arm(a, model->second, names, **link);
  if (!arm) {
    std::cerr << "mrs robot: " << arm.error().message << "\n";
    return kExitFailed;
  }
  dds::RobotDriver driver(a.robot, names, *arm->controller, **link, a.rate_hz);
  if (const auto home = scenario->home.find(a.robot); home != scenario->home.end())
    driver.start_at(home->second);
  (*link)->describe(sim::urdf_with_joint_prefix(model->second->urdf_xml(), prefix));
  (*link)->attach(dds::DriverLink::Handlers{
      [&](sim::DriveStep s) {
        spdlog::debug("{}: step {} ({}) from t={:.3f} s", a.robot, s.id,
                      to_string(s.primitive.kind), s.start_s);
        driver.on(s);
      },
      [&](sim::DriveStop s) {
        spdlog::info("{}: step {} stopped by the session at t={:.3f} s", a.robot, s.id, s.at_s);
        driver.on(s);
      },
      [&](sim::DriveClock c) { driver.on(c); },
      [&] {
        spdlog::info("{}: a new session; {} step(s) done so far", a.robot, driver.steps_done());
        driver.reset();
      }});
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  spdlog::info("{}'s driver ({} joints) on DDS domain {}, lease {} ms: waiting for a session",
               a.robot, model->second->dof(), a.domain, a.lease_ms);
  drive(a, **link, driver, *arm);
  spdlog::info("{}'s driver stops after {} step(s)", a.robot, driver.steps_done());
  return kExitOk;
}

std::string connect_drivers(const RobotsArgs& a, const config::Scenario& s,
                            session::RunOptions& o) {
  if (a.mode == "sim") return "";
  std::vector<std::string> remote;
  for (const auto& r : a.remote) {
    if (std::find(remote.begin(), remote.end(), r) == remote.end()) remote.push_back(r);
  }
  if (a.all_remote) {
    for (const auto& r : s.model.robots) remote.push_back(r.id);
  }
  std::map<std::string, std::vector<std::string>> names;
  for (const auto& r : remote) {
    const auto m = s.robot_models.find(r);
    if (m == s.robot_models.end()) {
      return fmt::format("--robots names '{}', which {} has not; its robots are: {}", r, s.file,
                         robots_of(s));
    }
    names[r] = dds::joint_names(*m->second, dds::joint_prefix(a.joint_prefix, r));
  }
  dds::CycloneOptions options;
  options.domain = a.domain;
  options.lease = std::chrono::milliseconds(a.lease_ms);
  auto link = dds::make_session_link(options, remote, std::move(names));
  if (!link) return link.error().message;
  o.drivers = std::move(*link);
  o.remote_robots = {remote.begin(), remote.end()};
  o.driver_wait = std::chrono::milliseconds(static_cast<long>(a.driver_wait_s * 1000));
  spdlog::info("robots {} are driven over DDS domain {}", fmt::join(remote, ", "), a.domain);
  return "";
}

}  // namespace mrs::app
