// Faults during a run (issue "scale, stress and faults", first part): a robot that becomes
// unavailable fails its steps, the task is planned again from the state the failure left, and
// the run ends, with the operator asked and the reason named when no robot can take over.

#include <gtest/gtest.h>

#include <algorithm>

#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"
#include "support/case_study.hpp"

namespace mrs::session {
namespace {

config::Scenario with_fault(config::FaultEvent f) {
  return testing::case_study_with([&](config::Scenario& s) { s.faults.push_back(f); });
}

config::Scenario with_fault(double time_s, const std::string& robot) {
  config::FaultEvent f;
  f.time_s = time_s;
  f.robot = robot;
  return with_fault(f);
}

RunResult run_seed(const config::Scenario& s, std::uint64_t seed) {
  RunOptions o;
  o.deterministic = true;
  o.seed = seed;
  auto r = run(s, o);
  EXPECT_TRUE(r) << r.error().message;
  return r ? std::move(*r) : RunResult{};
}

const ObjectState* object(const RunResult& r, const std::string& id) {
  auto it = std::find_if(r.objects.begin(), r.objects.end(),
                         [&](const ObjectState& o) { return o.id == id; });
  return it == r.objects.end() ? nullptr : &*it;
}

// Seeds of the deterministic runtime's delivery order (and of physics and IK) for the tests
// the issue names.
constexpr std::uint64_t kSeeds = 12;

TEST(FaultTest, TheWelderLostBeforeTheWeldNeedsTheOperatorNamingIt) {
  const auto s = with_fault(5.0, "robot_3");  // the weld starts at about 9 s
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const auto result = run_seed(s, seed);
    const auto* r = &result;
    ASSERT_EQ(r->tasks.size(), 2u) << "seed " << seed;  // the weld, then its repair
    const auto& first = r->tasks[0];
    ASSERT_TRUE(first.execution);
    EXPECT_FALSE(first.execution->ok);
    EXPECT_NE(first.execution->failure.find("robot_3 is unavailable"), std::string::npos)
        << first.execution->failure;
    const auto& repair = r->tasks[1];
    EXPECT_EQ(repair.attempt, 2);
    ASSERT_EQ(repair.plan.status, planner::Plan::Status::kNeedsUser);
    EXPECT_EQ(repair.plan.user_request->constraint, "IsAgentAvailable");
    const auto& objs = repair.plan.user_request->objects;
    EXPECT_NE(std::find(objs.begin(), objs.end(), "robot_3"), objs.end());
    // The parts were brought and are still held; nothing was welded; the run ended (no step
    // left waiting: every step that started has an outcome).
    EXPECT_EQ(object(*r, "metal_part_1")->state, "held by robot_2");
    EXPECT_EQ(object(*r, "metal_part_2")->state, "held by robot_1");
    EXPECT_EQ(object(*r, "metal_part_1+metal_part_2"), nullptr);
    for (const auto& step : first.execution->steps)
      EXPECT_GE(step.outcome.end_s, step.outcome.start_s);
    EXPECT_EQ(r->rejected.size(), 3u);  // the operator's composite events: it was never made
  }
}

TEST(FaultTest, TheRobotHoldingPartOneLostSaysWhyNobodyTakesOver) {
  const auto s = with_fault(5.5, "robot_2");  // robot_2 grasps metal_part_1 at about 5.0 s
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const auto result = run_seed(s, seed);
    const auto* r = &result;
    ASSERT_EQ(r->tasks.size(), 2u);
    EXPECT_FALSE(r->tasks[0].execution->ok);
    const auto& repair = r->tasks[1];
    ASSERT_EQ(repair.plan.status, planner::Plan::Status::kNeedsUser);
    // robot_1 cannot reach where part 1 is; robot_2, which holds it, is unavailable.
    EXPECT_NE(repair.plan.user_request->message.find("robot_2 is marked unavailable"),
              std::string::npos)
        << repair.plan.user_request->message;
    EXPECT_NE(repair.plan.user_request->message.find("robot_1 cannot reach metal_part_1"),
              std::string::npos)
        << repair.plan.user_request->message;
    EXPECT_EQ(object(*r, "metal_part_1")->state, "held by robot_2");
    // What was done stays done: the obstacle is off the welding location.
    EXPECT_EQ(object(*r, "obstacle")->state, "on parking_2");
  }
}

