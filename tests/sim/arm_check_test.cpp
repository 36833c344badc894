// The planner's arm check (docs/patterns.md, "Arms that do not collide"): KinematicsCache sweeps
// the simulation's link capsules along a joint-space motion and finds where two arms would meet,
// between samples as well as at the ends.

#include <gtest/gtest.h>

#include <numbers>

#include "mrs/sim/kinematics_cache.hpp"
#include "mrs/sim/robot_model.hpp"
#include "mrs/sim/workcell.hpp"

namespace mrs::sim {
namespace {

std::shared_ptr<const RobotModel> arm() {
  auto m = RobotModel::load(std::string(MRS_SOURCE_DIR) + "/config/robots/mrs_arm_gripper_s.urdf");
  EXPECT_TRUE(m) << m.error().to_string();
  return std::make_shared<const RobotModel>(std::move(*m));
}

Eigen::VectorXd joints(std::initializer_list<double> v) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) q[i++] = x;
  return q;
}

/// robot_a at the origin facing +x, robot_b `distance_m` away facing it, both at home.
struct Cell {
  explicit Cell(double distance_m) {
    model = arm();
    Eigen::Isometry3d b = Eigen::Isometry3d::Identity();
    b.translation() = Eigen::Vector3d(distance_m, 0, 0);
    b.linear() = Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    base_b = b;
    std::map<std::string, KinematicsCache::Arm> arms;
    arms["robot_a"] = {model, Eigen::Isometry3d::Identity(), home};
    arms["robot_b"] = {model, base_b, home};
    cache = std::make_unique<KinematicsCache>(std::move(arms));
  }
  /// The tool pose of `q` on robot_a, after checking the cache plans that pose with `q` itself
  /// (so the motion tested is the one meant).
  Eigen::Isometry3d pose_a(const Eigen::VectorXd& q) const {
    const Eigen::Isometry3d p = model->forward(q);
    const auto solved = cache->solve("robot_a", p);
    EXPECT_TRUE(solved);
    if (solved) {
      EXPECT_LT((*solved - q).norm(), 0.05) << solved->transpose();
    }
    return p;
  }
  Eigen::Isometry3d home_b() const { return base_b * model->forward(home); }

  Eigen::VectorXd home = joints({0.0, -0.2, 0.5, 0.0, 1.2, 0.0});
  std::shared_ptr<const RobotModel> model;
  Eigen::Isometry3d base_b = Eigen::Isometry3d::Identity();
  std::unique_ptr<KinematicsCache> cache;
};

TEST(ArmCheckTest, AnArmReachingIntoAnotherStandingThereMeetsIt) {
  const Cell cell(1.3);
  ASSERT_TRUE(cell.cache->arms_may_meet("robot_a", "robot_b"));
  const auto home = cell.pose_a(cell.home);
  // Stretched out towards robot_b at shoulder height: its forearm passes where b's arm stands.
  const auto reach = cell.pose_a(joints({0.0, 1.0, -1.0, 0.0, 1.2, 0.0}));
  const auto b = cell.home_b();
  EXPECT_FALSE(cell.cache->arms_meet("robot_a", home, home, "robot_b", b, b));
  const auto c = cell.cache->arms_meet("robot_a", home, reach, "robot_b", b, b);
  ASSERT_TRUE(c);
  EXPECT_LT(c->gap_m, KinematicsCache::kArmClearanceM);
  EXPECT_FALSE(c->link.empty());
  EXPECT_FALSE(c->other_link.empty());
  // The same answer asked the other way round (and from the cache the second time).
  const auto back = cell.cache->arms_meet("robot_b", b, b, "robot_a", home, reach);
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->gap_m, c->gap_m, 1e-12);
  EXPECT_EQ(back->link, c->other_link);
}

TEST(ArmCheckTest, AMotionIsCheckedBetweenItsEndsNotOnlyAtThem) {
  const Cell cell(1.3);
  // Stretched out sideways to the left, then to the right: both ends are clear of robot_b, the
  // swing in between sweeps through it.
  const Eigen::VectorXd left = joints({1.3, 1.0, -1.0, 0.0, 1.2, 0.0});
  const Eigen::VectorXd right = joints({-1.3, 1.0, -1.0, 0.0, 1.2, 0.0});
  const auto l = cell.pose_a(left), r = cell.pose_a(right);
  const auto b = cell.home_b();
  EXPECT_FALSE(cell.cache->arms_meet("robot_a", l, l, "robot_b", b, b));
  EXPECT_FALSE(cell.cache->arms_meet("robot_a", r, r, "robot_b", b, b));
  EXPECT_TRUE(cell.cache->arms_meet("robot_a", l, r, "robot_b", b, b));
}

TEST(ArmCheckTest, ArmsOutOfEachOthersReachAreNotCompared) {
  const Cell cell(4.0);
  EXPECT_FALSE(cell.cache->arms_may_meet("robot_a", "robot_b"));
  EXPECT_FALSE(cell.cache->arms_may_meet("robot_a", "robot_a"));
  EXPECT_FALSE(cell.cache->arms_may_meet("robot_a", "nobody"));
}

// What the planner checks is what the simulation would report: the arm stretched into robot_b
// touches it in the Workcell too.
TEST(ArmCheckTest, TheSimulationSeesTheContactThePlannerPredicts) {
  const Cell cell(1.3);
  const Eigen::VectorXd reach = joints({0.0, 1.0, -1.0, 0.0, 1.2, 0.0});
  const auto at = cell.pose_a(reach);
  const auto b = cell.home_b();
  const auto predicted = cell.cache->arms_meet("robot_a", at, at, "robot_b", b, b);
  ASSERT_TRUE(predicted);
  ASSERT_LT(predicted->gap_m, 0) << predicted->link << " " << predicted->other_link;
  Workcell w(1);
  ASSERT_TRUE(w.add_robot("robot_a", cell.model, Eigen::Isometry3d::Identity()));
  ASSERT_TRUE(w.add_robot("robot_b", cell.model, cell.base_b));
  w.set_joints("robot_b", cell.home);
  w.set_joints("robot_a", reach);
  w.step(0.001);
  std::string seen;
  for (const auto& c : w.collisions()) seen += c.robot + "/" + c.link + " with " + c.other + "\n";
  EXPECT_NE(seen.find("robot_a/" + predicted->link + " with robot_b/" + predicted->other_link),
            std::string::npos)
      << seen;
}

}  // namespace
}  // namespace mrs::sim
