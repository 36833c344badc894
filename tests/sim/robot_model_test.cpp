#include "mrs/sim/robot_model.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <thread>

#include "sim/robot_checks.hpp"
#include "test_data.hpp"

namespace mrs::sim {
namespace {

class RobotModelFileTest : public ::testing::TestWithParam<std::string> {};

// Every arm the project ships or tests with loads, and IK finds a configuration for at least
// 95% of random reachable targets (robot_checks.hpp). The industrial vendors' models are in
// tests/corpus/industrial_urdf_test.cpp.
TEST_P(RobotModelFileTest, LoadsAndSolvesInverseKinematicsForReachableTargets) {
  testing::expect_loads_and_solves_ik(GetParam());
}

std::string test_name(const ::testing::TestParamInfo<std::string>& info) {
  return testing::file_test_name(info.param);
}

const std::string kShipped = std::string(MRS_SOURCE_DIR) + "/config/robots/";
const std::string kData = mrs::testing::test_data() + "/urdf/";
INSTANTIATE_TEST_SUITE_P(Shipped, RobotModelFileTest,
                         ::testing::Values(kShipped + "mrs_arm_gripper_s.urdf",
                                           kShipped + "mrs_arm_gripper_m.urdf",
                                           kShipped + "mrs_arm_welder.urdf",
                                           kData + "six_axis_arm.urdf"),
                         test_name);

std::string read(const std::string& file) {
  std::ifstream in(kData + file);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(RobotModelTest, ASmallGoodArmLoadsWithItsLimits) {
  auto robot = RobotModel::load(kData + "two_joint_arm.urdf");
  ASSERT_TRUE(robot) << robot.error().to_string();
  ASSERT_EQ(robot->dof(), 2U);
  EXPECT_EQ(robot->joints()[1].name, "j2");
  EXPECT_DOUBLE_EQ(robot->joints()[1].upper, 2.0);
  EXPECT_DOUBLE_EQ(robot->joints()[1].max_velocity, 2.0);
  const auto home = robot->forward(Eigen::VectorXd::Zero(2));
  EXPECT_NEAR(home.translation().z(), 0.5, 1e-12);
}

// A joint prefix renames every joint and nothing else: the prefixed URDF loads with the same
// chain, its joints named as a joint state under that prefix names them.
TEST(RobotModelTest, AJointPrefixRenamesTheJointsOfTheUrdf) {
  for (const auto& file : {kShipped + "mrs_arm_gripper_s.urdf", kShipped + "mrs_arm_welder.urdf",
                           kData + "six_axis_arm.urdf"}) {
    auto plain = RobotModel::load(file);
    ASSERT_TRUE(plain) << plain.error().to_string();
    EXPECT_EQ(urdf_with_joint_prefix(plain->urdf_xml(), ""), plain->urdf_xml());
    const auto text = urdf_with_joint_prefix(plain->urdf_xml(), "robot_2_");
    auto prefixed = RobotModel::parse(text, file);
    ASSERT_TRUE(prefixed) << file << ": " << prefixed.error().to_string();
    ASSERT_EQ(prefixed->dof(), plain->dof()) << file;
    const Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(plain->dof(), -0.4, 0.7);
    EXPECT_TRUE(prefixed->forward(q).isApprox(plain->forward(q), 1e-12)) << file;
    for (std::size_t j = 0; j < plain->dof(); ++j)
      EXPECT_EQ(prefixed->joints()[j].name, "robot_2_" + plain->joints()[j].name) << file;
  }
  // A mimic names its joint under the prefix too.
  const std::string mimic = R"(<robot name="m"><link name="base_link"/><link name="a"/>
    <link name="tool0"/>
    <joint name="j1" type="revolute"><parent link="base_link"/><child link="a"/>
      <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <joint name="j2" type="revolute"><parent link="a"/><child link="tool0"/>
      <origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
      <mimic joint="j1"/></joint></robot>)";
  const auto renamed = urdf_with_joint_prefix(mimic, "left_");
  EXPECT_NE(renamed.find(R"(<mimic joint="left_j1")"), std::string::npos) << renamed;
  EXPECT_NE(renamed.find(R"(<joint name="left_j2")"), std::string::npos) << renamed;
  EXPECT_NE(renamed.find(R"(<link name="a")"), std::string::npos) << renamed;
}

// A tool centre point declared past the URDF's tip: forward and inverse kinematics answer for
// it, and the chain ends in the tool (the simulation's last capsule).
TEST(RobotModelTest, AMountedToolMovesTheToolFrameToItsCentrePoint) {
  auto flange = RobotModel::load(mrs::testing::test_data() + "/urdf/six_axis_arm.urdf");
  auto tooled = RobotModel::load(mrs::testing::test_data() + "/urdf/six_axis_arm.urdf");
  ASSERT_TRUE(flange && tooled);
  Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
  tcp.translation() = Eigen::Vector3d(0, 0, 0.15);
  tcp.linear() =
      Eigen::AngleAxisd(-std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  tooled->mount_tool("gripper", tcp);
  EXPECT_EQ(tooled->dof(), flange->dof());
  EXPECT_EQ(tooled->segment_names().back(), "gripper");
  EXPECT_EQ(tooled->segment_names().size(), flange->segment_names().size() + 1);
  Eigen::VectorXd q(6);
  q << 0.3, -0.4, 0.5, 0.2, 0.6, -0.1;
  const Eigen::Isometry3d expected = flange->forward(q) * tcp;
  const Eigen::Isometry3d got = tooled->forward(q);
  EXPECT_LT((got.translation() - expected.translation()).norm(), 1e-9);
  EXPECT_TRUE(got.linear().isApprox(expected.linear(), 1e-9));
  // The tool's x axis is the flange's z axis, 15 cm out.
  EXPECT_LT((got.linear().col(0) - flange->forward(q).linear().col(2)).norm(), 1e-9);
  std::mt19937_64 rng(7);
  const auto back = tooled->inverse(got, Eigen::VectorXd::Zero(6), rng);
  ASSERT_TRUE(back);
  EXPECT_LT((tooled->forward(*back).translation() - got.translation()).norm(), 1e-3);
}

// The segments' origins the simulation places the capsules with, walked from the base in one
// pass, are the base's transforms of segment_frames' origins, and the frame it returns is the
// base times forward(): random configurations of every arm, a tool mounted on one.
TEST_P(RobotModelFileTest, SegmentOriginsAreTheBaseTimesTheSegmentFrames) {
  auto robot = RobotModel::load(GetParam());
  ASSERT_TRUE(robot);
  if (GetParam().find("six_axis") != std::string::npos) {
    Eigen::Isometry3d tcp = Eigen::Isometry3d::Identity();
    tcp.translation() = Eigen::Vector3d(0.02, 0, 0.15);
    robot->mount_tool("tool", tcp);
  }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3, 3);
  std::vector<Eigen::Vector3d> origins;
  for (int i = 0; i < 50; ++i) {
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng) / 3);
    base.linear() = Eigen::AngleAxisd(u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized())
                        .toRotationMatrix();
    Eigen::VectorXd q(static_cast<Eigen::Index>(robot->dof()));
    for (Eigen::Index j = 0; j < q.size(); ++j) q[j] = u(rng);
    const Eigen::Isometry3d tool = robot->segment_origins(base, q, origins);
    const auto frames = robot->segment_frames(q);
    ASSERT_EQ(origins.size(), frames.size());
    for (std::size_t k = 0; k < frames.size(); ++k)
      EXPECT_LT((origins[k] - base * frames[k].translation()).norm(), 1e-9) << "segment " << k;
    const Eigen::Isometry3d expected = base * robot->forward(q);
    EXPECT_LT((tool.translation() - expected.translation()).norm(), 1e-9);
    EXPECT_TRUE(tool.linear().isApprox(expected.linear(), 1e-9));
  }
}

