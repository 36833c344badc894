// A fake ros2_control robot for the tests: a process written to the documented behaviour of
// ros2_control's joint_trajectory_controller and joint_state_broadcaster, over Cyclone DDS with
// ROS 2's wire names, and nothing of MRS's own code.
//
//   - takes trajectory_msgs/msg/JointTrajectory on rt/<ns>/<controller>/joint_trajectory;
//     a trajectory must name every joint (allow_partial_joints_goal false) and its points'
//     times must increase strictly, or it is rejected; a header stamp of zero starts it on
//     receipt, and a new one replaces the one under way (from where the arm is commanded now);
//   - interpolates from the commanded state at receipt through the points: cubic (Hermite) where
//     the points give velocities, linear where they give only positions; holds the last point;
//   - publishes sensor_msgs/msg/JointState on rt/<ns>/joint_states at --rate Hz (stamps of the
//     system clock), positions and velocities;
//   - takes std_msgs/msg/Float64MultiArray on rt/<ns>/gripper_controller/commands and
//     rt/<ns>/torch_controller/commands (forward_command_controller) and logs them.
//
// And it can be told to misbehave: --lag S (the arm follows the command S seconds late),
// --stall JOINT (that joint never moves). To make it go away, the test kills it.
//
// Every trajectory and command it takes is logged to --log FILE (one line each), for the tests.

#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sensor_msgs/msg/JointState.h"
#include "std_msgs/msg/Float64MultiArray.h"
#include "trajectory_msgs/msg/JointTrajectory.h"

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int /*sig*/) { g_stop.store(true); }

struct Args {
  std::uint32_t domain = 0;
  std::string ns = "/robot";
  std::string controller = "joint_trajectory_controller";
  std::vector<std::string> joints;
  std::vector<double> initial;
  double rate_hz = 100;
  double lag_s = 0;
  std::string stall;
  std::string log;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

bool parse(int argc, char** argv, Args& a) {
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--domain")
      a.domain = static_cast<std::uint32_t>(std::stoul(v));
    else if (k == "--namespace")
      a.ns = v;
    else if (k == "--controller")
      a.controller = v;
    else if (k == "--joints")
      a.joints = split(v);
    else if (k == "--initial")
      for (const auto& x : split(v)) a.initial.push_back(std::stod(x));
    else if (k == "--rate")
      a.rate_hz = std::stod(v);
    else if (k == "--lag")
      a.lag_s = std::stod(v);
    else if (k == "--stall")
      a.stall = v;
    else if (k == "--log")
      a.log = v;
    else
      return false;
  }
  if (a.joints.empty()) {
    std::cerr << "mrs_fake_ros2_control: --joints names no joint\n";
    return false;
  }
  if (a.initial.size() != a.joints.size()) {
    std::cerr << "mrs_fake_ros2_control: --initial gives " << a.initial.size() << " values for "
              << a.joints.size() << " joints\n";
    return false;
  }
  if (a.ns.empty() || a.ns.front() != '/') {
    std::cerr << "mrs_fake_ros2_control: --namespace '" << a.ns << "' must start with /\n";
    return false;
  }
  return true;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// One trajectory under way: from the commanded state at receipt through its points.
struct Segments {
  double received = 0;
  std::vector<double> times;                  // 0 (the receipt), then each point's
  std::vector<std::vector<double>> pos, vel;  // per knot
  bool cubic = false;

