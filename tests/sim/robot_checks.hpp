#pragma once

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "mrs/sim/robot_model.hpp"

namespace mrs::sim::testing {

/// The arm at `path` loads, and IK finds a configuration for at least 95% of random reachable
/// targets: sample joint values, take their forward kinematics as the target, solve from another
/// random configuration, and check the answer's pose within 1 mm and 0.01 rad.
inline void expect_loads_and_solves_ik(const std::string& path) {
  auto robot = RobotModel::load(path);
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
  EXPECT_GE(solved, 95) << path;
}

/// A test name from a file path: its stem with every other character made '_'.
inline std::string file_test_name(const std::string& path) {
  const auto slash = path.rfind('/');
  std::string n = path.substr(slash + 1, path.rfind('.') - slash - 1);
  for (auto& c : n) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return n;
}

}  // namespace mrs::sim::testing
