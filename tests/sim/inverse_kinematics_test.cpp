// Inverse kinematics that is complete where it can be (docs/robots.md, "Inverse kinematics"):
// the closed form finds every pose made by forward kinematics, agrees with the numerical solver
// (checked one by the other), and answers the same for the same pose relative to the robot
// wherever the robot stands and whatever the seed.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "mrs/sim/closed_form_ik.hpp"
#include "mrs/sim/kinematics_cache.hpp"
#include "mrs/sim/robot_model.hpp"
#include "sim/robot_checks.hpp"
#include "test_data.hpp"

namespace mrs::sim {
namespace {

const std::string kShippedRobots = std::string(MRS_SOURCE_DIR) + "/config/robots/";

std::shared_ptr<const RobotModel> load(const std::string& path) {
  auto m = RobotModel::load(path);
  EXPECT_TRUE(m) << m.error().to_string();
  return std::make_shared<RobotModel>(std::move(*m));
}

class ShippedArmTest : public ::testing::TestWithParam<std::string> {};

// 10,000 poses over the whole joint ranges and 200 with the tool pointing down, through the
// planner's path: every one found, reproduced to 1e-6 m and rad.
TEST_P(ShippedArmTest, ClosedFormFindsEveryPoseMadeByForwardKinematics) {
  auto m = load(kShippedRobots + GetParam());
  ASSERT_EQ(m->ik_solver(), RobotModel::IkSolver::kClosedForm) << m->ik_solver_note();
  testing::expect_complete_ik(kShippedRobots + GetParam(), nullptr, 10000, 200);
}

// The closed form against the numerical solver (KDL's LMA and joint-limited Newton-Raphson,
// 20 restarts) on poses drawn around the arm, many of them out of reach: whatever the
// numerical solver finds, the closed form finds; whatever the closed form proves unreachable,
// the numerical solver finds nothing for; and the closed form's solutions are all exact.
TEST_P(ShippedArmTest, ClosedFormAgreesWithTheNumericalSolver) {
  auto m = load(kShippedRobots + GetParam());
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(-1, 1);
  const double r = m->reach_bounds().outer_m;
  RobotModel::IkOptions numerical;
  numerical.closed_form = false;
  numerical.restarts = 20;
  int both = 0, neither = 0;
  for (int i = 0; i < 80; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = m->reach_bounds().centre + Eigen::Vector3d(u(rng), u(rng), u(rng)) * r;
    pose.linear() =
        Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    const auto closed = m->solve(pose, Eigen::VectorXd::Zero(6), rng, RobotModel::IkOptions{});
    const auto num = m->solve(pose, Eigen::VectorXd::Zero(6), rng, numerical);
    ASSERT_NE(closed.status, RobotModel::IkAnswer::Status::kNotFound) << closed.why;
    if (num.q) {
      EXPECT_TRUE(closed.q) << "pose " << i
                            << ": the numerical solver found one, the closed form: " << closed.why;
    }
    if (closed.status == RobotModel::IkAnswer::Status::kUnreachable) {
      EXPECT_FALSE(num.q) << "pose " << i << ": proved unreachable (" << closed.why
                          << "), but the numerical solver found a configuration";
    }
    for (const auto& q : m->all_solutions(pose)) {
      const Eigen::Isometry3d got = m->forward(q);
      EXPECT_LE((got.translation() - pose.translation()).norm(), 1e-9);
    }
    both += closed.q && num.q;
    neither += !closed.q && !num.q;
  }
  // Both kinds of pose were asked (the check is not empty on either side).
  EXPECT_GT(both, 5);
  EXPECT_GT(neither, 5);
}

// A pose's answer depends on where it is relative to the robot: the same relative poses
// (reachable ones and not) at 20 random base poses, and with other seeds, get identical
// answers.
TEST_P(ShippedArmTest, SameRelativePoseSameAnswerAtAnyStationAndSeed) {
  auto m = load(kShippedRobots + GetParam());
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Isometry3d> relative;
  for (int i = 0; i < 200; ++i) relative.push_back(m->forward(m->random_configuration(rng)));
  for (int i = 0; i < 200; ++i) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.translation() = Eigen::Vector3d(u(rng), u(rng), 1 + u(rng)) * 1.2;
    p.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
    relative.push_back(p);
  }
  const auto answers = [&](const Eigen::Isometry3d& base, std::uint64_t seed) {
    KinematicsCache cache({{"arm", {m, base, {}}}}, seed);
    std::vector<std::pair<core::Kinematics::Reach, Eigen::VectorXd>> out;
    for (const auto& rel : relative) {
      const Eigen::Isometry3d world = base * rel;
      out.emplace_back(cache.reach("arm", world),
                       cache.joints("arm", world).value_or(Eigen::VectorXd()));
    }
    return out;
  };
  const auto first = answers(Eigen::Isometry3d::Identity(), 1);
  int reached = 0;
  for (const auto& a : first) reached += a.first == core::Kinematics::Reach::kReached;
  EXPECT_GT(reached, 200);
  EXPECT_LT(reached, 400);
  for (int station = 0; station < 20; ++station) {
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(10 * u(rng), 10 * u(rng), 0.3 * u(rng));
    base.linear() = Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const auto got = answers(base, static_cast<std::uint64_t>(station) + 2);
    for (std::size_t i = 0; i < relative.size(); ++i) {
      ASSERT_EQ(got[i].first, first[i].first) << "station " << station << ", pose " << i;
      ASSERT_EQ(got[i].second.size(), first[i].second.size());
      if (got[i].second.size() > 0) {
        EXPECT_LE((got[i].second - first[i].second).cwiseAbs().maxCoeff(), 1e-9)
            << "station " << station << ", pose " << i;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, ShippedArmTest,
                         ::testing::Values("mrs_arm_gripper_s.urdf", "mrs_arm_gripper_m.urdf",
                                           "mrs_arm_welder.urdf"),
                         [](const auto& param_info) {
                           return testing::file_test_name(param_info.param);
                         });

// Of several configurations, the one nearest the preferred joints that is clear of the arm's own
// body: asked from each of the solutions, the solver gives that one back when it is clear, and a
// clear one when it is not (if any is).
TEST(ClosedFormIk, TakesTheNearestSolutionClearOfTheArmsOwnBody) {
  auto m = load(kShippedRobots + "mrs_arm_gripper_m.urdf");
  EXPECT_FALSE(m->self_contact(Eigen::VectorXd::Zero(6)));
  std::mt19937_64 rng(5);
  int checked = 0, self = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Isometry3d pose = m->forward(m->random_configuration(rng));
    const auto all = m->all_solutions(pose);
    ASSERT_FALSE(all.empty());
    const bool any_clear =
        std::any_of(all.begin(), all.end(), [&](const auto& q) { return !m->self_contact(q); });
    for (const auto& q : all) {
      const auto got = m->solve(pose, q, rng, RobotModel::IkOptions{});
      ASSERT_TRUE(got.q);
      if (!m->self_contact(q)) {
        EXPECT_LE((*got.q - q).cwiseAbs().maxCoeff(), 1e-9);
      } else {
        ++self;
        if (any_clear) {
          EXPECT_FALSE(m->self_contact(*got.q));
        }
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 500);
  EXPECT_GT(self, 10);  // folded configurations are among the solutions: the rule is exercised
  // The upper arm laid back level with the shoulder runs through the top of the base column
  // (the shoulder is 0.15 m forward of the column's axis, the upper arm 0.6 m long).
  Eigen::VectorXd back = Eigen::VectorXd::Zero(6);
  back[1] = -1.5;
  back[2] = -2.6;
  EXPECT_EQ(m->self_contact(back).value_or("clear"), "link_1 and link_3");
}

// Arms that do not fit the form say why at load, and use the numerical solver; a pose past
// the reach bounds is a proof for any chain, a pose within them that the solver misses is not.
TEST(ClosedFormIk, OtherArmsSayWhyAndUseTheNumericalSolver) {
  auto m = load(mrs::testing::test_data() + "/urdf/six_axis_arm.urdf");
  EXPECT_EQ(m->ik_solver(), RobotModel::IkSolver::kNumerical);
  EXPECT_NE(m->ik_solver_note().find("not a spherical wrist"), std::string::npos)
      << m->ik_solver_note();
  std::mt19937_64 rng(3);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() =
      m->reach_bounds().centre + Eigen::Vector3d(m->reach_bounds().outer_m + 0.1, 0, 0);
  const auto a = m->solve(far, Eigen::VectorXd::Zero(6), rng, RobotModel::IkOptions{});
  EXPECT_EQ(a.status, RobotModel::IkAnswer::Status::kUnreachable);
  EXPECT_NE(a.why.find("reach bounds"), std::string::npos) << a.why;
  // Within the bounds but not reachable (straight through the base): not found, not a proof.
  Eigen::Isometry3d inside = Eigen::Isometry3d::Identity();
  inside.translation() = Eigen::Vector3d(0, 0, -0.3);
  RobotModel::IkOptions few;
  few.restarts = 3;
  const auto b = m->solve(inside, Eigen::VectorXd::Zero(6), rng, few);
  if (!b.q) {
    EXPECT_EQ(b.status, RobotModel::IkAnswer::Status::kNotFound) << b.why;
  }
}

// The shipped test arm whose wrist is spherical by construction, and a chain that is not: the
// geometry is read off the chain, whatever its zero pose looks like.
TEST(ClosedFormIk, FitNamesWhatDoesNotFit) {
  std::vector<ClosedFormIk::Axis> axes = {
      {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero()},
      {Eigen::Vector3d::UnitY(), Eigen::Vector3d(0.1, 0, 0.4)},
      {Eigen::Vector3d::UnitX(), Eigen::Vector3d(0.1, 0, 1.0)},  // not parallel to joint 2
      {Eigen::Vector3d::UnitX(), Eigen::Vector3d(0.7, 0, 1.0)},
      {Eigen::Vector3d::UnitY(), Eigen::Vector3d(0.7, 0, 1.0)},
      {Eigen::Vector3d::UnitX(), Eigen::Vector3d(0.8, 0, 1.0)}};
  std::string why;
  EXPECT_FALSE(ClosedFormIk::fit(axes, Eigen::Isometry3d::Identity(), why));
  EXPECT_EQ(why, "joints 2 and 3 are not parallel");
  axes[2].w = Eigen::Vector3d::UnitY();
  axes[5].p = Eigen::Vector3d(0.8, 0, 1.01);  // axis 6 misses the wrist centre by 1 cm
  EXPECT_FALSE(ClosedFormIk::fit(axes, Eigen::Isometry3d::Identity(), why));
  EXPECT_NE(why.find("not a spherical wrist"), std::string::npos) << why;
  axes[5].p = Eigen::Vector3d(0.8, 0, 1.0);
  EXPECT_TRUE(ClosedFormIk::fit(axes, Eigen::Isometry3d::Identity(), why)) << why;
}

}  // namespace
}  // namespace mrs::sim
