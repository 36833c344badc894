#include "mrs/sim/robot_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test_data.hpp"

namespace mrs::sim {
namespace {

const std::string kUrdf = mrs::testing::shared_data() + "/urdf/";

class RealRobotTest : public ::testing::TestWithParam<std::string> {};

// Every real industrial model loads, and IK finds a configuration for at least 95% of random
// reachable targets: sample joint values, take their forward kinematics as the target, solve
// from another random configuration, and check the answer's pose within 1 mm and 0.01 rad.
TEST_P(RealRobotTest, LoadsAndSolvesInverseKinematicsForReachableTargets) {
  auto robot = RobotModel::load(GetParam());
  ASSERT_TRUE(robot) << robot.error().to_string();
  EXPECT_GE(robot->dof(), 6U);
  std::mt19937_64 rng(20261213);
  constexpr int kTargets = 100;
  int solved = 0;
  for (int i = 0; i < kTargets; ++i) {
    const Eigen::VectorXd q = robot->random_configuration(rng);
    const Eigen::Isometry3d target = robot->forward(q);
    const auto answer = robot->inverse(target, robot->random_configuration(rng), rng);
    if (!answer) continue;
    const Eigen::Isometry3d got = robot->forward(*answer);
    const double dp = (got.translation() - target.translation()).norm();
    const double da = Eigen::AngleAxisd(got.linear().transpose() * target.linear()).angle();
    ASSERT_LE(dp, 1e-3);
    ASSERT_LE(da, 0.01);
    for (std::size_t j = 0; j < robot->dof(); ++j) {
      ASSERT_GE((*answer)[static_cast<Eigen::Index>(j)], robot->joints()[j].lower - 1e-9);
      ASSERT_LE((*answer)[static_cast<Eigen::Index>(j)], robot->joints()[j].upper + 1e-9);
    }
    ++solved;
  }
  EXPECT_GE(solved, 95) << GetParam();
}

std::string test_name(const ::testing::TestParamInfo<std::string>& param_info) {
  const auto& path = param_info.param;
  const auto slash = path.rfind('/');
  std::string n = path.substr(slash + 1, path.rfind('.') - slash - 1);
  for (auto& c : n) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return n;
}

INSTANTIATE_TEST_SUITE_P(
    Urdf, RealRobotTest,
    ::testing::Values(kUrdf + "abb_irb2400.urdf", kUrdf + "abb_irb6640_185_280.urdf",
                      kUrdf + "fanuc_lrmate200ic.urdf", kUrdf + "kuka_kr16_2.urdf",
                      kUrdf + "kuka_kr210l150.urdf", kUrdf + "kuka_lbr_iiwa_14_r820.urdf",
                      kUrdf + "ur10_robot.urdf", kUrdf + "ur5_robot_2015.urdf"),
    test_name);

// The product's own robots (config/robots), held to the same standard.
const std::string kShipped = std::string(MRS_SOURCE_DIR) + "/config/robots/";
INSTANTIATE_TEST_SUITE_P(Shipped, RealRobotTest,
                         ::testing::Values(kShipped + "mrs_arm_gripper_s.urdf",
                                           kShipped + "mrs_arm_gripper_m.urdf",
                                           kShipped + "mrs_arm_welder.urdf"),
                         test_name);

// A two-joint arm, spoiled in the ways urdfdom lets through.
std::string arm(const std::string& joint2_axis, const std::string& joint2_limits,
                const std::string& link2_mass, bool extra_parent = false) {
  std::string x = R"(<robot name="bad">
  <link name="base_link"/>
  <link name="link1"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="tool0"><inertial><mass value=")" + link2_mass + R"("/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="link1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="tool0"/>
    <origin xyz="0 0 0.5"/><axis xyz=")" + joint2_axis + R"("/>)" + joint2_limits + R"(</joint>
)";
  if (extra_parent) {
    x += R"(  <joint name="j3" type="fixed"><parent link="base_link"/><child link="tool0"/></joint>
)";
  }
  return x + "</robot>\n";
}
const std::string kGoodLimits = R"(<limit lower="-2" upper="2" effort="1" velocity="2"/>)";

TEST(RobotModelTest, ASmallGoodArmLoadsWithItsLimits) {
  auto robot = RobotModel::parse(arm("0 1 0", kGoodLimits, "1"), "arm.urdf");
  ASSERT_TRUE(robot) << robot.error().to_string();
  ASSERT_EQ(robot->dof(), 2U);
  EXPECT_EQ(robot->joints()[1].name, "j2");
  EXPECT_DOUBLE_EQ(robot->joints()[1].upper, 2.0);
  EXPECT_DOUBLE_EQ(robot->joints()[1].max_velocity, 2.0);
  const auto home = robot->forward(Eigen::VectorXd::Zero(2));
  EXPECT_NEAR(home.translation().z(), 0.5, 1e-12);
}

TEST(RobotModelTest, WhatUrdfdomLetsThroughIsReportedByName) {
  struct Case {
    std::string xml;
    std::string expect;
  };
  const Case cases[] = {
      {arm("0 0 0", kGoodLimits, "1"), "joint 'j2': zero joint axis"},
      {arm("0 1 0", R"(<limit lower="2" upper="-2" effort="1" velocity="1"/>)", "1"),
       "joint 'j2': lower limit 2 is above upper limit -2"},
      {arm("0 1 0", kGoodLimits, "-3"), "link 'tool0': mass -3 on a moving link"},
      {arm("0 1 0", kGoodLimits, "0"), "link 'tool0': mass 0 on a moving link"},
      {arm("0 1 0", kGoodLimits, "1", true), "link 'tool0': has two parents (joints 'j2' and 'j3')"},
  };
  for (const auto& c : cases) {
    auto robot = RobotModel::parse(c.xml, "bad.urdf");
    ASSERT_FALSE(robot) << c.expect;
    const auto msg = robot.error().to_string();
    EXPECT_NE(msg.find("bad.urdf:"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << msg;
  }
}

TEST(RobotModelTest, MissingChainAndBrokenFilesAreErrors) {
  auto no_tip = RobotModel::parse(arm("0 1 0", kGoodLimits, "1"), "arm.urdf", "base_link", "flange");
  ASSERT_FALSE(no_tip);
  EXPECT_NE(no_tip.error().to_string().find("no kinematic chain from link 'base_link' to link 'flange'"),
            std::string::npos);
  EXPECT_FALSE(RobotModel::parse("", "empty.urdf"));
  EXPECT_FALSE(RobotModel::parse("<robot name='x'><link name='a'/>", "truncated.urdf"));
  EXPECT_FALSE(RobotModel::parse("<robot name='x'><joint name='j' type='revolute'/></robot>", "j.urdf"));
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
  EXPECT_TRUE(reaches(robot_1, part_2[0], part_2[1]));   // robot_1 moves part 2 and the obstacle
  EXPECT_TRUE(reaches(robot_1, 0.35, 0.45));              // parking_2, where the obstacle goes
  EXPECT_TRUE(reaches(robot_1, 0.2, 0.8));                // the pallet
}

}  // namespace
}  // namespace mrs::sim
