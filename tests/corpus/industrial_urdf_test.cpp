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