  /// The commanded positions and velocities at `t` (the clock's seconds).
  void at(double t, std::vector<double>& p, std::vector<double>& v) const {
    const double s = t - received;
    const std::size_t n = p.size();
    if (s >= times.back()) {
      p = pos.back();
      v.assign(n, 0.0);
      return;
    }
    std::size_t k = 0;
    while (k + 1 < times.size() && times[k + 1] <= s) ++k;
    const double h = times[k + 1] - times[k];
    const double u = h > 0 ? (s - times[k]) / h : 1.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double p0 = pos[k][j], p1 = pos[k + 1][j];
      if (!cubic) {
        p[j] = p0 + u * (p1 - p0);
        v[j] = h > 0 ? (p1 - p0) / h : 0.0;
        continue;
      }
      const double m0 = vel[k][j] * h, m1 = vel[k + 1][j] * h;
      const double u2 = u * u, u3 = u2 * u;
      p[j] = (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 +
             (u3 - u2) * m1;
      v[j] = h > 0 ? ((6 * u2 - 6 * u) * p0 + (3 * u2 - 4 * u + 1) * m0 + (-6 * u2 + 6 * u) * p1 +
                      (3 * u2 - 2 * u) * m1) /
                         h
                   : 0.0;
    }
  }
};

double seconds(const builtin_interfaces_msg_dds__Duration_& d) {
  return static_cast<double>(d.sec) + static_cast<double>(d.nanosec) * 1e-9;
}

/// The trajectory as the controller takes it, or why it is rejected.
std::string accept(const trajectory_msgs_msg_dds__JointTrajectory_& m, const Args& a,
                   const std::vector<double>& p, const std::vector<double>& v, double t,
                   Segments& out) {
  const std::size_t n = a.joints.size();
  if (m.joint_names._length != n) return "it does not name every joint";
  std::vector<std::size_t> order(n);
  for (std::size_t j = 0; j < n; ++j) {
    std::size_t i = 0;
    while (i < n && a.joints[j] != m.joint_names._buffer[i]) ++i;
    if (i == n) return "it does not name joint " + a.joints[j];
    order[j] = i;
  }
  if (m.points._length == 0) return "it has no points";
  Segments s;
  s.received = t;
  s.times.push_back(0);
  s.pos.push_back(p);
  s.vel.push_back(v);
  s.cubic = true;
  for (std::uint32_t k = 0; k < m.points._length; ++k) {
    const auto& pt = m.points._buffer[k];
    const double at = seconds(pt.time_from_start);
    if (at <= s.times.back()) return "its points' times do not increase strictly";
    if (pt.positions._length != n) return "a point's positions are not one per joint";
    const bool has_vel = pt.velocities._length == n;
    s.cubic = s.cubic && has_vel;
    std::vector<double> kp(n), kv(n, 0.0);
    for (std::size_t j = 0; j < n; ++j) {
      kp[j] = pt.positions._buffer[order[j]];
      if (has_vel) kv[j] = pt.velocities._buffer[order[j]];
    }
    s.times.push_back(at);
    s.pos.push_back(kp);
    s.vel.push_back(kv);
  }
  out = std::move(s);
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!parse(argc, argv, a)) {
    std::cerr << "usage: mrs_fake_ros2_control --domain D --namespace /NS --joints A,B,.. "
                 "--initial X,Y,.. [--controller NAME] [--rate HZ] [--lag S] [--stall JOINT] "
                 "[--log FILE]\n";
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::ofstream log;
  if (!a.log.empty()) log.open(a.log, std::ios::app);
  const auto say = [&](const std::string& line) {
    if (log) log << line << std::endl;  // flushed: the test may read it while this runs
  };
  const dds_entity_t participant = dds_create_participant(a.domain, nullptr, nullptr);
  if (participant < 0) return 1;
  dds_qos_t* qos = dds_create_qos();  // rclcpp's system default: reliable, volatile, last 10
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  const auto topic = [&](const dds_topic_descriptor_t* d, const std::string& name) {
    return dds_create_topic(participant, d, ("rt" + a.ns + "/" + name).c_str(), qos, nullptr);
  };
  const dds_entity_t trajectories = dds_create_reader(
      participant,
      topic(&trajectory_msgs_msg_dds__JointTrajectory__desc, a.controller + "/joint_trajectory"),
      qos, nullptr);
  const std::vector<std::string> command_names = {"gripper_controller/commands",
                                                  "torch_controller/commands"};
  std::vector<dds_entity_t> commands;
  for (const auto& c : command_names)
    commands.push_back(dds_create_reader(
        participant, topic(&std_msgs_msg_dds__Float64MultiArray__desc, c), qos, nullptr));
  const dds_entity_t states = dds_create_writer(
      participant, topic(&sensor_msgs_msg_dds__JointState__desc, "joint_states"), qos, nullptr);
  dds_delete_qos(qos);
  if (trajectories < 0 || states < 0) return 1;

  const std::size_t n = a.joints.size();
  std::vector<double> cmd_p = a.initial, cmd_v(n, 0.0), out_p = a.initial, out_v(n, 0.0);
  std::optional<Segments> current;
  std::deque<std::pair<double, std::vector<double>>> commanded;  // for --lag
  std::size_t stalled = n;
  for (std::size_t j = 0; j < n; ++j) {
    if (a.joints[j] == a.stall) stalled = j;
  }
  std::vector<char*> name_ptrs;
  for (auto& j : a.joints) name_ptrs.push_back(j.data());
  const auto period = std::chrono::duration<double>(1.0 / a.rate_hz);
  auto next = std::chrono::steady_clock::now();
  std::uint64_t received = 0;
  while (!g_stop.load()) {
    const double t = now_s();
    void* sample = nullptr;
    dds_sample_info_t info{};
    while (dds_take(trajectories, &sample, &info, 1, 1) > 0) {
      if (info.valid_data) {
        Segments s;
        const auto why = accept(*static_cast<trajectory_msgs_msg_dds__JointTrajectory_*>(sample), a,
                                cmd_p, cmd_v, t, s);
        ++received;
        if (why.empty()) {
          current = std::move(s);
          say("trajectory " + std::to_string(received) + " points " +
              std::to_string(current->times.size() - 1) + " duration " +
              std::to_string(current->times.back()));
        } else {
          say("rejected trajectory " + std::to_string(received) + ": " + why);
        }
      }
      dds_return_loan(trajectories, &sample, 1);
      sample = nullptr;
    }
    for (std::size_t c = 0; c < commands.size(); ++c) {
      while (dds_take(commands[c], &sample, &info, 1, 1) > 0) {
        if (info.valid_data) {
          const auto& m = *static_cast<std_msgs_msg_dds__Float64MultiArray_*>(sample);
          std::string values;
          for (std::uint32_t i = 0; i < m.data._length; ++i)
            values += (i ? "," : "") + std::to_string(m.data._buffer[i]);
          say("command " + command_names[c] + " " + values);
        }
        dds_return_loan(commands[c], &sample, 1);
        sample = nullptr;
      }
    }
    if (current) current->at(t, cmd_p, cmd_v);
    commanded.emplace_back(t, cmd_p);
    while (commanded.size() > 1 && commanded[1].first <= t - a.lag_s) commanded.pop_front();
    const auto& follow = commanded.front().second;  // the command of --lag seconds ago
    for (std::size_t j = 0; j < n; ++j) {
      const double p = j == stalled ? a.initial[j] : follow[j];
      out_v[j] = (p - out_p[j]) * a.rate_hz;
      out_p[j] = p;
    }
    const auto wall = std::chrono::system_clock::now().time_since_epoch();
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wall).count();
    sensor_msgs_msg_dds__JointState_ msg{};
    msg.header.stamp = {static_cast<std::int32_t>(ns / 1'000'000'000),
                        static_cast<std::uint32_t>(ns % 1'000'000'000)};
    char frame[] = "";
    msg.header.frame_id = frame;
    msg.name = {static_cast<std::uint32_t>(n), static_cast<std::uint32_t>(n), name_ptrs.data(),
                false};
    msg.position = {static_cast<std::uint32_t>(n), static_cast<std::uint32_t>(n), out_p.data(),
                    false};
    msg.velocity = {static_cast<std::uint32_t>(n), static_cast<std::uint32_t>(n), out_v.data(),
                    false};
    msg.effort = {0, 0, nullptr, false};
    dds_write(states, &msg);
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  dds_delete(participant);
  return 0;
}
