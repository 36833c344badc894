// The plans' schedule as plain C++: no runtime, no simulation; outcomes are given by hand.

#include "mrs/sim/schedule.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

namespace mrs::sim {
namespace {

bool any_robot(const core::RobotId&) { return true; }

PlanStep step(std::string id, std::string robot, const std::vector<std::string>& after = {}) {
  Primitive hold;
  hold.kind = StepKind::kHold;
  return core::plan_step(std::move(id), std::move(robot), hold, after);
}

std::vector<std::string> ids(const std::vector<Schedule::Start>& starts) {
  std::vector<std::string> out;
  for (const auto& s : starts) out.push_back(s.step->id.str());
  return out;
}

StepDone done(std::uint64_t plan, const std::string& id, double start, double end, bool ok = true) {
  return StepDone{id, "robot_1", StepOutcome{ok, ok ? "" : "it broke", start, end}, plan};
}

TEST(ScheduleTest, AStepStartsWhenTheStepsItWaitsForAreDone) {
  Schedule s;
  ASSERT_FALSE(s.add(1,
                     {step("a", "robot_1"), step("b", "robot_2"), step("c", "robot_1", {"a"}),
                      step("d", "robot_2", {"a", "b"})},
                     any_robot));
  EXPECT_EQ(ids(s.take_ready(1)), (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(s.take_ready(1).empty());  // running now
  EXPECT_FALSE(s.ended(done(1, "a", 0, 1)));
  EXPECT_EQ(ids(s.take_ready(1)), (std::vector<std::string>{"c"}));  // d still waits for b
  EXPECT_FALSE(s.ended(done(1, "b", 0, 2)));
  EXPECT_EQ(ids(s.take_ready(1)), (std::vector<std::string>{"d"}));
  EXPECT_FALSE(s.ended(done(1, "c", 1, 3)));
  const auto r = s.ended(done(1, "d", 2, 4));
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->ok);
  EXPECT_EQ(r->plan, 1u);
  ASSERT_EQ(r->steps.size(), 4u);
  EXPECT_EQ(r->steps[3].id, "d");  // completion order
  EXPECT_DOUBLE_EQ(r->makespan_s, 4.0);
  EXPECT_DOUBLE_EQ(r->sequential_s, 1 + 2 + 2 + 2);
  EXPECT_TRUE(r->not_started.empty());
  EXPECT_EQ(s.size(), 0u);
}

TEST(ScheduleTest, AFailureStopsItsDependentsAndTheOthersGoOn) {
  Schedule s;
  ASSERT_FALSE(s.add(7,
                     {step("a", "robot_1"), step("b", "robot_2"), step("a2", "robot_1", {"a"}),
                      step("b2", "robot_2", {"b"})},
                     any_robot));
  (void)s.take_ready(7);
  EXPECT_FALSE(s.ended(done(7, "a", 0, 1, false)));  // b is still running
  EXPECT_TRUE(s.take_ready(7).empty());
  EXPECT_FALSE(s.ended(done(7, "b", 0, 1)));
  EXPECT_EQ(ids(s.take_ready(7)), (std::vector<std::string>{"b2"}));
  const auto r = s.ended(done(7, "b2", 1, 2));
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->ok);
  EXPECT_EQ(r->failure, "step a failed: it broke");
  EXPECT_EQ(r->not_started, (std::vector<std::string>{"a2"}));
}

TEST(ScheduleTest, AnInterruptLetsTheRunningStepsEndAndStartsNothing) {
  Schedule s;
  ASSERT_FALSE(s.add(2, {step("a", "robot_1"), step("b", "robot_1", {"a"})}, any_robot));
  (void)s.take_ready(2);
  EXPECT_FALSE(s.interrupt(2));  // a is running
  const auto r = s.ended(done(2, "a", 0, 1));
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->interrupted);
  EXPECT_FALSE(r->ok);
  EXPECT_EQ(r->failure, "interrupted by the operator");
  EXPECT_EQ(r->not_started, (std::vector<std::string>{"b"}));