TEST(FaultTest, APartThatSlipsIsFetchedAgainAndTheRunEndsOnThePallet) {
  config::FaultEvent slip;
  slip.kind = "grasp_fails";
  slip.object = "metal_part_1";
  const auto s = with_fault(slip);
  for (std::uint64_t seed : {1, 2, 3}) {
    const auto result = run_seed(s, seed);
    const auto* r = &result;
    ASSERT_EQ(r->tasks.size(), 3u);  // the weld, its repair, the composite to the pallet
    EXPECT_FALSE(r->tasks[0].execution->ok);
    EXPECT_NE(r->tasks[0].execution->failure.find("slipped"), std::string::npos);
    const auto& repair = r->tasks[1];
    EXPECT_EQ(repair.attempt, 2);
    ASSERT_EQ(repair.plan.status, planner::Plan::Status::kPlanned);
    ASSERT_TRUE(repair.execution && repair.execution->ok) << repair.execution->failure;
    // Only metal_part_1 is fetched again: the obstacle is parked and metal_part_2 in place.
    ASSERT_EQ(repair.plan.tree.children.size(), 1u);
    EXPECT_EQ(repair.plan.tree.children[0].cause, "IsObj_1_InPosition");
    EXPECT_TRUE(repair.plan.tree.children[0].children.empty());
    EXPECT_EQ(object(*r, "metal_part_1+metal_part_2")->state, "on pallet_top") << "seed " << seed;
    EXPECT_TRUE(r->rejected.empty());
  }
}

TEST(FaultTest, ARobotLostAtItsNthStep) {
  config::FaultEvent lost;
  lost.robot = "robot_2";
  lost.after_steps = 3;  // approach, down to the part, grasp: it holds metal_part_1
  const auto s = with_fault(lost);
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const auto result = run_seed(s, seed);
    const auto* r = &result;
    ASSERT_EQ(r->tasks.size(), 2u);
    EXPECT_NE(r->tasks[0].execution->failure.find("robot_2 is unavailable"), std::string::npos);
    ASSERT_EQ(r->tasks[1].plan.status, planner::Plan::Status::kNeedsUser);
    EXPECT_NE(r->tasks[1].plan.user_request->message.find("robot_2 is marked unavailable"),
              std::string::npos);
    EXPECT_EQ(object(*r, "metal_part_1")->state, "held by robot_2") << "seed " << seed;
  }
}

config::FaultEvent moved_by_hand(double time_s, const std::string& object, Eigen::Vector3d to) {
  config::FaultEvent f;
  f.kind = "moved_by_hand";
  f.time_s = time_s;
  f.object = object;
  f.to = to;
  return f;
}

// Someone moves metal_part_2 before robot_1 comes for it: the grasp finds nothing at the
// planned place, and the repair fetches the part from where it now lies (nothing else is redone).
TEST(FaultTest, APartMovedByHandBeforeItsGraspIsFetchedFromWhereItLies) {
  const auto s = with_fault(moved_by_hand(4.5, "metal_part_2", {0.38, -0.6, 0.04}));
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const auto result = run_seed(s, seed);
    const auto* r = &result;
    ASSERT_EQ(r->tasks.size(), 3u);  // the weld, its repair, the composite to the pallet
    EXPECT_NE(r->tasks[0].execution->failure.find("from metal_part_2: nothing to grasp there"),
              std::string::npos)
        << r->tasks[0].execution->failure;
    const auto& repair = r->tasks[1];
    EXPECT_EQ(repair.attempt, 2);
    ASSERT_TRUE(repair.execution && repair.execution->ok);
    ASSERT_EQ(repair.plan.tree.children.size(),
              1u);  // only part 2 is moved: the obstacle stays parked
    EXPECT_EQ(repair.plan.tree.children[0].cause, "IsObj_2_InPosition");
    EXPECT_EQ(object(*r, "metal_part_1+metal_part_2")->state, "on pallet_top") << "seed " << seed;
    EXPECT_EQ(object(*r, "obstacle")->state, "on parking_2");
  }
}

// Taken out of robot_2's gripper on its way: robot_2's step fails at once and the part is
// fetched again from where it was put down (near where it was picked up).
TEST(FaultTest, APartTakenOutOfTheGripperIsFetchedAgain) {
  const auto s = with_fault(moved_by_hand(5.5, "metal_part_1", {2.1, -0.4, 0.04}));
  const auto result = run_seed(s, 1);
  const auto* r = &result;
  ASSERT_GE(r->tasks.size(), 2u);
  EXPECT_NE(
      r->tasks[0].execution->failure.find("metal_part_1 was taken out of the gripper by hand"),
      std::string::npos)
      << r->tasks[0].execution->failure;
  ASSERT_EQ(r->tasks.size(), 3u) << summary_text(*r);
  EXPECT_TRUE(r->tasks[1].execution && r->tasks[1].execution->ok);
  EXPECT_EQ(object(*r, "metal_part_1+metal_part_2")->state, "on pallet_top");
}

}  // namespace
}  // namespace mrs::session
