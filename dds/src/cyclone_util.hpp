#pragma once

// Inside mrs_dds_cyclone: what its files share over Cyclone DDS's C API (QoS, entity making,
// the ROS 2 types' sequences and times, participants as ROS 2 makes them). Not installed, and
// included by no header: Cyclone stays out of every other file.

#include <dds/dds.h>
#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "mrs/core/result.hpp"
#include "rmw_dds_common/msg/ParticipantEntitiesInfo.h"
#include "sensor_msgs/msg/JointState.h"

namespace mrs::dds::cyclone {

constexpr std::size_t kTakeBatch = 32;

inline std::string topic(const std::string& prefix, const std::string& robot, const char* name) {
  return prefix + "/" + robot + "/" + name;
}

inline builtin_interfaces_msg_dds__Time_ to_time(double s) {
  double whole = std::floor(s);
  auto ns = static_cast<std::int64_t>(std::llround((s - whole) * 1e9));
  if (ns >= 1'000'000'000) {
    whole += 1;
    ns -= 1'000'000'000;
  }
  return {static_cast<std::int32_t>(whole), static_cast<std::uint32_t>(ns)};
}

inline double from_time(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<double>(t.sec) + static_cast<double>(t.nanosec) * 1e-9;
}

/// A sequence that points at `v` (dds_write copies it).
inline dds_sequence_double view(std::vector<double>& v) {
  return {static_cast<std::uint32_t>(v.size()), static_cast<std::uint32_t>(v.size()), v.data(),
          false};
}
inline dds_sequence_string view(std::vector<char*>& v) {
  return {static_cast<std::uint32_t>(v.size()), static_cast<std::uint32_t>(v.size()), v.data(),
          false};
}
inline char* view(const std::string& s) {
  return const_cast<char*>(s.c_str());
}  // NOLINT: read only

inline std::vector<double> values(const Eigen::VectorXd& q) {
  return {q.data(), q.data() + q.size()};
}
inline Eigen::VectorXd joints(const dds_sequence_double& s) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(s._length));
  for (std::uint32_t i = 0; i < s._length; ++i) q[static_cast<Eigen::Index>(i)] = s._buffer[i];
  return q;
}
inline std::string text(const char* s) { return s ? std::string(s) : std::string(); }

/// QoS, freed on scope exit.
struct Qos {
  Qos() : q(dds_create_qos()) {}
  ~Qos() { dds_delete_qos(q); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  Qos& reliable() {
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    return *this;
  }
  Qos& keep_all() {
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
    return *this;
  }
  Qos& keep_last(std::int32_t n) {
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, n);
    return *this;
  }
  Qos& transient_local() {
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    return *this;
  }
  Qos& lease(std::chrono::milliseconds l) {
    dds_qset_liveliness(q, DDS_LIVELINESS_MANUAL_BY_PARTICIPANT, DDS_MSECS(l.count()));
    return *this;
  }
  dds_qos_t* q;
};

inline core::Error dds_error(const std::string& what, dds_return_t rc) {
  return core::Error{fmt::format("DDS: {}: {}", what, dds_strretcode(rc))};
}

/// Entities made in order; the first failure is kept.
struct Maker {
  dds_entity_t participant = 0;
  std::optional<core::Error> failed;
  dds_entity_t check(dds_entity_t e, const std::string& what) {
    if (e < 0 && !failed) failed = dds_error(what, e);
    return e;
  }
  dds_entity_t topic_of(const dds_topic_descriptor_t* desc, const std::string& name,
                        const Qos& qos) {
    return check(dds_create_topic(participant, desc, name.c_str(), qos.q, nullptr),
                 "topic " + name);
  }
};

struct StateSample {
  StateSample(double stamp_s, const std::vector<std::string>& names, const Eigen::VectorXd& q) {
    for (const auto& n : names) name_ptrs.push_back(view(n));
    position = values(q);
    msg.header.stamp = to_time(stamp_s);
    msg.header.frame_id = view(frame);
    msg.name = view(name_ptrs);
    msg.position = view(position);
    msg.velocity = view(empty);
    msg.effort = view(empty);
  }
  sensor_msgs_msg_dds__JointState_ msg{};
  std::string frame;
  std::vector<char*> name_ptrs;
  std::vector<double> position, empty;
};

