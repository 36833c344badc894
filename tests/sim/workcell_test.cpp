#include "mrs/sim/workcell.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "test_data.hpp"

namespace mrs::sim {
namespace {

std::shared_ptr<const RobotModel> six_axis_arm() {
  auto m = RobotModel::load(mrs::testing::test_data() + "/urdf/six_axis_arm.urdf");
  EXPECT_TRUE(m) << m.error().to_string();
  return std::make_shared<const RobotModel>(std::move(*m));
}

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

void settle(Workcell& w, int steps = 1000) {
  for (int i = 0; i < steps; ++i) w.step(0.001);
}

const Eigen::Vector3d kBox{0.1, 0.1, 0.1};

// Puts `id` (a kBox) in the gripper's reach: its centre half a box below the tool point.
void under_tool(Workcell& w, const std::string& robot, const std::string& id) {
  Eigen::Isometry3d pose = w.solid_pose(id);
  pose.translation() = w.tool_pose(robot).translation() - Eigen::Vector3d(0, 0, kBox.z() / 2);
  w.place(id, pose);
}

TEST(WorkcellTest, ABoxOnTheFloorStaysPut) {
  Workcell w(1);
  ASSERT_TRUE(w.add_object("part", kBox, 1.0, at(0.5, 0, 0.05)));
  settle(w);
  EXPECT_LT((w.solid_pose("part").translation() - Eigen::Vector3d(0.5, 0, 0.05)).norm(), 1e-3);
}

TEST(WorkcellTest, GraspedPartFollowsTheToolAndStaysWhereItIsReleased) {
  Workcell w(2);
  ASSERT_TRUE(w.add_robot("robot", six_axis_arm(), Eigen::Isometry3d::Identity()));
  ASSERT_TRUE(w.add_object("part", kBox, 1.0, at(0.5, 0.1, 0.05)));
  settle(w, 200);
  Eigen::VectorXd q0(6);
  q0 << 0.1, -1.0, 1.2, -0.5, 1.5, 0.0;
  w.set_joints("robot", q0);
  EXPECT_FALSE(w.grasp("robot", "part"));  // the part is not at the gripper
  under_tool(w, "robot", "part");
  const Eigen::Vector3d picked = w.solid_pose("part").translation();
  ASSERT_TRUE(w.grasp("robot", "part"));
  const Eigen::Isometry3d relative = w.tool_pose("robot").inverse() * w.solid_pose("part");
  Eigen::VectorXd q1 = q0;
  q1[0] += 0.8;
  w.set_joints("robot", q1);
  settle(w, 100);
  const Eigen::Isometry3d expected = w.tool_pose("robot") * relative;
  EXPECT_LT((w.solid_pose("part").translation() - expected.translation()).norm(), 1e-9);
  EXPECT_GT((w.solid_pose("part").translation() - picked).norm(), 0.1);
  // Back to where it was picked up, let go: it falls straight down and rests on the floor.
  w.set_joints("robot", q0);
  const Eigen::Vector3d placed = w.solid_pose("part").translation();
  EXPECT_LT((placed - picked).norm(), 1e-9);
  ASSERT_TRUE(w.release("robot"));
  settle(w, 3000);
  const Eigen::Vector3d rest = w.solid_pose("part").translation();
  EXPECT_LT((rest.head<2>() - placed.head<2>()).norm(), 0.02);
  EXPECT_NEAR(rest.z(), kBox.z() / 2, 2e-3);
  EXPECT_FALSE(w.release("robot"));  // holds nothing now
}

/// A box with a welding spot in the middle of each x face.
Workcell::ObjectSpec weldable(double mass_kg) {
  Workcell::ObjectSpec spec;
  spec.kind = "metal_part";
  spec.size_m = kBox;
  spec.mass_kg = mass_kg;
  spec.welding_spots = {Eigen::Vector3d(kBox.x() / 2, 0, 0), Eigen::Vector3d(-kBox.x() / 2, 0, 0)};
  return spec;
}

TEST(WorkcellTest, WeldMakesOneBodyThatMovesAsOne) {
  Workcell w(3);
  ASSERT_TRUE(w.add_robot("robot", six_axis_arm(), Eigen::Isometry3d::Identity()));
  ASSERT_TRUE(w.add_object("a", weldable(1.0), at(0.5, 0.0, 0.05)));
  ASSERT_TRUE(w.add_object("b", weldable(2.0), at(0.5 + kBox.x(), 0.0, 0.05)));
  settle(w, 200);
  const Eigen::Isometry3d a0 = w.solid_pose("a");
  const Eigen::Isometry3d b0 = w.solid_pose("b");
  ASSERT_TRUE(w.weld("a", "b", "ab"));
  EXPECT_FALSE(w.has_object("a"));
  EXPECT_EQ(w.parts_of("ab"), (std::vector<std::string>{"a", "b"}));
  // The composite's centre of mass lies two thirds of the way towards the heavier part.
  EXPECT_NEAR(w.solid_pose("ab").translation().x(),
              (a0.translation().x() + 2 * b0.translation().x()) / 3, 1e-6);
  Eigen::VectorXd q(6);
  q << 0.1, -1.0, 1.2, -0.5, 1.5, 0.0;
  w.set_joints("robot", q);
  // The composite's box centred on the tool point; where part b is then.
  Eigen::Isometry3d placed = w.solid_pose("ab");
  placed.translation() +=
      w.tool_pose("robot").translation() - (w.solid_pose("ab") * w.bounding_box("ab").center);
  const Eigen::Isometry3d b1 = placed * w.solid_pose("ab").inverse() * b0;
  w.place("ab", placed);
  ASSERT_TRUE(w.grasp("robot", "ab"));
  const Eigen::Isometry3d c0 = w.solid_pose("ab");
  q[0] += 0.5;
  w.set_joints("robot", q);
  settle(w, 100);
  // Carried by one robot: both former parts moved by the same rigid motion.
  const Eigen::Isometry3d motion = w.solid_pose("ab") * c0.inverse();
  EXPECT_GT((w.solid_pose("ab").translation() - c0.translation()).norm(), 0.1);
  const auto boxes = w.objects_in(motion * b1, Eigen::Vector3d(0.02, 0.02, 0.02));
  EXPECT_EQ(boxes, std::vector<std::string>{"ab"});
  EXPECT_TRUE(w.objects_in(b0, Eigen::Vector3d(0.02, 0.02, 0.02)).empty());
}

TEST(WorkcellTest, GripPointsAndWeldingSpotsFollowTheObjectAndSurviveAWeld) {
  Workcell w(6);
  Workcell::ObjectSpec spec;
  spec.kind = "metal_part";
  spec.size_m = kBox;
  spec.mass_kg = 2.0;
  Eigen::Isometry3d top = Eigen::Isometry3d::Identity();
  top.translation() = Eigen::Vector3d(0, 0, 0.05);
  spec.grip_points = {{"top", top}};
  spec.welding_spots = {Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(-0.05, 0, 0)};
  ASSERT_TRUE(w.add_object("p1", spec, at(0.5, 0, 0.05)));
  ASSERT_TRUE(w.add_object("p2", spec, at(0.6, 0, 0.05)));
  EXPECT_EQ(w.spec("p1").kind, "metal_part");
  const auto g = w.grip_points_world("p1");
  ASSERT_EQ(g.size(), 1U);
  EXPECT_LT((g[0].pose.translation() - Eigen::Vector3d(0.5, 0, 0.1)).norm(), 1e-6);
  ASSERT_TRUE(w.weld("p1", "p2", "c"));
  EXPECT_EQ(w.spec("c").kind, "composite");
  EXPECT_DOUBLE_EQ(w.spec("c").mass_kg, 4.0);
  const auto gc = w.grip_points_world("c");
  ASSERT_EQ(gc.size(), 2U);
  EXPECT_LT((gc[1].pose.translation() - Eigen::Vector3d(0.6, 0, 0.1)).norm(), 1e-6);
  EXPECT_EQ(w.spec("c").welding_spots.size(), 4U);
}

// Issue "a plan whenever one exists": the torch joins parts only where their welding spots meet,
// within the format's 1 cm, where the parts are in the simulation.
TEST(WorkcellTest, AWeldNeedsTheWeldingSpotsToMeetWithinOneCentimetre) {
  for (const double gap : {0.0, 0.009, 0.02, 0.05}) {
    Workcell w(7);
    ASSERT_TRUE(w.add_object("a", weldable(1.0), at(0.5, 0.0, 0.05)));
    ASSERT_TRUE(w.add_object("b", weldable(1.0), at(0.5 + kBox.x() + gap, 0.0, 0.05)));
    const auto welded = w.weld("a", "b", "ab");
    if (gap <= Workcell::kWeldContactM) {
      EXPECT_TRUE(welded) << gap << ": " << welded.error().message;
      EXPECT_TRUE(w.has_object("ab"));
      continue;
    }
    ASSERT_FALSE(welded) << gap;
    EXPECT_NE(welded.error().message.find(fmt::format("{:.1f} cm apart", gap * 100)),
              std::string::npos)
        << welded.error().message;
    // Nothing half-done: both parts are still there, no composite.
    EXPECT_TRUE(w.has_object("a") && w.has_object("b"));
    EXPECT_FALSE(w.has_object("ab"));
  }
  Workcell w(8);
  ASSERT_TRUE(w.add_object("a", weldable(1.0), at(0.5, 0.0, 0.05)));
  ASSERT_TRUE(w.add_object("plain", kBox, 1.0, at(0.5 + kBox.x(), 0.0, 0.05)));
  const auto welded = w.weld("a", "plain", "x");
  ASSERT_FALSE(welded);
  EXPECT_EQ(welded.error().message, "plain has no welding spots");
}

TEST(WorkcellTest, BlockedLocationSeesTheObstacleUntilItIsMoved) {
  Workcell w(4);
  ASSERT_TRUE(w.add_object("obstacle", kBox, 1.0, at(1.0, 0.0, 0.05)));
  const Eigen::Isometry3d welding = at(1.0, 0.0, 0.05);
  const Eigen::Vector3d region{0.2, 0.2, 0.2};
  EXPECT_EQ(w.objects_in(welding, region), std::vector<std::string>{"obstacle"});
  w.place("obstacle", at(0.0, 1.0, 0.05));
  EXPECT_TRUE(w.objects_in(welding, region).empty());
}

TEST(WorkcellTest, GraspRulesAreChecked) {
  Workcell w(5);
  ASSERT_TRUE(w.add_robot("r1", six_axis_arm(), Eigen::Isometry3d::Identity()));
  ASSERT_TRUE(w.add_robot("r2", six_axis_arm(), at(1, 0, 0)));
  ASSERT_TRUE(w.add_object("p", kBox, 1.0, at(0.5, 0, 0.05)));
  const auto far = w.grasp("r1", "p");
  ASSERT_FALSE(far);
  EXPECT_NE(far.error().message.find("m from p: nothing to grasp there"), std::string::npos)
      << far.error().message;
  under_tool(w, "r1", "p");
  ASSERT_TRUE(w.grasp("r1", "p"));
  EXPECT_FALSE(w.grasp("r2", "p"));
  EXPECT_FALSE(w.grasp("r1", "p"));
  EXPECT_FALSE(w.grasp("r2", "missing"));
  EXPECT_FALSE(w.add_object("p", kBox, 1.0, at(0, 0, 0)));
  EXPECT_FALSE(w.add_object("q", kBox, -1.0, at(0, 0, 0)));
}

TEST(WorkcellTest, SameSeedSameCallsGiveBitIdenticalPoses) {
  auto run = [] {
    Workcell w(42);
    EXPECT_TRUE(w.add_object("a", kBox, 1.0, at(0.5, 0.0, 0.3)));    // falls and lands
    EXPECT_TRUE(w.add_object("b", kBox, 1.0, at(0.52, 0.03, 0.5)));  // lands on a, tips over
    settle(w, 2000);
    return std::pair{w.solid_pose("a").matrix(), w.solid_pose("b").matrix()};
  };
  const auto first = run();
  const auto second = run();
  EXPECT_TRUE(first.first == second.first);  // exact, not approximate
  EXPECT_TRUE(first.second == second.second);
}

}  // namespace
}  // namespace mrs::sim
