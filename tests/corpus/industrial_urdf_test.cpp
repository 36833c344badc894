// Corpus: the industrial vendors' URDFs load unchanged, and IK solves random reachable targets.

#include <gtest/gtest.h>

#include "sim/robot_checks.hpp"
#include "test_data.hpp"

namespace mrs::sim {
namespace {

class IndustrialRobotTest : public ::testing::TestWithParam<std::string> {};

TEST_P(IndustrialRobotTest, LoadsAndSolvesInverseKinematicsForReachableTargets) {
  MRS_REQUIRE_CORPUS();
  testing::expect_loads_and_solves_ik(mrs::testing::shared_data() + "/urdf/" + GetParam());
}

// Through the planner's path with the case study's tool centre point mounted: the arms of the
// closed form find all of 10,000 poses over their whole joint ranges and 200 with the tool
// pointing down, reproduced to 1e-6 m and rad; the others (UR, iiwa) use the numerical solver,
// report the rate found, and call none of those poses unreachable.
TEST_P(IndustrialRobotTest, InverseKinematicsThroughThePlannersPathIsComplete) {
  MRS_REQUIRE_CORPUS();
  const Eigen::Isometry3d tcp = testing::industrial_tcp();
  testing::expect_complete_ik(mrs::testing::shared_data() + "/urdf/" + GetParam(), &tcp, 10000,
                              200);
}

// The vendors' 6-axis arms with a spherical wrist get the closed form; the others say why not.
TEST(IndustrialRobots, WhichSolverEachArmGets) {
  MRS_REQUIRE_CORPUS();
  for (const auto& [file, closed] : {std::pair{"abb_irb2400.urdf", true},
                                     {"abb_irb6640_185_280.urdf", true},
                                     {"fanuc_lrmate200ic.urdf", true},
                                     {"kuka_kr16_2.urdf", true},
                                     {"kuka_kr210l150.urdf", true},
                                     {"kuka_lbr_iiwa_14_r820.urdf", false},
                                     {"ur10_robot.urdf", false},
                                     {"ur5_robot_2015.urdf", false}}) {
    auto m = RobotModel::load(mrs::testing::shared_data() + "/urdf/" + file);
    ASSERT_TRUE(m);
    EXPECT_EQ(m->ik_solver() == RobotModel::IkSolver::kClosedForm, closed)
        << file << ": " << m->ik_solver_note();
  }
}

INSTANTIATE_TEST_SUITE_P(Urdf, IndustrialRobotTest,
                         ::testing::Values("abb_irb2400.urdf", "abb_irb6640_185_280.urdf",
                                           "fanuc_lrmate200ic.urdf", "kuka_kr16_2.urdf",
                                           "kuka_kr210l150.urdf", "kuka_lbr_iiwa_14_r820.urdf",
                                           "ur10_robot.urdf", "ur5_robot_2015.urdf"),
                         [](const auto& param_info) {
                           return testing::file_test_name(param_info.param);
                         });

}  // namespace
}  // namespace mrs::sim
