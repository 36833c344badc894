#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <string>

#include "mrs/sim/kinematics_cache.hpp"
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

/// The tool centre point the industrial case study mounts on a vendor URDF (15 cm past the
/// flange, x out of the tool: tests/corpus/industrial_case_study_test.cpp).
inline Eigen::Isometry3d industrial_tcp() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(0, 0, 0.15);
  t.linear() = Eigen::AngleAxisd(-1.5707963, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return t;
}

/// What the planner's path (a KinematicsCache with the arm at a random base pose) answers for
/// poses made by forward kinematics of random joint values over the whole joint ranges, or of
/// configurations whose tool points straight down (the planner's grip and weld poses).
struct IkSweep {
  int asked = 0, found = 0, unreachable = 0, not_found = 0;
  double worst_m = 0, worst_rad = 0;  ///< of the found configurations against the pose asked
  std::string first_false_proof;      ///< a pose made from a configuration, called unreachable
};

inline IkSweep sweep_ik(std::shared_ptr<const RobotModel> model, int poses, bool tool_down,
                        std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(3 * u(rng), 3 * u(rng), 0.2 * u(rng));
  base.linear() = Eigen::AngleAxisd(3 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  KinematicsCache cache({{"arm", {model, base, {}}}}, seed);
  IkSweep out;
  RobotModel::IkOptions numerical;  // from q alone: its answer's own pose is what is asked
  numerical.closed_form = false;
  numerical.restarts = 0;
  while (out.asked < poses) {
    Eigen::VectorXd q = model->random_configuration(rng);
    if (tool_down) {
      // The tool turned to point straight down (about its heading), and a configuration that
      // puts it there (within 1e-3 rad) found by the numerical solver from q: the pose asked
      // is that configuration's own.
      const Eigen::Isometry3d at = model->forward(q);
      const Eigen::Vector3d x_in_world = base.linear() * at.linear().col(0);
      const double heading = std::atan2(x_in_world.y(), x_in_world.x());
      Eigen::Isometry3d down = base * at;
      down.linear() = (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()))
                          .toRotationMatrix();
      const auto got = model->solve(base.inverse() * down, q, rng, numerical);
      if (!got.q) continue;
      q = *got.q;
    }
    const Eigen::Isometry3d pose = base * model->forward(q);
    ++out.asked;
    switch (cache.reach("arm", pose)) {
      case core::Kinematics::Reach::kReached: {
        ++out.found;
        const auto joints = cache.joints("arm", pose);
        if (!joints) {
          out.worst_m = 1e9;
          break;
        }
        const Eigen::Isometry3d got = base * model->forward(*joints);
        out.worst_m = std::max(out.worst_m, (got.translation() - pose.translation()).norm());
        out.worst_rad = std::max(
            out.worst_rad, Eigen::AngleAxisd(got.linear().transpose() * pose.linear()).angle());
        for (std::size_t j = 0; j < model->dof(); ++j) {
          const double v = (*joints)[static_cast<Eigen::Index>(j)];
          if (v < model->joints()[j].lower - 1e-12 || v > model->joints()[j].upper + 1e-12)
            out.worst_m = 1e9;  // outside the limits: as bad as a wrong pose
        }
        break;
      }
      case core::Kinematics::Reach::kUnreachable:
        ++out.unreachable;
        if (out.first_false_proof.empty()) out.first_false_proof = cache.why_not("arm", pose);
        break;
      case core::Kinematics::Reach::kNotFound:
        ++out.not_found;
        break;
    }
  }
  return out;
}

/// The arm at `path` (with `tcp` mounted past its tip when given), through the planner's path:
/// with the closed form, every pose is found and reproduced to 1e-6 m and 1e-6 rad; with the
/// numerical solver, no pose is called unreachable, and the rate found is printed.
inline void expect_complete_ik(const std::string& path, const Eigen::Isometry3d* tcp,
                               int uniform_poses, int down_poses) {
  auto loaded = RobotModel::load(path);
  ASSERT_TRUE(loaded) << loaded.error().to_string();
  auto model = std::make_shared<RobotModel>(std::move(*loaded));
  if (tcp) model->mount_tool("tcp", *tcp);
  const bool closed = model->ik_solver() == RobotModel::IkSolver::kClosedForm;
  std::cout << path << ": " << model->ik_solver_note() << "\n";
  int seed = 1;
  for (const auto& [kind, n] :
       {std::pair{"uniform", uniform_poses}, std::pair{"tool down", down_poses}}) {
    const IkSweep s =
        sweep_ik(model, closed ? n : n / 10, std::string(kind) == "tool down", seed++);
    std::cout << "  " << kind << ": " << s.found << " of " << s.asked << " found, " << s.not_found
              << " not found, " << s.unreachable << " called unreachable; worst " << s.worst_m
              << " m, " << s.worst_rad << " rad\n";
    EXPECT_EQ(s.unreachable, 0) << path << " (" << kind << "): " << s.first_false_proof;
    if (closed) {
      EXPECT_EQ(s.found, s.asked) << path << " (" << kind << ")";
      EXPECT_LE(s.worst_m, 1e-6) << path << " (" << kind << ")";
      EXPECT_LE(s.worst_rad, 1e-6) << path << " (" << kind << ")";
    } else {
      EXPECT_LE(s.worst_m, 1e-4) << path << " (" << kind << ")";
    }
  }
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
