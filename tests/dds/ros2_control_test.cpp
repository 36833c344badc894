// Robots driven through ros2_control (docs/ros2.md): each `mrs robot --controller ros2_control`
// driver sends its moves as JointTrajectory messages to a fake ros2_control robot
// (tests/dds/fake_ros2_control.cpp: a process written to the joint_trajectory_controller's
// documented behaviour, nothing of MRS in it) and follows the robot's joint states.
//
//   - the case study behind three fake robots (one of them lagging) completes with the
//     in-process run's plans, every step done, the parts where the in-process run leaves them
//     within what the goal tolerance allows, and each robot took a trajectory per move and a
//     gripper or torch command per grasp, release and weld;
//   - a joint that stalls fails its step, naming the joint and its error, and the session
//     repairs the task or asks the operator as for any failed step;
//   - a driver is there for a session only once its robot's joint states come;
//   - a robot whose controller goes away (its process killed) makes the robot unavailable: its
//     driver stops asserting its liveliness, and the session's lease decides; when its joint
//     states come again, the session takes it back.
//
// Loopback only, a DDS domain of the test's own; every process is stopped by the test.

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "mrs/dds/cyclone_link.hpp"
#include "mrs/dds/driver.hpp"
#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"
#include "over_dds.hpp"
#include "processes.hpp"
#include "support/case_study_operator.hpp"

namespace mrs::session {
namespace {

using mrs::testing::case_study;
using mrs::testing::DriverProcesses;

const std::vector<std::string> kRos2ControlDriverArgs = {
    "--lease-ms", std::to_string(mrs::testing::kProcessLeaseMs), "--controller", "ros2_control"};

/// Fake ros2_control robots, one process each, on `domain`: robot R in namespace /R, its joints
/// the URDF's, standing at the scenario's home.
class FakeRobots {
 public:
  explicit FakeRobots(std::uint32_t domain)
      : domain_(domain),
        dir_(std::filesystem::temp_directory_path() /
             ("mrs-fake-ros2-control-" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir_);
  }
  ~FakeRobots() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  FakeRobots(const FakeRobots&) = delete;
  FakeRobots& operator=(const FakeRobots&) = delete;

  bool start(const std::string& robot, const std::vector<std::string>& extra = {}) {
    const auto& s = case_study();
    std::string joints, home;
    for (const auto& n : dds::joint_names(*s.robot_models.at(robot)))
      joints += (joints.empty() ? "" : ",") + n;
    const Eigen::VectorXd& q = s.home.at(robot);
    for (Eigen::Index j = 0; j < q.size(); ++j) {
      std::ostringstream v;
      v.precision(17);
      v << q[j];
      home += (j == 0 ? "" : ",") + v.str();
    }
    std::vector<std::string> args = {MRS_FAKE_ROS2_CONTROL,
                                     "--domain",
                                     std::to_string(domain_),
                                     "--namespace",
                                     "/" + robot,
                                     "--joints",
                                     joints,
                                     "--initial",
                                     home,
                                     "--log",
                                     log_path(robot)};
    args.insert(args.end(), extra.begin(), extra.end());
    return processes_.start(robot, std::move(args));
  }
  /// Kills `robot`'s controller at once: no goodbye on the network.
  void kill(const std::string& robot) { processes_.kill(robot); }
  /// The lines the robot logged: each trajectory and command it took.
  std::vector<std::string> log(const std::string& robot) const {
    std::ifstream in(log_path(robot));
    std::vector<std::string> out;
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  }

