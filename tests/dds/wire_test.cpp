// The DDS message types MRS speaks are ROS 2's on the wire (issue "robots across machines"):
// a sensor_msgs/JointState sample serializes, through Cyclone DDS's serializer for the type
// idlc generated from dds/idl, to the bytes ROS 2's definition gives, written out here by hand
// from that definition (XCDR1, little endian), and the type has ROS 2's wire name.

#include <gtest/gtest.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "rmw_dds_common/msg/ParticipantEntitiesInfo.h"
#include "sensor_msgs/msg/JointState.h"
#include "support/cdr_reader.hpp"
#include "trajectory_msgs/msg/JointTrajectory.h"

namespace {

/// CDR_LE encapsulation (the RTPS serialized payload header), then the type's XCDR1 stream.
std::vector<std::uint8_t> serialize(const void* sample, const dds_topic_descriptor_t& desc) {
  dds_ostreamLE_t os;
  dds_ostreamLE_init(&os, 0, 1);  // XCDR version 1
  dds_stream_writeLE(&os, static_cast<const char*>(sample), desc.m_ops);
  // Sized once and copied into: growing a 4-byte vector trips GCC 12's -Warray-bounds at -O3.
  std::vector<std::uint8_t> out(4 + os.x.m_index, 0);
  out[1] = 0x01;
  if (os.x.m_index > 0) std::memcpy(out.data() + 4, os.x.m_buffer, os.x.m_index);
  dds_ostreamLE_fini(&os);
  return out;
}

TEST(DdsWireTest, AJointStateIsTheBytesRos2DefinesAndHasItsWireName) {
  char frame[] = "base";
  char j1[] = "j1";
  char j2[] = "joint_2";
  char* names[] = {j1, j2};
  double position[] = {1.0, -2.5};
  sensor_msgs_msg_dds__JointState_ m{};
  m.header.stamp.sec = 1;
  m.header.stamp.nanosec = 2;
  m.header.frame_id = frame;
  m.name = {2, 2, names, false};
  m.position = {2, 2, position, false};
  // velocity and effort: empty
  const std::vector<std::uint8_t> expected = {
      0x00, 0x01, 0x00, 0x00,                         // CDR_LE encapsulation, options 0
      0x01, 0x00, 0x00, 0x00,                         // header.stamp.sec (int32) 1
      0x02, 0x00, 0x00, 0x00,                         // header.stamp.nanosec (uint32) 2
      0x05, 0x00, 0x00, 0x00, 'b', 'a', 's', 'e', 0,  // header.frame_id: length with the NUL
      0x00, 0x00, 0x00,                               // padding to 4
      0x02, 0x00, 0x00, 0x00,                         // name: 2 strings
      0x03, 0x00, 0x00, 0x00, 'j', '1', 0, 0x00,      // "j1", padding to 4
      0x08, 0x00, 0x00, 0x00, 'j', 'o', 'i', 'n', 't', '_', '2', 0,  // "joint_2"
      0x02, 0x00, 0x00, 0x00,                                        // position: 2 doubles
      // (already at offset 48 of the stream, a multiple of 8: no padding)
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f,  // 1.0
      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x04, 0xc0,  // -2.5
      0x00, 0x00, 0x00, 0x00,                          // velocity: empty
      0x00, 0x00, 0x00, 0x00,                          // effort: empty
  };
  EXPECT_EQ(serialize(&m, sensor_msgs_msg_dds__JointState__desc), expected);
  EXPECT_STREQ(sensor_msgs_msg_dds__JointState__desc.m_typename,
               "sensor_msgs::msg::dds_::JointState_");
}

// What is written reads back the same, through the same type's stream (a trajectory: nested
// sequences of structs with a Duration each).
TEST(DdsWireTest, AJointTrajectoryReadsBackAsWritten) {
  char j1[] = "shoulder";
  char j2[] = "elbow";
  char* names[] = {j1, j2};
  double p0[] = {0.0, 0.5};
  double p1[] = {0.25, -1.0};
  trajectory_msgs_msg_dds__JointTrajectoryPoint_ points[2]{};
  points[0].positions = {2, 2, p0, false};
  points[0].time_from_start = {0, 500000000};
  points[1].positions = {2, 2, p1, false};
  points[1].time_from_start = {1, 250000000};
  char frame[] = "robot_1/base";
  trajectory_msgs_msg_dds__JointTrajectory_ t{};
  t.header.stamp = {12, 34};
  t.header.frame_id = frame;
  t.joint_names = {2, 2, names, false};
  t.points = {2, 2, points, false};
  EXPECT_STREQ(trajectory_msgs_msg_dds__JointTrajectory__desc.m_typename,
               "trajectory_msgs::msg::dds_::JointTrajectory_");

  const auto bytes = serialize(&t, trajectory_msgs_msg_dds__JointTrajectory__desc);
  dds_istream_t is;
  dds_istream_init(&is, static_cast<std::uint32_t>(bytes.size() - 4), bytes.data() + 4, 1);
  trajectory_msgs_msg_dds__JointTrajectory_ back{};
  dds_stream_read(&is, reinterpret_cast<char*>(&back),
                  trajectory_msgs_msg_dds__JointTrajectory__desc.m_ops);
  dds_istream_fini(&is);
  EXPECT_EQ(back.header.stamp.sec, 12);
  EXPECT_EQ(back.header.stamp.nanosec, 34u);
  EXPECT_STREQ(back.header.frame_id, "robot_1/base");
  ASSERT_EQ(back.joint_names._length, 2u);
  EXPECT_STREQ(back.joint_names._buffer[1], "elbow");
  ASSERT_EQ(back.points._length, 2u);
  EXPECT_EQ(back.points._buffer[1].time_from_start.sec, 1);
  EXPECT_EQ(back.points._buffer[1].time_from_start.nanosec, 250000000u);
  ASSERT_EQ(back.points._buffer[1].positions._length, 2u);
  EXPECT_EQ(back.points._buffer[1].positions._buffer[1], -1.0);
  EXPECT_EQ(back.points._buffer[0].velocities._length, 0u);
  dds_sample_free(&back, &trajectory_msgs_msg_dds__JointTrajectory__desc, DDS_FREE_CONTENTS);
}

/// rmw_dds_common/msg/ParticipantEntitiesInfo read from its XCDR1 bytes as the ROS 2 Humble
/// definitions lay it out (Gid: uint8[24]; NodeEntitiesInfo: string node_namespace, string
/// node_name, Gid[] reader_gid_seq, Gid[] writer_gid_seq), written from them, not generated.
struct DecodedNode {
  std::string ns, name;
  std::vector<std::vector<std::uint8_t>> readers, writers;
};
struct DecodedParticipant {
  std::vector<std::uint8_t> gid;
  std::vector<DecodedNode> nodes;
};
using mrs::testing::CdrReader;

DecodedParticipant decode_participant(const std::vector<std::uint8_t>& bytes) {
  CdrReader r(bytes);
  DecodedParticipant p;
  p.gid = r.octets(24);
  for (std::uint32_t n = r.u32(), i = 0; i < n; ++i) {
    DecodedNode node;
    node.ns = r.string();
    node.name = r.string();
    for (std::uint32_t k = r.u32(), j = 0; j < k; ++j) node.readers.push_back(r.octets(24));
    for (std::uint32_t k = r.u32(), j = 0; j < k; ++j) node.writers.push_back(r.octets(24));
    p.nodes.push_back(std::move(node));
  }
  if (!r.at_end()) throw std::runtime_error("bytes after the message");
  return p;
}

TEST(DdsWireTest, ADriversNodeAnnouncementIsRos2sParticipantEntitiesInfo) {
  rmw_dds_common_msg_dds__Gid_ gids[3]{};
  for (std::uint8_t k = 0; k < 24; ++k) {
    gids[0].data[k] = k;
    gids[1].data[k] = static_cast<std::uint8_t>(100 + k);
    gids[2].data[k] = static_cast<std::uint8_t>(200 + k % 8);
  }
  rmw_dds_common_msg_dds__NodeEntitiesInfo_ node{};
  std::strcpy(node.node_namespace, "/");
  std::strcpy(node.node_name, "robot_2_driver");
  node.reader_gid_seq = {1, 1, &gids[1], false};
  node.writer_gid_seq = {1, 1, &gids[2], false};
  rmw_dds_common_msg_dds__ParticipantEntitiesInfo_ info{};
  info.gid = gids[0];
  info.node_entities_info_seq = {1, 1, &node, false};
  EXPECT_STREQ(rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc.m_typename,
               "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_");
  const auto bytes = serialize(&info, rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc);
  // 4 + 24 (gid) + 4 (1 node) + 4+2+2 ("/" and padding) + 4+15+1 ("robot_2_driver", padding)
  // + 4+24 (1 reader) + 4+24 (1 writer)
  EXPECT_EQ(bytes.size(), 4u + 24 + 4 + 8 + 20 + 28 + 28);
  const auto p = decode_participant(bytes);
  EXPECT_EQ(p.gid, std::vector<std::uint8_t>(gids[0].data, gids[0].data + 24));
  ASSERT_EQ(p.nodes.size(), 1u);
  EXPECT_EQ(p.nodes[0].ns, "/");
  EXPECT_EQ(p.nodes[0].name, "robot_2_driver");
  ASSERT_EQ(p.nodes[0].readers.size(), 1u);
  EXPECT_EQ(p.nodes[0].readers[0], std::vector<std::uint8_t>(gids[1].data, gids[1].data + 24));
  ASSERT_EQ(p.nodes[0].writers.size(), 1u);
  EXPECT_EQ(p.nodes[0].writers[0], std::vector<std::uint8_t>(gids[2].data, gids[2].data + 24));
}

}  // namespace