/// A DDS participant's GUID: which process an endpoint belongs to.
using Guid = std::array<std::uint8_t, 16>;

inline Guid participant_key(const dds_builtintopic_endpoint_t& e) {
  Guid g{};
  std::copy(std::begin(e.participant_key.v), std::end(e.participant_key.v), g.begin());
  return g;
}

/// The participants of the readers `writer` has matched.
inline std::set<Guid> matched_readers(dds_entity_t writer) {
  std::set<Guid> out;
  std::array<dds_instance_handle_t, 16> handles{};
  const dds_return_t n = dds_get_matched_subscriptions(writer, handles.data(), handles.size());
  for (dds_return_t i = 0; i < std::min<dds_return_t>(n, handles.size()); ++i) {
    dds_builtintopic_endpoint_t* e =
        dds_get_matched_subscription_data(writer, handles[static_cast<std::size_t>(i)]);
    if (e == nullptr) continue;
    out.insert(participant_key(*e));
    dds_builtintopic_free_endpoint(e);
  }
  return out;
}

/// A participant as ROS 2's middleware makes one: its user data names its security enclave
/// ("enclave=/;", the default one), which ROS 2's tools read.
inline dds_entity_t ros2_participant(std::uint32_t domain) {
  Qos qos;
  static constexpr char kEnclave[] = "enclave=/;";
  dds_qset_userdata(qos.q, kEnclave, sizeof kEnclave - 1);
  return dds_create_participant(domain, qos.q, nullptr);
}

/// An entity's gid as ROS 2 Humble's Gid holds it: its DDS GUID, then zeros.
inline rmw_dds_common_msg_dds__Gid_ gid_of(dds_entity_t e) {
  rmw_dds_common_msg_dds__Gid_ g{};
  dds_guid_t guid{};
  if (dds_get_guid(e, &guid) == DDS_RETCODE_OK)
    std::copy(std::begin(guid.v), std::end(guid.v), g.data);
  return g;
}

/// One ROS 2 node on a participant, announced on ros_discovery_info as ROS 2's middleware does
/// (rmw_dds_common/msg/ParticipantEntitiesInfo; reliable, transient local, the last one kept):
/// `ros2 node list` then lists the participant as that node, with its topics. Announced again
/// whenever its topics change.
struct NodeAnnouncement {
  dds_entity_t participant = 0, writer = 0;
  std::string name;  // in namespace "/"
  std::vector<dds_entity_t> readers, writers;

  /// Makes the writer of ros_discovery_info on `m`'s participant.
  void open(Maker& m, std::string node_name) {
    Qos qos;
    qos.reliable().keep_last(1).transient_local();
    participant = m.participant;
    name = std::move(node_name);
    writer =
        m.check(dds_create_writer(m.participant,
                                  m.topic_of(&rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc,
                                             "ros_discovery_info", qos),
                                  qos.q, nullptr),
                "the ros_discovery_info writer");
  }
  /// Announces the node with its readers and writers as they are now.
  [[nodiscard]] dds_return_t write() const {
    if (writer <= 0) return DDS_RETCODE_PRECONDITION_NOT_MET;
    std::vector<rmw_dds_common_msg_dds__Gid_> rg, wg;
    for (auto e : readers) rg.push_back(gid_of(e));
    for (auto e : writers) wg.push_back(gid_of(e));
    rmw_dds_common_msg_dds__NodeEntitiesInfo_ node{};
    std::snprintf(node.node_namespace, sizeof node.node_namespace, "%s", "/");
    std::snprintf(node.node_name, sizeof node.node_name, "%s", name.c_str());
    node.reader_gid_seq = {static_cast<std::uint32_t>(rg.size()),
                           static_cast<std::uint32_t>(rg.size()), rg.data(), false};
    node.writer_gid_seq = {static_cast<std::uint32_t>(wg.size()),
                           static_cast<std::uint32_t>(wg.size()), wg.data(), false};
    rmw_dds_common_msg_dds__ParticipantEntitiesInfo_ info{};
    info.gid = gid_of(participant);
    info.node_entities_info_seq = {1, 1, &node, false};
    return dds_write(writer, &info);
  }
};

}  // namespace mrs::dds::cyclone
