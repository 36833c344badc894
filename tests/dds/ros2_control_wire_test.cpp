// What a ros2_control driver writes is ROS 2's on the wire: the JointTrajectory of a move and
// the Float64MultiArray of a gripper command, taken by a reader of this test as the bytes that
// arrived (dds_takecdr: no generated code between) and decoded from the ROS 2 definitions
// (trajectory_msgs/msg/JointTrajectory: std_msgs/Header header, string[] joint_names,
// JointTrajectoryPoint[] points of float64[] positions, velocities, accelerations, effort and a
// builtin_interfaces/Duration time_from_start; std_msgs/msg/Float64MultiArray:
// MultiArrayLayout layout of MultiArrayDimension[] dim and uint32 data_offset, float64[] data).

#include <gtest/gtest.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include "mrs/dds/cyclone_link.hpp"
#include "mrs/dds/ros2_control.hpp"
#include "processes.hpp"
#include "std_msgs/msg/Float64MultiArray.h"
#include "support/cdr_reader.hpp"
#include "test_data.hpp"
#include "trajectory_msgs/msg/JointTrajectory.h"

namespace mrs::dds {
namespace {

/// The bytes of the next sample `reader` takes, waiting for it at most 10 s.
std::vector<std::uint8_t> take_bytes(dds_entity_t participant, dds_entity_t reader) {
  const dds_entity_t ws = dds_create_waitset(participant);
  const dds_entity_t cond = dds_create_readcondition(reader, DDS_ANY_STATE);
  dds_waitset_attach(ws, cond, 0);
  std::vector<std::uint8_t> out;
  for (int tries = 0; tries < 100 && out.empty(); ++tries) {
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
    ddsi_serdata* data = nullptr;
    dds_sample_info_t info{};
    if (dds_takecdr(reader, &data, 1, &info, DDS_ANY_STATE) == 1) {
      out.resize(ddsi_serdata_size(data));
      ddsi_serdata_to_ser(data, 0, out.size(), out.data());
      ddsi_serdata_unref(data);
    }
  }
  dds_delete(ws);
  return out;
}

/// Waits (at most 10 s) until `reader` has matched a writer: woken by the match itself.
bool matched(dds_entity_t participant, dds_entity_t reader) {
  dds_set_status_mask(reader, DDS_SUBSCRIPTION_MATCHED_STATUS);
  const dds_entity_t ws = dds_create_waitset(participant);
  dds_waitset_attach(ws, reader, 0);
  bool ok = false;
  for (int tries = 0; tries < 100 && !ok; ++tries) {
    dds_subscription_matched_status_t st{};
    dds_get_subscription_matched_status(reader, &st);
    ok = st.current_count > 0;
    if (!ok) dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
  }
  dds_delete(ws);
  return ok;
}

TEST(DdsRos2ControlWireTest, TheTrajectoryAndAGripperCommandAreTheBytesRos2Defines) {
  const auto domain = mrs::testing::loopback_domain();
  auto link =
      CycloneDriverLink::make(CycloneOptions{domain, std::chrono::milliseconds(2000)}, "robot_1");
  ASSERT_TRUE(link) << link.error().message;
  auto options = Ros2ControlOptions::parse("ros2_control:/cell/robot_1/arm_controller", "robot_1");
  ASSERT_TRUE(options);
  auto port = CycloneRos2ControlPort::make(**link, *options);
  ASSERT_TRUE(port) << port.error().message;

  const dds_entity_t p = dds_create_participant(domain, nullptr, nullptr);
  ASSERT_GT(p, 0);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 10);
  const dds_entity_t trajectories = dds_create_reader(
      p,
      dds_create_topic(p, &trajectory_msgs_msg_dds__JointTrajectory__desc,
                       "rt/cell/robot_1/arm_controller/joint_trajectory", qos, nullptr),
      qos, nullptr);
  const dds_entity_t gripper = dds_create_reader(
      p,
      dds_create_topic(p, &std_msgs_msg_dds__Float64MultiArray__desc,
                       "rt/cell/robot_1/gripper_controller/commands", qos, nullptr),
      qos, nullptr);
  dds_delete_qos(qos);
  ASSERT_TRUE(matched(p, trajectories));
  ASSERT_TRUE(matched(p, gripper));

  auto model = sim::RobotModel::load(mrs::testing::test_data() + "/urdf/six_axis_arm.urdf");
  ASSERT_TRUE(model);
  const auto shared = std::make_shared<const sim::RobotModel>(std::move(*model));
  double clock = 0;
  Ros2ControlController controller(shared, joint_names(*shared, "robot_1_"), *options, **port,
                                   [&] { return clock; });
  const auto n = static_cast<Eigen::Index>(shared->dof());
  const auto sent =
      controller.trajectory(Eigen::VectorXd::Zero(n), Eigen::VectorXd::Constant(n, 0.7));
  (*port)->send(sent);
  (*port)->command("/cell/robot_1/gripper_controller/commands", {1.0, -0.25});

  mrs::testing::CdrReader t(take_bytes(p, trajectories));
  EXPECT_EQ(t.i32(), 0);   // header.stamp.sec: zero, "start when received"
  EXPECT_EQ(t.u32(), 0u);  // header.stamp.nanosec
  EXPECT_EQ(t.string(), "");
  EXPECT_EQ(t.strings(), sent.joint_names);
  ASSERT_EQ(t.u32(), sent.points.size());
  for (const auto& point : sent.points) {
    EXPECT_EQ(t.f64s(), point.positions);
    EXPECT_EQ(t.f64s(), point.velocities);
    EXPECT_TRUE(t.f64s().empty());  // accelerations
    EXPECT_TRUE(t.f64s().empty());  // effort
    const double at = t.i32() + t.u32() * 1e-9;
    EXPECT_NEAR(at, point.time_from_start_s, 1e-9);
  }
  EXPECT_TRUE(t.at_end());

  mrs::testing::CdrReader g(take_bytes(p, gripper));
  EXPECT_EQ(g.u32(), 0u);  // layout.dim: none
  EXPECT_EQ(g.u32(), 0u);  // layout.data_offset
  EXPECT_EQ(g.f64s(), (std::vector<double>{1.0, -0.25}));
  EXPECT_TRUE(g.at_end());
  dds_delete(p);
}

}  // namespace
}  // namespace mrs::dds