TEST(RobotModelTest, WhatUrdfdomLetsThroughIsReportedByName) {
  struct Case {
    const char* file;
    const char* expect;
  };
  const Case cases[] = {
      {"zero_axis.urdf", "joint 'j2': zero joint axis"},
      {"inverted_limits.urdf", "joint 'j2': lower limit 2 is above upper limit -2"},
      {"negative_mass.urdf", "link 'tool0': mass -3 on a moving link"},
      {"zero_mass.urdf", "link 'tool0': mass 0 on a moving link"},
      {"two_parents.urdf", "link 'tool0': has two parents (joints 'j2' and 'j3')"},
  };
  for (const auto& c : cases) {
    auto robot = RobotModel::load(kData + c.file);
    ASSERT_FALSE(robot) << c.expect;
    const auto msg = robot.error().to_string();
    EXPECT_NE(msg.find(kData + c.file + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
  }
}

TEST(RobotModelTest, MissingChainAndBrokenFilesAreErrors) {
  auto no_tip = RobotModel::parse(read("two_joint_arm.urdf"), "arm.urdf", "base_link", "flange");
  ASSERT_FALSE(no_tip);
  EXPECT_NE(
      no_tip.error().to_string().find("no kinematic chain from link 'base_link' to link 'flange'"),
      std::string::npos);
  EXPECT_FALSE(RobotModel::parse("", "empty.urdf"));
  EXPECT_FALSE(RobotModel::load(kData + "truncated.urdf"));
  EXPECT_FALSE(RobotModel::load(kData + "joint_without_links.urdf"));
  EXPECT_FALSE(RobotModel::load("/no/such/robot.urdf"));
}

}  // namespace
}  // namespace mrs::sim

