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

/// The ros2_control controller's options from the command line, for robot `r` (whose gripper
/// and torch topics are used only if it grasps or welds).
core::Result<dds::Ros2ControlOptions> ros2_control_options(const RobotArgs& a,
                                                           const core::RobotSpec& r) {
  auto o = dds::Ros2ControlOptions::parse(a.controller, a.robot);
  if (!o) return o;
  o->goal_tolerance = a.goal_tolerance;
  o->goal_time_s = a.goal_time_s;
  const auto topic = [&](const std::string& option, const std::string& name,
                         const char* capability) -> core::Result<std::string> {
    const auto& caps = r.capabilities;
    if (name == "none" || std::find(caps.begin(), caps.end(), capability) == caps.end())
      return std::string();
    if (!dds::Ros2ControlOptions::valid_name(name)) {
      return core::Failure{core::Error{fmt::format(
          "{} '{}' is not a ROS 2 topic name (tokens of letters, digits and '_', none starting "
          "with a digit, joined by '/'); 'none' sends no command",
          option, name)}};
    }
    return name;
  };
  auto gripper = topic("--gripper", a.gripper, "grasp");
  if (!gripper) return core::Failure{gripper.error()};
  auto torch = topic("--torch", a.torch, "weld");
  if (!torch) return core::Failure{torch.error()};
  o->gripper = *gripper;
  o->gripper_closed = a.gripper_closed;
  o->gripper_open = a.gripper_open;
  o->gripper_s = a.gripper_s;
  o->torch = *torch;
  return o;
}

/// What moves the arm: the simulated controller, or a ros2_control robot over `link`.
struct Arm {
  std::unique_ptr<dds::Controller> controller;
  std::unique_ptr<dds::CycloneRos2ControlPort> port;
  dds::Ros2ControlController* ros2 = nullptr;  // the controller, if it is ros2_control's
  std::string states_topic;                    // where the robot's joint states come from
  double asserted_at = -1;  // the robot's joint state the liveliness was last asserted for
  double started_at = seconds_now();
  bool present = false;  // the driver is there for a session (the robot's joint states come)
  bool quiet_said = false, none_said = false;
  std::uint64_t mismatch_said = 0;

  /// Takes the robot's joint states; whether one came since the last call (the driver is then
  /// alive: its lease runs from the robot's last joint state). Always, for the simulated. The
  /// driver is there for a session from the robot's first joint state on, and comes back after
  /// a lapse of its lease when they come again.
  bool take_states(const std::string& robot, std::chrono::milliseconds lease,
                   dds::CycloneDriverLink& link) {
    if (ros2 == nullptr) return true;
    port->take(
        [&](const auto& names, const auto& positions) { ros2->on_joint_state(names, positions); });
    const double at = ros2->last_state_at();
    const bool fresh = at > asserted_at;
    asserted_at = at;
    const double lease_s = static_cast<double>(lease.count()) / 1000;
    const double quiet = seconds_now() - (at >= 0 ? at : started_at);
    if (fresh && (!present || quiet_said)) {
      // There for a session; after a lapse, as a writer made again: DDS takes a writer whose
      // lease lapsed for gone until it writes, so the session would not see the robot back.
      if (present) link.present(false);
      link.present(true);
      present = true;
      quiet_said = false;
      spdlog::info("{}: the robot's joint states come on {}: the driver is there for a session",
                   robot, states_topic);
    } else if (!fresh && present && quiet > lease_s && !quiet_said) {
      quiet_said = true;
      spdlog::warn(
          "{}: no joint state from the robot on {} for {:.2f} s: the driver lets its "
          "lease lapse, and a session takes the robot for unavailable",
          robot, states_topic, quiet);
    }
    say_why_not_there(robot, quiet);
    return fresh;
  }
  /// Says once why no joint state makes the driver there: none came, or they name other joints.
  void say_why_not_there(const std::string& robot, double quiet) {
    if (ros2->ignored_count() > 0 && ros2->ignored_count() != mismatch_said && mismatch_said == 0) {
      mismatch_said = ros2->ignored_count();
      spdlog::warn(
          "{}: the joint states on {} name {}, not the arm's joints {}: they are "
          "ignored (the robot's joint names and --joint-prefix must agree)",
          robot, states_topic, fmt::join(ros2->ignored_names(), ", "),
          fmt::join(ros2->joint_names(), ", "));
    }
    if (!present && ros2->last_state_at() < 0 && ros2->ignored_count() == 0 && !none_said &&
        quiet > 2.0) {
      none_said = true;
      spdlog::warn(
          "{}: no joint state on {} yet: until one comes the driver is not there for a "
          "session (is the robot's joint_state_broadcaster publishing there, on this DDS "
          "domain?)",
          robot, states_topic);
    }
  }
  static double seconds_now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
};

core::Result<Arm> make_arm(const RobotArgs& a, const core::RobotSpec& spec,
                           std::shared_ptr<const sim::RobotModel> model,
                           const std::vector<std::string>& names, dds::CycloneDriverLink& link) {
  Arm arm;
  if (a.controller == "sim") {
    arm.controller = std::make_unique<dds::SimulatedController>(std::move(model));
    arm.present = true;
    return arm;
  }
  auto options = ros2_control_options(a, spec);
  if (!options) return core::Failure{options.error()};
  arm.states_topic = options->under_ns(options->joint_states);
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
    const bool alive = arm.take_states(a.robot, lease, link);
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
  const auto spec = std::find_if(scenario->model.robots.begin(), scenario->model.robots.end(),
                                 [&](const auto& r) { return r.id == a.robot; });
  if (a.controller != "sim") {
    if (auto o = ros2_control_options(a, *spec); !o) {
      std::cerr << "mrs robot: " << o.error().message << "\n";
      return kExitBadInput;
    }
  }
  dds::CycloneOptions options;
  options.domain = a.domain;
  options.lease = std::chrono::milliseconds(a.lease_ms);
  // A ros2_control robot's driver is there for a session once the robot's joint states come.
  auto link = dds::CycloneDriverLink::make(options, a.robot, a.controller == "sim");
  if (!link) {
    std::cerr << "mrs robot: " << link.error().message << "\n";
    return kExitFailed;
  }
  const auto prefix = dds::joint_prefix(a.joint_prefix, a.robot);
  const auto names = dds::joint_names(*model->second, prefix);
  auto arm = make_arm(a, *spec, model->second, names, **link);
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
