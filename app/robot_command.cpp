#include "robot_command.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <iostream>

#include "mrs/dds/cyclone_link.hpp"
#include "mrs/dds/driver.hpp"

namespace mrs::app {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int /*sig*/) { g_stop.store(true); }

std::string robots_of(const config::Scenario& s) {
  std::string out;
  for (const auto& r : s.model.robots) out += (out.empty() ? "" : ", ") + r.id;
  return out;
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
  dds::CycloneOptions options;
  options.domain = a.domain;
  options.lease = std::chrono::milliseconds(a.lease_ms);
  auto link = dds::CycloneDriverLink::make(options, a.robot);
  if (!link) {
    std::cerr << "mrs robot: " << link.error().message << "\n";
    return kExitFailed;
  }
  dds::SimulatedController controller(model->second);
  const auto prefix = dds::joint_prefix(a.joint_prefix, a.robot);
  dds::RobotDriver driver(a.robot, dds::joint_names(*model->second, prefix), controller, **link,
                          a.rate_hz);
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
  bool seen = false;
  // The liveliness is asserted at least four times a lease, and the joint state published at
  // --rate of the wall clock at least (more while the session's clock runs a step).
  using Clock = std::chrono::steady_clock;
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / a.rate_hz));
  const auto spin = std::min(std::chrono::duration_cast<std::chrono::milliseconds>(period),
                             std::chrono::milliseconds(std::max(1, a.lease_ms / 4)));
  auto next_state = Clock::now() + period;
  while (!g_stop.load()) {
    (*link)->spin(std::max(spin, std::chrono::milliseconds(1)));
    if (Clock::now() >= next_state) {
      driver.republish_state();
      next_state = Clock::now() + period;
    }
    if ((*link)->session_seen() != seen) {
      seen = !seen;
      spdlog::info("{}: {}", a.robot, seen ? "a session is connected" : "the session left");
    }
  }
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