  // Between two steps the report comes at once.
  ASSERT_FALSE(s.add(3, {step("a", "robot_1")}, any_robot));
  const auto now = s.interrupt(3);
  ASSERT_TRUE(now);
  EXPECT_EQ(now->not_started, (std::vector<std::string>{"a"}));
  EXPECT_FALSE(s.interrupt(3));  // over
}

TEST(ScheduleTest, APlanThatCannotRunIsRefusedWithEveryStepNotStarted) {
  Schedule s;
  const auto only_robot_1 = [](const core::RobotId& r) { return r == core::RobotId{"robot_1"}; };
  struct Case {
    std::vector<PlanStep> steps;
    std::string why;
  };
  const std::vector<Case> cases = {
      {{step("a", "robot_9")}, "step a is for unknown robot robot_9"},
      {{step("a", "robot_1", {"x"})}, "step a waits for unknown step x"},
      {{step("a", "robot_1"), step("a", "robot_1")}, "two steps are named a"},
      {{step("a", "robot_1", {"a"})}, "step a waits for itself through a cycle of steps"},
      {{step("a", "robot_1"), step("b", "robot_1", {"c", "a"}), step("c", "robot_1", {"b"})},
       "step b waits for itself through a cycle of steps"},
  };
  for (const auto& c : cases) {
    const auto r = s.add(4, c.steps, only_robot_1);
    ASSERT_TRUE(r) << c.why;
    EXPECT_FALSE(r->ok);
    EXPECT_EQ(r->failure, c.why);
    EXPECT_EQ(r->not_started.size(), c.steps.size());
    EXPECT_EQ(s.size(), 0u);
  }
  ASSERT_FALSE(s.add(5, {step("a", "robot_1")}, only_robot_1));
  const auto twice = s.add(5, {step("b", "robot_1")}, only_robot_1);
  ASSERT_TRUE(twice);
  EXPECT_EQ(twice->failure, "plan 5 is already executing");
  EXPECT_EQ(s.size(), 1u);  // the first one runs on
  // An empty plan ends at once, done.
  const auto empty = s.add(6, {}, only_robot_1);
  ASSERT_TRUE(empty);
  EXPECT_TRUE(empty->ok);
}

TEST(ScheduleTest, OutcomesForNoRunningStepAreIgnored) {
  Schedule s;
  ASSERT_FALSE(s.add(1, {step("a", "robot_1"), step("b", "robot_1", {"a"})}, any_robot));
  EXPECT_FALSE(s.ended(done(1, "b", 0, 1)));  // waiting, not running
  EXPECT_FALSE(s.ended(done(9, "a", 0, 1)));  // no such plan
  EXPECT_EQ(ids(s.take_ready(1)), (std::vector<std::string>{"a"}));
}

// Against an independent rule, on random partial orders ended in random orders: a step starts
// only once every step it waits for is done, every step of a plan with no failure runs exactly
// once, and the report comes with the last step and lists them all.
TEST(ScheduleTest, RandomPartialOrdersRunEveryStepOnceAfterItsPredecessors) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 12);
    std::vector<PlanStep> steps;
    for (int i = 0; i < n; ++i) {
      std::vector<std::string> after;
      for (int j = 0; j < i; ++j) {
        if (rng() % 3 == 0) after.push_back("s" + std::to_string(j));
      }
      steps.push_back(step("s" + std::to_string(i), "robot_1", after));
    }
    std::shuffle(steps.begin(), steps.end(), rng);  // the list's order is not the order
    Schedule s;
    ASSERT_FALSE(s.add(1, steps, any_robot));
    std::set<core::StepId> finished;
    std::vector<core::StepId> running;
    std::optional<ExecutionReport> report;
    for (int guard = 0; guard < 1000 && !report; ++guard) {
      for (const auto& st : s.take_ready(1)) {
        for (const auto& d : st.step->after) {
          EXPECT_TRUE(finished.count(d)) << st.step->id << " started before " << d;
        }
        EXPECT_FALSE(finished.count(st.step->id));
        running.push_back(st.step->id);
      }
      ASSERT_FALSE(running.empty()) << "nothing runs and the plan has not ended";
      const auto k = rng() % running.size();
      const core::StepId id = running[k];
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
      finished.insert(id);
      report = s.ended(done(1, id.str(), 0, 1));
    }
    ASSERT_TRUE(report);
    EXPECT_TRUE(report->ok);
    EXPECT_EQ(finished.size(), static_cast<std::size_t>(n));
    EXPECT_EQ(report->steps.size(), static_cast<std::size_t>(n));
    EXPECT_TRUE(running.empty());
  }
}

}  // namespace
}  // namespace mrs::sim