 private:
  std::string log_path(const std::string& robot) const {
    return (dir_ / (robot + ".log")).string();
  }
  std::uint32_t domain_;
  std::filesystem::path dir_;
  mrs::testing::NamedProcesses processes_;
};

using mrs::testing::over_dds;

/// How many of `run`'s executed steps of `robot` are of `kind`.
std::size_t steps_of(const RunResult& run, const std::string& robot, core::StepKind kind) {
  std::size_t n = 0;
  for (const auto& t : run.tasks) {
    if (!t.execution) continue;
    for (const auto& e : t.execution->steps) {
      for (const auto& s : t.plan.steps) {
        if (s.id == e.id && e.robot == robot && s.primitive.kind == kind && e.outcome.ok) ++n;
      }
    }
  }
  return n;
}

std::size_t lines_with(const std::vector<std::string>& log, const std::string& text) {
  return static_cast<std::size_t>(std::count_if(
      log.begin(), log.end(), [&](const auto& l) { return l.find(text) != std::string::npos; }));
}

TEST(DdsRos2ControlTest, TheCaseStudyBehindThreeFakeRos2ControlRobotsCompletes) {
  DriverProcesses drivers(case_study().file, kRos2ControlDriverArgs);
  FakeRobots robots(drivers.domain());
  // robot_1's arm follows its commands 0.2 s late, within the goal time of 0.5 s.
  for (const auto& r : mrs::testing::kCaseStudyRobots) {
    ASSERT_TRUE(robots.start(
        r, r == "robot_1" ? std::vector<std::string>{"--lag", "0.2"} : std::vector<std::string>{}));
    ASSERT_TRUE(drivers.start(r));
  }
  RunOptions local;
  local.threads = 2;
  const auto in_process = run(case_study(), local);
  ASSERT_TRUE(in_process) << in_process.error().message;
  const auto r = run(case_study(), over_dds(drivers.domain()));
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(exit_code(*r), 0) << summary_text(*r);
  // The in-process run's plans, every step done.
  ASSERT_EQ(r->tasks.size(), in_process->tasks.size()) << summary_text(*r);
  for (std::size_t i = 0; i < r->tasks.size(); ++i) {
    const auto& x = in_process->tasks[i].plan.steps;
    const auto& y = r->tasks[i].plan.steps;
    ASSERT_EQ(x.size(), y.size()) << "task " << i + 1;
    for (std::size_t k = 0; k < x.size(); ++k) {
      EXPECT_EQ(x[k].id, y[k].id);
      EXPECT_EQ(x[k].robot, y[k].robot) << x[k].id;
      EXPECT_EQ(x[k].primitive.kind, y[k].primitive.kind) << x[k].id;
      EXPECT_EQ(x[k].primitive.object, y[k].primitive.object) << x[k].id;
    }
    ASSERT_TRUE(r->tasks[i].execution);
    for (const auto& e : r->tasks[i].execution->steps)
      EXPECT_TRUE(e.outcome.ok) << e.id << ": " << e.outcome.reason;
  }
  // The parts where the in-process run leaves them: each arm ends its moves within 0.01 rad
  // of its goals, which moves a part by a few millimetres at the arms' reach.
  ASSERT_EQ(r->objects.size(), in_process->objects.size());
  for (std::size_t i = 0; i < r->objects.size(); ++i) {
    EXPECT_EQ(r->objects[i].state, in_process->objects[i].state) << r->objects[i].id;
    EXPECT_LT((r->objects[i].solid - in_process->objects[i].solid).norm(), 0.02)
        << r->objects[i].id;
  }
  EXPECT_EQ(r->composites, in_process->composites);
  // Each robot took a trajectory per move, and its gripper or torch a command per primitive.
  for (const auto& robot : mrs::testing::kCaseStudyRobots) {
    const auto log = robots.log(robot);
    EXPECT_EQ(lines_with(log, "rejected"), 0u) << robot;
    EXPECT_GE(lines_with(log, "trajectory "), steps_of(*r, robot, core::StepKind::kMoveTo))
        << robot;
    EXPECT_EQ(lines_with(log, "command gripper_controller/commands 1.0"),
              steps_of(*r, robot, core::StepKind::kGrasp))
        << robot;
    EXPECT_EQ(lines_with(log, "command gripper_controller/commands 0.0"),
              steps_of(*r, robot, core::StepKind::kRelease))
        << robot;
    EXPECT_EQ(lines_with(log, "command torch_controller/commands 1.0"),
              steps_of(*r, robot, core::StepKind::kWeld))
        << robot;
  }
  EXPECT_GT(steps_of(*r, "robot_3", core::StepKind::kWeld), 0u);
}

/// The session's messages of a run, as the operators get them.
struct Heard {
  void operator()(const nlohmann::json& j) {
    std::lock_guard lock(mu);
    messages.push_back(j);
    if (on_message) on_message(j);
  }
  std::vector<nlohmann::json> of(const std::string& type) {
    std::lock_guard lock(mu);
    std::vector<nlohmann::json> out;
    for (const auto& m : messages) {
      if (m.value("type", "") == type) out.push_back(m);
    }
    return out;
  }
  std::mutex mu;
  std::vector<nlohmann::json> messages;
  std::function<void(const nlohmann::json&)> on_message;
};

TEST(DdsRos2ControlTest, AStalledJointFailsItsStepNamingTheJointAndTheSessionRepairsOrAsks) {
  DriverProcesses drivers(case_study().file, kRos2ControlDriverArgs);
  FakeRobots robots(drivers.domain());
  const auto joint = dds::joint_names(*case_study().robot_models.at("robot_2"))[0];
  for (const auto& r : mrs::testing::kCaseStudyRobots) {
    ASSERT_TRUE(robots.start(r, r == "robot_2" ? std::vector<std::string>{"--stall", joint}
                                               : std::vector<std::string>{}));
    ASSERT_TRUE(drivers.start(r));
  }
  Heard heard;
  auto o = over_dds(drivers.domain());
  o.output = [&](const nlohmann::json& j) { heard(j); };
  const auto r = run(case_study(), o);
  ASSERT_TRUE(r) << r.error().message;
  // robot_2's move failed, naming the stalled joint, its position and its error.
  std::string reason;
  for (const auto& s : heard.of("step")) {
    if (s.value("robot", "") == "robot_2" && !s.value("ok", true)) reason = s.value("reason", "");
  }
  ASSERT_FALSE(reason.empty()) << summary_text(*r);
  EXPECT_NE(reason.find("move_to by robot_2"), std::string::npos) << reason;
  EXPECT_NE(reason.find("/robot_2/joint_trajectory_controller did not bring the arm to its goal"),
            std::string::npos)
      << reason;
  EXPECT_NE(reason.find(joint + " is at "), std::string::npos) << reason;
  // As for any failed step: the task planned again, or the operator asked.
  bool replanned = false;
  for (const auto& t : r->tasks) replanned |= t.attempt >= 2;
  EXPECT_TRUE(replanned || !r->requests.empty()) << summary_text(*r);
}

TEST(DdsRos2ControlTest, ADriverWhoseRobotSendsNoJointStateIsNotThereForASession) {
  DriverProcesses drivers(case_study().file, kRos2ControlDriverArgs);
  ASSERT_TRUE(drivers.start("robot_2"));  // and no robot behind it
  auto o = over_dds(drivers.domain());
  o.driver_wait = std::chrono::seconds(3);
  const auto r = run(case_study(), o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("no driver for robot_1, robot_2, robot_3 within 3 s"),
            std::string::npos)
      << r.error().message;
}

TEST(DdsRos2ControlTest, ARobotWhoseControllerGoesAwayIsUnavailableByItsDriversLease) {
  DriverProcesses drivers(case_study().file, kRos2ControlDriverArgs);
  FakeRobots robots(drivers.domain());
  for (const auto& r : mrs::testing::kCaseStudyRobots) {
    ASSERT_TRUE(robots.start(r));
    ASSERT_TRUE(drivers.start(r));
  }
  Heard heard;
  std::atomic<bool> killed{false}, restarted{false};
  // robot_2's controller goes away as robot_2's first step is done; once the session has seen
  // robot_2 gone, it comes back (at its home: a controller restarted).
  heard.on_message = [&](const nlohmann::json& j) {
    if (j.value("type", "") == "step" && j.value("robot", "") == "robot_2" &&
        j.value("ok", false) && !killed.exchange(true))
      robots.kill("robot_2");
    if (j.value("type", "") == "driver" && !j.value("alive", true) && !restarted.exchange(true))
      robots.start("robot_2");
  };
  auto o = over_dds(drivers.domain());
  o.output = [&](const nlohmann::json& j) { heard(j); };
  const auto r = run(case_study(), o);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_TRUE(killed.load());
  const auto gone = heard.of("driver");
  ASSERT_FALSE(gone.empty()) << summary_text(*r);
  EXPECT_EQ(gone[0]["robot"], "robot_2");
  EXPECT_EQ(gone[0]["alive"], false);
  EXPECT_NE(gone[0].value("reason", "").find("liveliness lapsed"), std::string::npos)
      << gone[0].dump();
  // The driver itself is still there: it is the robot that went away. With the robot's joint
  // states back, the session takes robot_2 back.
  EXPECT_TRUE(drivers.running("robot_2"));
  ASSERT_GE(gone.size(), 2u) << summary_text(*r);
  EXPECT_EQ(gone[1]["robot"], "robot_2");
  EXPECT_EQ(gone[1]["alive"], true) << gone[1].dump();
  // The session took robot_2 out: a step of robot_2's failed naming it, or none was under way
  // and the task was planned without it; either way nothing is unaccounted.
  const auto b = balance(*r);
  EXPECT_EQ(b.tasks_unaccounted, 0) << summary_text(*r);
  EXPECT_EQ(b.events_unaccounted, 0) << summary_text(*r);
  bool named = false;
  for (const auto& s : heard.of("step")) {
    named |= s.value("robot", "") == "robot_2" && !s.value("ok", true) &&
             s.value("reason", "").find("robot_2 became unavailable") != std::string::npos;
  }
  for (const auto& q : r->requests) named |= q.message.find("robot_2") != std::string::npos;
  EXPECT_TRUE(named) << summary_text(*r);
}

}  // namespace
}  // namespace mrs::session
