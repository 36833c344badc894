// The ros2_control controller (mrs/dds/ros2_control.hpp) on its own, on a clock of the test's:
// the trajectory it sends is the simulation's motion within every joint's velocity limit (on
// the test data's arm and the real robots of the corpus), a move is done only at the
// trajectory's end with every joint within the goal tolerance, a stalled joint fails the step
// by name after the goal time, no joint state means no progress, and the gripper and the torch
// get their commands.

#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <vector>

#include "mrs/dds/ros2_control.hpp"
#include "test_data.hpp"

namespace mrs::dds {
namespace {

class Port final : public Ros2ControlPort {
 public:
  void send(const JointTrajectory& t) override { trajectories.push_back(t); }
  void command(const std::string& topic, const std::vector<double>& values) override {
    commands.emplace_back(topic, values);
  }
  std::vector<JointTrajectory> trajectories;
  std::vector<std::pair<std::string, std::vector<double>>> commands;
};

class ReportRecorder final : public DriverLink {
 public:
  void attach(Handlers /*handlers*/) override {}
  void report(const sim::DriveReport& r) override { reports.push_back(r); }
  void joint_state(double /*stamp_s*/, const std::vector<std::string>& /*joints*/,
                   const Eigen::VectorXd& /*q*/) override {}
  std::vector<sim::DriveReport> reports;
};

std::shared_ptr<const sim::RobotModel> load(const std::string& path) {
  auto m = sim::RobotModel::load(path);
  EXPECT_TRUE(m) << (m ? "" : m.error().to_string());
  return m ? std::make_shared<const sim::RobotModel>(std::move(*m)) : nullptr;
}
std::shared_ptr<const sim::RobotModel> test_arm() {
  return load(mrs::testing::test_data() + "/urdf/six_axis_arm.urdf");
}

/// A random configuration within `m`'s limits (a continuous joint within one turn).
Eigen::VectorXd random_q(const sim::RobotModel& m, std::mt19937_64& rng) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(m.dof()));
  for (std::size_t j = 0; j < m.dof(); ++j) {
    const auto& l = m.joints()[j];
    const double lo = std::max(l.lower, -3.14), hi = std::min(l.upper, 3.14);
    q[static_cast<Eigen::Index>(j)] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

sim::DriveStep step(core::StepKind kind, const Eigen::VectorXd& from, const Eigen::VectorXd& goal,
                    double duration_s = 0) {
  sim::DriveStep s;
  s.id = 1;
  s.robot = "robot_1";
  s.primitive.kind = kind;
  s.primitive.duration_s = duration_s;
  s.start_s = 10.0;
  s.from = from;
  s.goal = goal;
  return s;
}

std::vector<double> values(const Eigen::VectorXd& q) { return {q.data(), q.data() + q.size()}; }

/// Checks `t` against the motion from `from` to `goal`: increasing times, the last at the
/// motion's end, positions on it, velocities within the URDF's limits and consistent with the
/// positions (a central difference), the goal reached at rest.
void expect_trajectory_of_motion(const sim::RobotModel& m, const JointTrajectory& t,
                                 const Eigen::VectorXd& from, const Eigen::VectorXd& goal) {
  const sim::Motion motion(from, goal, m);
  ASSERT_FALSE(t.points.empty());
  EXPECT_NEAR(t.points.back().time_from_start_s, motion.duration_s(), 1e-9);
  double last = 0;
  for (std::size_t k = 0; k < t.points.size(); ++k) {
    const auto& p = t.points[k];
    EXPECT_GT(p.time_from_start_s, last);
    last = p.time_from_start_s;
    ASSERT_EQ(p.positions.size(), m.dof());
    ASSERT_EQ(p.velocities.size(), m.dof());
    const Eigen::VectorXd q = motion.at(p.time_from_start_s);
    for (std::size_t j = 0; j < m.dof(); ++j) {
      EXPECT_NEAR(p.positions[j], q[static_cast<Eigen::Index>(j)], 1e-12);
      EXPECT_LE(std::abs(p.velocities[j]), m.joints()[j].max_velocity * (1 + 1e-9) + 1e-12)
          << m.joints()[j].name << " at " << p.time_from_start_s;
    }
    // The velocity is the positions' derivative: a central difference of the motion.
    const double h = 1e-6;
    const Eigen::VectorXd diff =
        (motion.at(p.time_from_start_s + h) - motion.at(p.time_from_start_s - h)) / (2 * h);
    if (k + 1 < t.points.size()) {
      for (std::size_t j = 0; j < m.dof(); ++j)
        EXPECT_NEAR(p.velocities[j], diff[static_cast<Eigen::Index>(j)], 1e-4);
    }
  }
  for (std::size_t j = 0; j < m.dof(); ++j) {
    EXPECT_NEAR(t.points.back().positions[j], goal[static_cast<Eigen::Index>(j)], 1e-12);
    EXPECT_EQ(t.points.back().velocities[j], 0.0);
  }
}

TEST(Ros2ControlControllerTest, TheTrajectoryIsTheMotionWithinEveryJointsVelocityLimit) {
  std::vector<std::shared_ptr<const sim::RobotModel>> models = {test_arm()};
  const auto corpus = mrs::testing::shared_data() + "/urdf";
  if (std::filesystem::exists(corpus)) {
    for (const auto& e : std::filesystem::directory_iterator(corpus)) {
      if (e.path().extension() == ".urdf") models.push_back(load(e.path().string()));
    }
  } else {
    std::cout << "corpus: " << corpus << " is missing; only the test data's arm is tried\n";
  }
  std::mt19937_64 rng(7);
  double clock = 0;
  for (const auto& m : models) {
    ASSERT_TRUE(m);
    Port port;
    Ros2ControlOptions o;
    o.ns = "/robot_1";
    Ros2ControlController c(m, joint_names(*m, "robot_1_"), o, port, [&] { return clock; });
    for (int i = 0; i < 20; ++i) {
      const Eigen::VectorXd from = random_q(*m, rng), goal = random_q(*m, rng);
      const auto t = c.trajectory(from, goal);
      EXPECT_EQ(t.joint_names, joint_names(*m, "robot_1_")) << m->name();
      expect_trajectory_of_motion(*m, t, from, goal);
    }
  }
}

/// A controller of `test_arm()` on the test's clock, and a driver of it.
struct Rig {
  Rig() : model(test_arm()), names(joint_names(*model)) {
    options.ns = "/robot_1";
    controller = std::make_unique<Ros2ControlController>(model, names, options, port,
                                                         [this] { return clock; });
    driver = std::make_unique<RobotDriver>("robot_1", names, *controller, link, 100);
  }
  /// The robot's joint state `q` at `t` seconds of the clock.
  void state(double t, const Eigen::VectorXd& q) {
    clock = t;
    controller->on_joint_state(names, values(q));
    driver->poll();
  }
  std::shared_ptr<const sim::RobotModel> model;
  std::vector<std::string> names;
  Ros2ControlOptions options;
  Port port;
  ReportRecorder link;
  double clock = 100;
  std::unique_ptr<Ros2ControlController> controller;
  std::unique_ptr<RobotDriver> driver;
};

TEST(Ros2ControlControllerTest, AMoveIsDoneAtTheTrajectorysEndWithEveryJointWithinTolerance) {
  Rig r;
  const auto n = static_cast<Eigen::Index>(r.model->dof());
  const Eigen::VectorXd from = Eigen::VectorXd::Zero(n), goal = Eigen::VectorXd::Constant(n, 0.4);
  const sim::Motion motion(from, goal, *r.model);
  const double total = motion.duration_s();
  r.driver->on(sim::DriveClock{1000});  // the session's clock is no bound here
  r.clock = 100;
  r.driver->on(step(core::StepKind::kMoveTo, from, goal));
  ASSERT_EQ(r.port.trajectories.size(), 1u);
  EXPECT_TRUE(r.link.reports.empty());  // no joint state yet: nothing known
  // The robot follows the trajectory; within tolerance before its end is not yet done.
  for (double t = 0.01; t < total - 1e-6; t += 0.01) r.state(100 + t, motion.at(t));
  ASSERT_FALSE(r.link.reports.empty());
  EXPECT_EQ(r.link.reports.back().status, sim::DriveReport::Status::kRunning);
  EXPECT_LE(r.link.reports.back().stamp_s, 10.0 + total);
  EXPECT_FALSE(r.controller->ending());
  r.state(100 + total + 0.004, goal);
  ASSERT_TRUE(r.controller->ending());
  const auto& done = r.link.reports.back();
  EXPECT_EQ(done.status, sim::DriveReport::Status::kDone);
  EXPECT_NEAR(done.stamp_s, 10.0 + total + 0.004, 1e-9);
  EXPECT_TRUE(done.joints.isApprox(goal));
  // The reports follow what the robot reported, on the driver's grid.
  for (const auto& rep : r.link.reports) {
    if (rep.status != sim::DriveReport::Status::kRunning) continue;
    EXPECT_LT((rep.joints - motion.at(rep.stamp_s - 10.0)).cwiseAbs().maxCoeff(), 0.05);
  }
}

TEST(Ros2ControlControllerTest, AStalledJointFailsTheStepNamingItAfterTheGoalTime) {
  Rig r;
  const auto n = static_cast<Eigen::Index>(r.model->dof());
  const Eigen::VectorXd from = Eigen::VectorXd::Zero(n), goal = Eigen::VectorXd::Constant(n, 0.3);
  const sim::Motion motion(from, goal, *r.model);
  const double total = motion.duration_s();
  r.driver->on(sim::DriveClock{1000});
  r.driver->on(step(core::StepKind::kMoveTo, from, goal));
  const auto stalled = [&](double t) {
    Eigen::VectorXd q = motion.at(t);
    q[1] = 0;  // the second joint never moves
    return q;
  };
  for (double t = 0.01; t <= total + r.options.goal_time_s - 0.01; t += 0.01)
    r.state(100 + t, stalled(t));
  EXPECT_FALSE(r.controller->ending()) << "failed before the goal time had passed";
  r.state(100 + total + r.options.goal_time_s + 0.01, stalled(total));
  const auto end = r.controller->ending();
  ASSERT_TRUE(end);
  EXPECT_TRUE(end->failed);
  const auto& failed = r.link.reports.back();
  EXPECT_EQ(failed.status, sim::DriveReport::Status::kFailed);
  EXPECT_NE(failed.reason.find("move_to by robot_1"), std::string::npos) << failed.reason;
  EXPECT_NE(failed.reason.find(r.names[1] + " is at 0.0000, -0.3000 from its goal 0.3000"),
            std::string::npos)
      << failed.reason;
  for (const auto j : {0, 2, 3, 4, 5})
    EXPECT_EQ(failed.reason.find(r.names[static_cast<std::size_t>(j)] + " is"), std::string::npos)
        << failed.reason;
  EXPECT_NE(failed.reason.find("/robot_1/joint_trajectory_controller"), std::string::npos);
}

TEST(Ros2ControlControllerTest, WithoutJointStatesTheStepDoesNotProgress) {
  Rig r;
  const auto n = static_cast<Eigen::Index>(r.model->dof());
  r.driver->on(sim::DriveClock{1000});
  r.driver->on(
      step(core::StepKind::kMoveTo, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Constant(n, 0.3)));
  r.clock = 500;  // long past the trajectory's end and its goal time
  r.driver->poll();
  EXPECT_TRUE(r.link.reports.empty());
  EXPECT_FALSE(r.controller->ending());
  EXPECT_EQ(r.controller->known_s(), 0.0);
  EXPECT_LT(r.controller->last_state_at(), 0);
}

TEST(Ros2ControlControllerTest, AJointStateIsReadByNameAndOneWithoutTheArmsJointsIsIgnored) {
  Rig r;
  std::vector<std::string> names = r.names;
  std::reverse(names.begin(), names.end());
  names.emplace_back("gripper_finger");
  std::vector<double> q;
  for (std::size_t j = 0; j < r.names.size(); ++j) q.push_back(0.1 * static_cast<double>(j));
  std::vector<double> reversed(q.rbegin(), q.rend());
  reversed.push_back(0.02);
  r.controller->on_joint_state(names, reversed);
  ASSERT_EQ(r.controller->measured().size(), static_cast<Eigen::Index>(q.size()));
  for (std::size_t j = 0; j < q.size(); ++j)
    EXPECT_DOUBLE_EQ(r.controller->measured()[static_cast<Eigen::Index>(j)], q[j]);
  r.clock = 200;
  r.controller->on_joint_state({"gripper_finger"}, {0.0});
  EXPECT_EQ(r.controller->last_state_at(), 100);
}

TEST(Ros2ControlControllerTest, TheGripperAndTheTorchGetTheirCommandsAndAStopHoldsTheArm) {
  Rig r;
  const auto n = static_cast<Eigen::Index>(r.model->dof());
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(n, 0.2);
  r.driver->on(sim::DriveClock{1000});
  r.state(100, q);
  r.driver->on(step(core::StepKind::kGrasp, q, Eigen::VectorXd()));
  ASSERT_EQ(r.port.commands.size(), 1u);
  EXPECT_EQ(r.port.commands[0].first, "/robot_1/gripper_controller/commands");
  EXPECT_EQ(r.port.commands[0].second, std::vector<double>{1.0});
  r.state(100 + r.options.gripper_s / 2, q);
  EXPECT_FALSE(r.controller->ending());
  r.state(100 + r.options.gripper_s + 0.01, q);
  ASSERT_TRUE(r.controller->ending());
  EXPECT_DOUBLE_EQ(r.controller->ending()->at_s, r.options.gripper_s);
  EXPECT_EQ(r.link.reports.back().status, sim::DriveReport::Status::kDone);
  EXPECT_NEAR(r.link.reports.back().stamp_s, 10.0 + r.options.gripper_s, 1e-12);
  // A weld: the torch on, and off at its end; a stop in the middle of one turns it off too.
  r.driver->on(step(core::StepKind::kWeld, q, Eigen::VectorXd(), 2.0));
  EXPECT_EQ(r.port.commands.back().first, "/robot_1/torch_controller/commands");
  EXPECT_EQ(r.port.commands.back().second, std::vector<double>{1.0});
  r.state(102.6, q);
  EXPECT_EQ(r.port.commands.back().second, std::vector<double>{0.0});
  EXPECT_EQ(r.link.reports.back().status, sim::DriveReport::Status::kDone);
  r.driver->on(step(core::StepKind::kWeld, q, Eigen::VectorXd(), 2.0));
  r.state(103, q);
  r.driver->on(sim::DriveStop{1, "robot_1", 11.0, q});
  EXPECT_EQ(r.port.commands.back().first, "/robot_1/torch_controller/commands");
  EXPECT_EQ(r.port.commands.back().second, std::vector<double>{0.0});
  ASSERT_FALSE(r.port.trajectories.empty());
  const auto& hold = r.port.trajectories.back();
  ASSERT_EQ(hold.points.size(), 1u);
  EXPECT_EQ(hold.points[0].positions, values(q));
}

TEST(Ros2ControlControllerTest, TheControllerSpecNamesTheNamespaceAndTheController) {
  auto d = Ros2ControlOptions::parse("ros2_control", "robot_2");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->ns, "/robot_2");
  EXPECT_EQ(d->under_ns(d->controller), "/robot_2/joint_trajectory_controller");
  EXPECT_EQ(d->under_ns(d->joint_states), "/robot_2/joint_states");
  auto c = Ros2ControlOptions::parse("ros2_control:/cell/left/arm_controller", "robot_2");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->ns, "/cell/left");
  EXPECT_EQ(c->controller, "arm_controller");
  EXPECT_EQ(c->under_ns("/gripper/commands"), "/gripper/commands");
  auto top = Ros2ControlOptions::parse("ros2_control:arm_controller", "robot_2");
  ASSERT_TRUE(top);
  EXPECT_EQ(top->under_ns(top->joint_states), "/joint_states");
  EXPECT_FALSE(Ros2ControlOptions::parse("ros2_control", "robot-2"))
      << "a robot id that is no ROS 2 namespace needs one given";
  for (const auto* name : {"/robot_2/gripper_controller/commands", "gripper/commands", "_g"})
    EXPECT_TRUE(Ros2ControlOptions::valid_name(name)) << name;
  for (const auto* name : {"", "/", "a b", "x/", "2x", "a//b", "a-b"})
    EXPECT_FALSE(Ros2ControlOptions::valid_name(name)) << name;
  for (const auto* bad : {"ros2", "ros2_controller", "ros2_control:/a//b", "ros2_control:/a/b-c",
                          "ros2_control:/a/", "ros2_control:", "ros2_control:/robot-2/jtc",
                          "ros2_control:/a b/c", "ros2_control:/1robot/jtc"}) {
    const auto r = Ros2ControlOptions::parse(bad, "robot_2");
    EXPECT_FALSE(r) << bad;
    if (!r) {
      EXPECT_NE(r.error().message.find("--controller"), std::string::npos);
    }
  }
}

}  // namespace
}  // namespace mrs::dds
