// The messages of the session's cell for ROS 2 (docs/ros2.md) are ROS 2's on the wire: each
// type the session publishes (TFMessage, MarkerArray, String, JointState, Clock) is built as the
// publisher builds it (ros2/src/cell_messages.hpp), serialized by Cyclone DDS's serializer, and
// read back by a decoder written by hand from the ROS 2 Humble definitions
// (tests/ros2/ros2_decode.hpp); a TFMessage is also compared byte for byte with what the
// definition gives, written out here.

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "cell_messages.hpp"
#include "ros2/ros2_decode.hpp"
#include "support/case_study.hpp"

namespace mrs::ros2 {
namespace {

namespace decode = mrs::testing::wire;

std::vector<std::uint8_t> le_double(double v) {
  std::vector<std::uint8_t> out(8);
  std::memcpy(out.data(), &v, 8);
  return out;
}

TEST(Ros2WireTest, ATfMessageIsTheBytesRos2DefinesAndHasItsWireName) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(1, 2, 3);
  const msgs::TfSample sample(1.5, {{"world", "box", pose}});
  std::vector<std::uint8_t> expected = {
      0x00, 0x01, 0x00, 0x00,                              // CDR_LE encapsulation
      0x01, 0x00, 0x00, 0x00,                              // transforms: 1
      0x01, 0x00, 0x00, 0x00,                              // header.stamp.sec 1
      0x00, 0x65, 0xcd, 0x1d,                              // header.stamp.nanosec 500000000
      0x06, 0x00, 0x00, 0x00, 'w', 'o', 'r', 'l', 'd', 0,  // frame_id, length with the NUL
      0x00, 0x00,                                          // padding to 4
      0x04, 0x00, 0x00, 0x00, 'b', 'o', 'x', 0,            // child_frame_id
      // translation at offset 32 of the stream: aligned to 8 already
  };
  for (double v : {1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0}) {  // translation, rotation x y z w
    const auto b = le_double(v);
    expected.insert(expected.end(), b.begin(), b.end());
  }
  EXPECT_EQ(msgs::serialize(&sample.msg(), tf2_msgs_msg_dds__TFMessage__desc), expected);
  EXPECT_STREQ(tf2_msgs_msg_dds__TFMessage__desc.m_typename, "tf2_msgs::msg::dds_::TFMessage_");
}

TEST(Ros2WireTest, ATfMessageOfSeveralFramesDecodesAsBuilt) {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  a.translation() = Eigen::Vector3d(0.5, -0.25, 0.125);
  a.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const msgs::TfSample sample(
      12.000000001, {{"world", "robot_1/base_link", a},
                     {"world", "metal_part_1+metal_part_2", Eigen::Isometry3d::Identity()}});
  const auto tf =
      decode::tf_message(msgs::serialize(&sample.msg(), tf2_msgs_msg_dds__TFMessage__desc));
  ASSERT_EQ(tf.size(), 2U);
  EXPECT_EQ(tf[0].header.stamp.sec, 12);
  EXPECT_EQ(tf[0].header.stamp.nanosec, 1U);
  EXPECT_EQ(tf[0].header.frame_id, "world");
  EXPECT_EQ(tf[0].child_frame_id, "robot_1/base_link");
  EXPECT_EQ(tf[0].translation, (std::array<double, 3>{0.5, -0.25, 0.125}));
  EXPECT_NEAR(tf[0].rotation[2], std::sin(0.25), 1e-15);
  EXPECT_NEAR(tf[0].rotation[3], std::cos(0.25), 1e-15);
  EXPECT_EQ(tf[1].child_frame_id, "metal_part_1+metal_part_2");
  EXPECT_EQ(tf[1].rotation, (std::array<double, 4>{0, 0, 0, 1}));
}

TEST(Ros2WireTest, AMarkerArrayDecodesAsRos2HumblesMarkers) {
  std::vector<msgs::MarkerSpec> specs;
  specs.push_back({"world", "", msgs::kCube, msgs::kDeleteAll});
  msgs::MarkerSpec solid{"metal_part_1", "solids"};
  solid.pose = Eigen::Translation3d(0.01, 0.02, 0.03) * Eigen::Isometry3d::Identity();
  solid.scale = Eigen::Vector3d(0.2, 0.1, 0.08);
  solid.rgba = {0.25F, 0.5F, 0.75F, 1.0F};
  solid.frame_locked = true;
  specs.push_back(solid);
  msgs::MarkerSpec wire{"world", "wireframes", msgs::kLineList};
  wire.scale = Eigen::Vector3d(0.004, 0, 0);
  wire.points = msgs::box_edges(Eigen::Isometry3d::Identity(), Eigen::Vector3d::Zero(),
                                Eigen::Vector3d(2, 2, 2));
  specs.push_back(wire);
  const msgs::MarkerArraySample sample(3.25, specs);
  EXPECT_STREQ(visualization_msgs_msg_dds__MarkerArray__desc.m_typename,
               "visualization_msgs::msg::dds_::MarkerArray_");
  const auto m = decode::marker_array(
      msgs::serialize(&sample.msg(), visualization_msgs_msg_dds__MarkerArray__desc));
  ASSERT_EQ(m.size(), 3U);
  EXPECT_EQ(m[0].action, 3);  // DELETEALL
  for (std::int32_t i = 0; i < 3; ++i) {
    EXPECT_EQ(m[static_cast<std::size_t>(i)].id, i);
    EXPECT_EQ(m[static_cast<std::size_t>(i)].header.stamp.sec, 3);
    EXPECT_EQ(m[static_cast<std::size_t>(i)].header.stamp.nanosec, 250000000U);
  }
  EXPECT_EQ(m[1].header.frame_id, "metal_part_1");
  EXPECT_EQ(m[1].ns, "solids");
  EXPECT_EQ(m[1].type, 1);  // CUBE
  EXPECT_EQ(m[1].action, 0);
  EXPECT_EQ(m[1].position, (std::array<double, 3>{0.01, 0.02, 0.03}));
  EXPECT_EQ(m[1].orientation, (std::array<double, 4>{0, 0, 0, 1}));
  EXPECT_EQ(m[1].scale, (std::array<double, 3>{0.2, 0.1, 0.08}));
  EXPECT_EQ(m[1].color, (std::array<float, 4>{0.25F, 0.5F, 0.75F, 1.0F}));
  EXPECT_TRUE(m[1].frame_locked);
  EXPECT_EQ(m[1].lifetime.sec, 0);  // forever
  EXPECT_TRUE(m[1].points.empty());
  EXPECT_EQ(m[2].type, 5);  // LINE_LIST: the 12 edges as 24 points, each edge 2 m long
  ASSERT_EQ(m[2].points.size(), 24U);
  for (std::size_t k = 0; k < 24; k += 2) {
    double d = 0;
    for (int c = 0; c < 3; ++c) d += std::abs(m[2].points[k][c] - m[2].points[k + 1][c]);
    EXPECT_DOUBLE_EQ(d, 2.0);
  }
  EXPECT_EQ(m[2].scale[0], 0.004);
  for (const auto& x : m) {
    EXPECT_EQ(x.colors, 0U);
    EXPECT_EQ(x.text, "");
    EXPECT_EQ(x.mesh_resource, "");
    EXPECT_EQ(x.texture_bytes + x.mesh_bytes + x.uv_coordinates, 0U);
  }
}

// An arm's capsule (/mrs/arms): a CYLINDER whose z axis is turned onto the segment, centred on
// it, as long as it and as wide as the capsule, and a SPHERE at each end.
TEST(Ros2WireTest, AnArmsCapsuleIsACylinderAlongItsSegmentAndTwoSpheres) {
  std::vector<msgs::MarkerSpec> specs;
  msgs::add_capsule(specs, "world", "robot_1", Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 1),
                    0.05, {1, 0, 0, 1});
  const msgs::MarkerArraySample sample(0, specs);
  const auto m = decode::marker_array(
      msgs::serialize(&sample.msg(), visualization_msgs_msg_dds__MarkerArray__desc));
  ASSERT_EQ(m.size(), 3U);
  EXPECT_EQ(m[0].type, 3);  // CYLINDER
  EXPECT_EQ(m[0].ns, "robot_1");
  EXPECT_EQ(m[0].position, (std::array<double, 3>{0.5, 0, 1}));
  EXPECT_EQ(m[0].scale, (std::array<double, 3>{0.1, 0.1, 1.0}));
  // z onto x: a quarter turn about y.
  const Eigen::Quaterniond q(m[0].orientation[3], m[0].orientation[0], m[0].orientation[1],
                             m[0].orientation[2]);
  EXPECT_TRUE((q * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  for (std::size_t i : {1U, 2U}) {
    EXPECT_EQ(m[i].type, 2);  // SPHERE
    EXPECT_EQ(m[i].scale, (std::array<double, 3>{0.1, 0.1, 0.1}));
  }
  EXPECT_EQ(m[1].position, (std::array<double, 3>{0, 0, 1}));
  EXPECT_EQ(m[2].position, (std::array<double, 3>{1, 0, 1}));
}

// The arms are posed from the chain's segments with Eigen (not the model's kinematics, which
// the simulation uses meanwhile): the same frames as the model's forward kinematics.
TEST(Ros2WireTest, TheArmsArePosedAsTheModelsKinematicsPoseThem) {
  for (const auto& [id, model] : testing::case_study().robot_models) {
    const auto chain = model->segments();
    for (int k = 0; k < 5; ++k) {
      Eigen::VectorXd q(static_cast<Eigen::Index>(model->dof()));
      for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = 0.3 * (k + 1) * std::sin(1.7 * i + k);
      const auto want = model->segment_frames(q);
      const auto got = msgs::segment_frames(chain, q);
      ASSERT_EQ(got.size(), want.size()) << id;
      for (std::size_t i = 0; i < got.size(); ++i)
        EXPECT_TRUE(got[i].isApprox(want[i], 1e-12)) << id << " segment " << i;
    }
  }
}

TEST(Ros2WireTest, AJointStateStringAndClockDecodeAsBuilt) {
  Eigen::VectorXd q(3);
  q << 0.5, -1.25, 2.0;
  const msgs::JointStateSample js(7.5, {"robot_1_joint_1", "robot_1_joint_2", "robot_1_joint_3"},
                                  q);
  const auto j =
      decode::joint_state(msgs::serialize(&js.msg(), sensor_msgs_msg_dds__JointState__desc));
  EXPECT_EQ(j.header.stamp.sec, 7);
  EXPECT_EQ(j.header.stamp.nanosec, 500000000U);
  EXPECT_EQ(j.header.frame_id, "");
  EXPECT_EQ(j.name,
            (std::vector<std::string>{"robot_1_joint_1", "robot_1_joint_2", "robot_1_joint_3"}));
  EXPECT_EQ(j.position, (std::vector<double>{0.5, -1.25, 2.0}));
  EXPECT_TRUE(j.velocity.empty() && j.effort.empty());

  const std::string json = R"({"task":1,"type":"task","state":"done"})";
  const msgs::StringSample s(json);
  EXPECT_EQ(decode::string(msgs::serialize(&s.msg(), std_msgs_msg_dds__String__desc)), json);
  EXPECT_STREQ(std_msgs_msg_dds__String__desc.m_typename, "std_msgs::msg::dds_::String_");

  const auto c = msgs::clock_sample(64.152);
  const auto t = decode::clock(msgs::serialize(&c, rosgraph_msgs_msg_dds__Clock__desc));
  EXPECT_EQ(t.sec, 64);
  EXPECT_EQ(t.nanosec, 152000000U);
  EXPECT_EQ(msgs::to_ns(64.152), 64'152'000'000);
}

}  // namespace
}  // namespace mrs::ros2