namespace mrs::sim {
namespace {

// The case-study layout the shipped robots are sized for (docs/robots.md): reach by IK, with the
// tool pointing straight down onto the top of each object.
TEST(ShippedRobotsTest, ReachesGiveTheCaseStudysAssignments) {
  const std::string dir = std::string(MRS_SOURCE_DIR) + "/config/robots/";
  struct Placed {
    RobotModel model;
    Eigen::Isometry3d base;
  };
  auto place = [&](const char* file, double x, double y) {
    auto m = RobotModel::load(dir + file);
    EXPECT_TRUE(m) << m.error().to_string();
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(x, y, 0);
    return Placed{std::move(*m), base};
  };
  const Placed robot_1 = place("mrs_arm_gripper_s.urdf", 0.0, 0.0);
  const Placed robot_2 = place("mrs_arm_gripper_m.urdf", 1.5, 0.35);
  const Placed robot_3 = place("mrs_arm_welder.urdf", 0.8, 1.1);
  auto reaches = [](const Placed& r, double x, double y) {
    Eigen::Isometry3d top = Eigen::Isometry3d::Identity();
    top.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    top.translation() = Eigen::Vector3d(x, y, 0.08);  // the top of an 8 cm part
    std::mt19937_64 rng(3);
    return r.model.inverse(r.base.inverse() * top, r.model.random_configuration(rng), rng)
        .has_value();
  };
  const double welding[2] = {0.8, 0.0};  // where the obstacle stands at the start
  const double part_1[2] = {2.2, -0.4};
  const double part_2[2] = {0.3, -0.7};
  EXPECT_TRUE(reaches(robot_1, welding[0], welding[1]));
  EXPECT_TRUE(reaches(robot_2, welding[0], welding[1]));
  EXPECT_TRUE(reaches(robot_3, welding[0], welding[1]));
  EXPECT_FALSE(reaches(robot_1, part_1[0], part_1[1]));  // so robot_2 must move part 1
  EXPECT_TRUE(reaches(robot_2, part_1[0], part_1[1]));
  EXPECT_TRUE(reaches(robot_1, part_2[0], part_2[1]));  // robot_1 moves part 2 and the obstacle
  EXPECT_TRUE(reaches(robot_1, 0.35, 0.45));            // parking_2, where the obstacle goes
  EXPECT_TRUE(reaches(robot_1, 0.2, 0.8));              // the pallet
}

}  // namespace
}  // namespace mrs::sim

namespace mrs::sim {
namespace {

// Found by fuzzing (tests/data/fuzz/urdf): a joint whose parent is its child made urdfdom build
// a cycle of links and leak it. The loader now refuses such a tree before urdfdom sees it.
TEST(RobotModelTest, AJointThatIsItsOwnParentOrACycleIsRefusedByName) {
  auto self =
      RobotModel::load(mrs::testing::test_data() + "/fuzz/urdf/joint_is_its_own_parent.urdf");
  ASSERT_FALSE(self);
  const auto msg = self.error().to_string();
  EXPECT_NE(msg.find("joint 'joint_2': its parent and child are the same link 'link_2'"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("joint 'tool_mount' names link 'link_7', which the robot does not have"),
            std::string::npos)
      << msg;
  auto cycle = RobotModel::parse(R"(<robot name="r"><link name="a"/><link name="b"/>
<joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
<joint name="ba" type="fixed"><parent link="b"/><child link="a"/></joint></robot>)",
                                 "cycle.urdf");
  ASSERT_FALSE(cycle);
  EXPECT_NE(cycle.error().to_string().find("cycle.urdf:2:"), std::string::npos)
      << cycle.error().to_string();
  EXPECT_NE(cycle.error().to_string().find("is its own ancestor"), std::string::npos);
  EXPECT_EQ(cycle.error().items().size(), 1U) << "one report per cycle";
}

}  // namespace
}  // namespace mrs::sim

namespace mrs::sim {
namespace {

// KDL's joints keep their last pose in mutable members: two threads posing one chain at once
// would read each other's. A model's kinematics are called from several threads at once (the
// planner's and the simulation's, a server thread answering a page), so each thread poses its
// own copy. Two threads pose one model with configurations of their own, many times over, and
// every pose is the one a single thread computes.
TEST(RobotModelTest, TwoThreadsPosingOneModelEachGetTheirOwnPoses) {
  auto loaded = RobotModel::load(mrs::testing::test_data() + "/urdf/six_axis_arm.urdf");
  ASSERT_TRUE(loaded);
  const RobotModel& model = *loaded;
  std::mt19937_64 rng(3);
  std::vector<Eigen::VectorXd> qs;
  std::vector<Eigen::Isometry3d> expected;
  for (int i = 0; i < 8; ++i) {
    qs.push_back(model.random_configuration(rng));
    expected.push_back(model.forward(qs.back()));
  }
  std::atomic<int> wrong{0};
  const auto pose = [&](int first) {
    for (int k = 0; k < 20000; ++k) {
      const auto i = static_cast<std::size_t>(first + 2 * (k % 4));
      const auto f = model.forward(qs[i]);
      const auto frames = model.segment_frames(qs[i]);
      if (!f.isApprox(expected[i], 1e-12) || !frames.back().isApprox(expected[i], 1e-9)) ++wrong;
    }
  };
  std::thread a(pose, 0), b(pose, 1);
  a.join();
  b.join();
  EXPECT_EQ(wrong.load(), 0);
}

}  // namespace
}  // namespace mrs::sim
