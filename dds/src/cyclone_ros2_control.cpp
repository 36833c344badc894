#include <dds/dds.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <map>
#include <utility>

#include "cyclone_util.hpp"
#include "mrs/dds/cyclone_link.hpp"
#include "std_msgs/msg/Float64MultiArray.h"
#include "trajectory_msgs/msg/JointTrajectory.h"

namespace mrs::dds {

using cyclone::Maker;
using cyclone::Qos;

struct CycloneRos2ControlPort::Impl {
  dds_entity_t trajectories = 0, states = 0;
  std::map<std::string, dds_entity_t> commands;  // by the topic's ROS 2 name
  std::string trajectory_topic, state_topic;
};

namespace {

/// "rt" and a ROS 2 name ("/robot_2/joint_states" -> "rt/robot_2/joint_states").
std::string dds_topic(const std::string& ros_name) {
  return "rt" + (ros_name.front() == '/' ? ros_name : "/" + ros_name);
}

builtin_interfaces_msg_dds__Duration_ to_duration(double s) {
  const auto t = cyclone::to_time(s);
  return {t.sec, t.nanosec};
}

}  // namespace

core::Result<std::unique_ptr<CycloneRos2ControlPort>> CycloneRos2ControlPort::make(
    CycloneDriverLink& link, const Ros2ControlOptions& options) {
  std::unique_ptr<CycloneRos2ControlPort> port(new CycloneRos2ControlPort);
  port->impl_ = std::make_unique<Impl>();
  auto& d = *port->impl_;
  Maker m;
  m.participant = link.participant();
  d.trajectory_topic = options.under_ns(options.controller) + "/joint_trajectory";
  d.state_topic = options.under_ns(options.joint_states);
  Qos out;  // ROS 2's default: reliable, volatile, the last 10
  out.reliable().keep_last(10);
  d.trajectories =
      m.check(dds_create_writer(m.participant,
                                m.topic_of(&trajectory_msgs_msg_dds__JointTrajectory__desc,
                                           dds_topic(d.trajectory_topic), out),
                                out.q, nullptr),
              "the joint trajectory writer");
  for (const auto& name : {options.gripper, options.torch}) {
    if (name.empty()) continue;
    const auto topic = options.under_ns(name);
    if (d.commands.count(topic) != 0) continue;
    d.commands[topic] =
        m.check(dds_create_writer(
                    m.participant,
                    m.topic_of(&std_msgs_msg_dds__Float64MultiArray__desc, dds_topic(topic), out),
                    out.q, nullptr),
                "the command writer of " + topic);
  }
  // The topic as the driver's own joint states have it (a participant's topic of one name has
  // one QoS); the reader best effort.
  Qos in;
  dds_qset_reliability(in.q, DDS_RELIABILITY_BEST_EFFORT, 0);
  in.keep_last(10);
  d.states = m.check(dds_create_reader(m.participant,
                                       m.topic_of(&sensor_msgs_msg_dds__JointState__desc,
                                                  dds_topic(d.state_topic), out),
                                       in.q, nullptr),
                     "the joint-state reader");
  if (m.failed) return core::Failure{*m.failed};
  std::vector<std::int32_t> writers = {d.trajectories};
  for (const auto& [topic, w] : d.commands) writers.push_back(w);
  link.add_to_node({d.states}, writers);
  return port;
}

CycloneRos2ControlPort::~CycloneRos2ControlPort() {
  if (!impl_) return;
  for (auto e : {impl_->trajectories, impl_->states}) {
    if (e > 0) dds_delete(e);
  }
  for (const auto& [topic, w] : impl_->commands) {
    if (w > 0) dds_delete(w);
  }
}

void CycloneRos2ControlPort::send(const JointTrajectory& trajectory) {
  std::vector<char*> names;
  for (const auto& n : trajectory.joint_names) names.push_back(cyclone::view(n));
  std::vector<std::vector<double>> positions, velocities;
  std::vector<double> empty;
  std::vector<trajectory_msgs_msg_dds__JointTrajectoryPoint_> points(trajectory.points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    positions.push_back(trajectory.points[i].positions);
    velocities.push_back(trajectory.points[i].velocities);
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].positions = cyclone::view(positions[i]);
    points[i].velocities = cyclone::view(velocities[i]);
    points[i].accelerations = cyclone::view(empty);
    points[i].effort = cyclone::view(empty);
    points[i].time_from_start = to_duration(trajectory.points[i].time_from_start_s);
  }
  std::string frame;
  trajectory_msgs_msg_dds__JointTrajectory_ msg{};
  msg.header.stamp = {0, 0};  // start when received
  msg.header.frame_id = cyclone::view(frame);
  msg.joint_names = cyclone::view(names);
  msg.points = {static_cast<std::uint32_t>(points.size()),
                static_cast<std::uint32_t>(points.size()), points.data(), false};
  if (const auto rc = dds_write(impl_->trajectories, &msg); rc < 0)
    spdlog::error("{}: the trajectory was not written: {}", impl_->trajectory_topic,
                  dds_strretcode(rc));
}

void CycloneRos2ControlPort::command(const std::string& topic, const std::vector<double>& values) {
  const auto w = impl_->commands.find(topic);
  if (w == impl_->commands.end()) return;
  std::vector<double> data = values;
  std_msgs_msg_dds__Float64MultiArray_ msg{};
  msg.layout.dim = {0, 0, nullptr, false};
  msg.layout.data_offset = 0;
  msg.data = cyclone::view(data);
  if (const auto rc = dds_write(w->second, &msg); rc < 0)
    spdlog::error("{}: the command was not written: {}", topic, dds_strretcode(rc));
}

void CycloneRos2ControlPort::take(const std::function<void(const std::vector<std::string>&,
                                                           const std::vector<double>&)>& handler) {
  std::array<void*, cyclone::kTakeBatch> samples{};
  std::array<dds_sample_info_t, cyclone::kTakeBatch> infos{};
  std::vector<std::string> names;
  std::vector<double> positions;
  for (;;) {
    const int n = dds_take(impl_->states, samples.data(), infos.data(), samples.size(),
                           static_cast<std::uint32_t>(samples.size()));
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      if (!infos[static_cast<std::size_t>(i)].valid_data) continue;
      const auto& s = *static_cast<const sensor_msgs_msg_dds__JointState_*>(
          samples[static_cast<std::size_t>(i)]);
      names.assign(s.name._buffer, s.name._buffer + s.name._length);
      positions.assign(s.position._buffer, s.position._buffer + s.position._length);
      handler(names, positions);
    }
    dds_return_loan(impl_->states, samples.data(), n);
    if (n < static_cast<int>(samples.size())) break;
  }
}

std::string CycloneRos2ControlPort::describe() const {
  std::string out = fmt::format("trajectories to {}, joint states from {}", impl_->trajectory_topic,
                                impl_->state_topic);
  for (const auto& [topic, w] : impl_->commands) out += ", commands to " + topic;
  return out;
}

}  // namespace mrs::dds
