// A robot's driver (mrs/dds/driver.hpp) on its own: the clock bounds how far it runs, reports
// come at the rate's grid of simulated time, a stop puts the arm where the twin says.

#include <gtest/gtest.h>

#include <vector>

#include "mrs/dds/driver.hpp"
#include "test_data.hpp"

namespace mrs::dds {
namespace {

class Recorder final : public DriverLink {
 public:
  void attach(Handlers /*handlers*/) override {}
  void report(const sim::DriveReport& r) override { reports.push_back(r); }
  void joint_state(double stamp_s, const std::vector<std::string>& joints,
                   const Eigen::VectorXd& q) override {
    states.push_back({stamp_s, q});
    names = joints;
  }
  std::vector<sim::DriveReport> reports;
  std::vector<std::pair<double, Eigen::VectorXd>> states;
  std::vector<std::string> names;
};

std::shared_ptr<const sim::RobotModel> arm() {
  auto m = sim::RobotModel::load(mrs::testing::test_data() + "/urdf/six_axis_arm.urdf");
  EXPECT_TRUE(m) << (m ? "" : m.error().to_string());
  return std::make_shared<const sim::RobotModel>(std::move(*m));
}

sim::DriveStep move(std::uint64_t id, double start_s, const Eigen::VectorXd& from,
                    const Eigen::VectorXd& goal) {
  sim::DriveStep s;
  s.id = id;
  s.robot = "robot_1";
  s.primitive.kind = core::StepKind::kMoveTo;
  s.start_s = start_s;
  s.from = from;
  s.goal = goal;
  return s;
}

TEST(DriverTest, AMoveRunsUpToTheClockAndEndsWhereTheMotionEnds) {
  const auto model = arm();
  SimulatedController controller(model);
  Recorder link;
  RobotDriver driver("robot_1", joint_names(*model), controller, link, 100);
  const auto n = static_cast<Eigen::Index>(model->dof());
  const Eigen::VectorXd from = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd goal = Eigen::VectorXd::Constant(n, 0.5);
  const sim::Motion expected(from, goal, *model);
  driver.on(move(1, 2.0, from, goal));
  EXPECT_TRUE(link.reports.empty());  // no clock yet: it has not begun
  driver.on(sim::DriveClock{2.055});
  ASSERT_EQ(link.reports.size(), 6u);  // 2.01 ... 2.05, then the clock's 2.055
  EXPECT_NEAR(link.reports[0].stamp_s, 2.01, 1e-12);
  EXPECT_NEAR(link.reports.back().stamp_s, 2.055, 1e-12);
  EXPECT_TRUE(link.reports.back().joints.isApprox(expected.at(0.055)));
  for (const auto& r : link.reports) EXPECT_EQ(r.status, sim::DriveReport::Status::kRunning);
  driver.on(sim::DriveClock{1000});
  ASSERT_FALSE(link.reports.empty());
  const auto& end = link.reports.back();
  EXPECT_EQ(end.status, sim::DriveReport::Status::kDone);
  EXPECT_DOUBLE_EQ(end.stamp_s, 2.0 + expected.duration_s());
  EXPECT_TRUE(end.joints.isApprox(goal));
  EXPECT_EQ(link.names, joint_names(*model));
  EXPECT_EQ(link.states.size(), link.reports.size());  // a joint state with every report
}

TEST(DriverTest, AGoalOutsideTheJointLimitsIsRefusedAndAStopIsWhereTheTwinSays) {
  const auto model = arm();
  SimulatedController controller(model);
  Recorder link;
  RobotDriver driver("robot_1", joint_names(*model), controller, link);
  const auto n = static_cast<Eigen::Index>(model->dof());
  driver.on(move(1, 0, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Constant(n, 100.0)));
  ASSERT_EQ(link.reports.size(), 1u);
  EXPECT_EQ(link.reports[0].status, sim::DriveReport::Status::kFailed);
  EXPECT_NE(link.reports[0].reason.find("outside its limits"), std::string::npos)
      << link.reports[0].reason;

  driver.on(move(2, 0, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Constant(n, 0.5)));
  driver.on(sim::DriveClock{0.1});
  const Eigen::VectorXd there = Eigen::VectorXd::Constant(n, 0.01);
  driver.on(sim::DriveStop{2, "robot_1", 0.05, there});
  const auto reported = link.reports.size();
  driver.on(sim::DriveClock{10});
  EXPECT_EQ(link.reports.size(), reported);  // stopped: nothing more
  EXPECT_TRUE(link.states.back().second.isApprox(there));
  // The next step starts where the twin's arm is.
  driver.on(move(3, 10, there, there));
  EXPECT_EQ(link.reports.back().status, sim::DriveReport::Status::kDone);
  EXPECT_TRUE(link.reports.back().joints.isApprox(there));
}

TEST(DriverTest, TheLastJointStateIsPublishedAgainOnlyOnceThereIsOne) {
  const auto model = arm();
  SimulatedController controller(model);
  Recorder link;
  RobotDriver driver("robot_1", joint_names(*model), controller, link);
  driver.republish_state();
  EXPECT_TRUE(link.states.empty());  // the arm is not known before the first step
  const auto n = static_cast<Eigen::Index>(model->dof());
  const Eigen::VectorXd goal = Eigen::VectorXd::Constant(n, 0.2);
  driver.on(move(1, 0, Eigen::VectorXd::Zero(n), goal));
  driver.on(sim::DriveClock{100});
  const auto last = link.states.back();
  driver.republish_state();
  ASSERT_EQ(link.states.size(), link.reports.size() + 1);
  EXPECT_DOUBLE_EQ(link.states.back().first, last.first);
  EXPECT_TRUE(link.states.back().second.isApprox(goal));
}

TEST(DriverTest, AnArmStartedAtHomeIsPublishedBeforeAnyStep) {
  const auto model = arm();
  SimulatedController controller(model);
  Recorder link;
  RobotDriver driver("robot_1", joint_names(*model), controller, link);
  const Eigen::VectorXd home = Eigen::VectorXd::LinSpaced(model->dof(), 0.1, 0.6);
  driver.start_at(home);
  driver.republish_state();
  driver.republish_state();
  ASSERT_EQ(link.states.size(), 2u);
  EXPECT_DOUBLE_EQ(link.states.back().first, 0.0);
  EXPECT_TRUE(link.states.back().second.isApprox(home));
  EXPECT_TRUE(link.reports.empty());  // a state, not a report of a step
}

TEST(DriverTest, AJointPrefixNamesEachRobotsJointsApart) {
  const auto model = arm();
  EXPECT_EQ(joint_prefix("{robot}_", "robot_1"), "robot_1_");
  EXPECT_EQ(joint_prefix("left_", "robot_1"), "left_");
  EXPECT_EQ(joint_prefix("{robot}/{robot}.", "r2"), "r2/r2.");
  EXPECT_EQ(joint_prefix("", "robot_1"), "");
  const auto plain = joint_names(*model);
  const auto named = joint_names(*model, joint_prefix("{robot}_", "robot_2"));
  ASSERT_EQ(plain.size(), named.size());
  for (std::size_t i = 0; i < plain.size(); ++i) EXPECT_EQ(named[i], "robot_2_" + plain[i]);
}

}  // namespace
}  // namespace mrs::dds
