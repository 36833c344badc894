// The session's policy on its own: no runtime, no planner, no simulation. The tests play the
// planner (plans made by hand) and the executive (reports made by hand) and read the commands.

#include "mrs/session/policy.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

namespace mrs::session {
namespace {

using planner::StepKind;
using K = core::OperatorCommand::Kind;

core::TaskDescription task(std::uint64_t seq, std::vector<std::string> objects,
                           std::string action = "Weld_Metal_Part") {
  core::TaskDescription t;
  t.seq = seq;
  t.action = std::move(action);
  t.objects = std::move(objects);
  t.operator_id = "operator_1";
  return t;
}

planner::PlanStep step(std::string id, std::string robot, StepKind kind, std::string object = "",
                       std::vector<std::string> after = {}) {
  planner::PlanStep s;
  static_cast<core::PlanStep&>(s) = core::plan_step(std::move(id), std::move(robot), {}, after);
  s.primitive.kind = kind;
  s.primitive.object = core::ObjectId{std::move(object)};
  if (kind == StepKind::kWeld) s.primitive.composite = core::ObjectId{"a+b"};
  return s;
}

planner::Plan planned(std::vector<planner::PlanStep> steps, double makespan = 10) {
  planner::Plan p;
  p.status = planner::Plan::Status::kPlanned;
  p.pattern = "weld_objects";
  p.steps = std::move(steps);
  p.makespan_s = makespan;
  return p;
}

/// The case study's weld in small: two holders bring a and b, the welder welds, all retreat.
planner::Plan weld_plan() {
  return planned({step("s1", "r1", StepKind::kGrasp, "a"), step("s2", "r2", StepKind::kGrasp, "b"),
                  step("s3", "r3", StepKind::kWeld, "a", {"s1", "s2"}),
                  step("s4", "r1", StepKind::kRelease, "a+b", {"s3"}),
                  step("s5", "r1", StepKind::kMoveTo, "", {"s4"}),
                  step("s6", "r2", StepKind::kRelease, "a+b", {"s3"}),
                  step("s7", "r2", StepKind::kMoveTo, "", {"s6"})});
}

planner::Plan needs_user(std::string constraint, bool bypassable) {
  planner::Plan p;
  p.status = planner::Plan::Status::kNeedsUser;
  p.pattern = "weld_objects";
  planner::UserRequest u;
  u.pattern = "weld_objects";
  u.constraint = std::move(constraint);
  u.objects = {"r3"};
  u.message = "no agent can do it";
  u.bypassable = bypassable;
  p.user_request = u;
  return p;
}

/// A report: the given steps ok, then `failed` failed with `reason` (if any), the rest not
/// started.
sim::ExecutionReport report(std::uint64_t plan, const planner::Plan& p, std::vector<std::string> ok,
                            std::string failed = "", std::string reason = "") {
  sim::ExecutionReport e;
  e.plan = plan;
  for (const auto& id : ok) {
    auto s = std::find_if(p.steps.begin(), p.steps.end(), [&](auto& x) { return x.id == id; });
    e.steps.push_back({id, s->robot.str(), "x", {true, "", 0, 1, std::nullopt}});
    if (s->primitive.kind == StepKind::kWeld) {
      e.composites.push_back({"a+b", {"a", "b"}});
      e.steps.back().outcome.made = e.composites.back();
    }
  }
  if (!failed.empty()) {
    auto s = std::find_if(p.steps.begin(), p.steps.end(), [&](auto& x) { return x.id == failed; });
    e.steps.push_back({failed, s->robot.str(), "move_to", {false, reason, 1, 2, std::nullopt}});
    e.ok = false;
    e.failure = "step " + failed + " failed: " + reason;
  }
  for (const auto& s : p.steps) {
    if (std::find(ok.begin(), ok.end(), s.id.str()) == ok.end() && s.id != failed)
      e.not_started.push_back(s.id.str());
  }
  return e;
}

template <typename T>
std::vector<T> all(const Commands& cmds) {
  std::vector<T> out;
  for (const auto& c : cmds) {
    if (const auto* t = std::get_if<T>(&c)) out.push_back(*t);
  }
  return out;
}

core::OperatorCommand answer(K kind, std::uint64_t request) {
  core::OperatorCommand c;
  c.action = core::OperatorCommand::action_of(kind);
  c.request = request;
  c.operator_id = "operator_1";
  return c;
}

/// What command `c` says, to fill in.
template <typename T>
T& what(core::OperatorCommand& c) {
  return std::get<T>(c.action);
}

Policy::Options options() {
  Policy::Options o;
  o.robots = {"r1", "r2", "r3"};
  return o;
}

/// A policy with task 1 (a, b) deduced and its weld plan executing as plan 1.
struct Executing {
  Policy p{options()};
  planner::Plan plan = weld_plan();
  Executing() {
    auto c = p.task_deduced(task(1, {"a", "b"}), 1);
    EXPECT_EQ(all<PlanCmd>(c).size(), 1u);
    auto e = all<ExecuteCmd>(p.plan_ready(task(1, {"a", "b"}), plan, 1, 0));
    EXPECT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].id, 1u);
  }
};

TEST(PolicyTest, ADeducedTaskIsPlannedExecutedAndItsCompositeAnnounced) {
  Policy p(options());
  auto c = p.task_deduced(task(1, {"a", "b"}), 4);
  ASSERT_EQ(all<PlanCmd>(c).size(), 1u);
  const auto plan = weld_plan();
  c = p.plan_ready(task(1, {"a", "b"}), plan, 4, 0);
  auto exec = all<ExecuteCmd>(c);
  ASSERT_EQ(exec.size(), 1u);
  EXPECT_TRUE(exec[0].ends_planning);  // the planning pause goes with the first steps
  EXPECT_TRUE(all<EndPlanningCmd>(c).empty());
  EXPECT_FALSE(p.idle());
  c = p.reports({report(1, plan, {"s1", "s2", "s3", "s4", "s5", "s6", "s7"})}, 12);
  auto made = all<AnnounceCmd>(c);
  ASSERT_EQ(made.size(), 1u);
  EXPECT_EQ(made[0].created.object, "a+b");
  EXPECT_EQ(made[0].created.parts, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(p.states().at(1), TaskState::kDone);
  EXPECT_TRUE(p.idle());
}

TEST(PolicyTest, TasksOfOneObjectKeepTheirOrderAndPlansApplyInTaskOrder) {
  Policy p(options());
  EXPECT_EQ(all<PlanCmd>(p.task_deduced(task(1, {"a"}, "Move"), 1)).size(), 1u);
  // a is taken (and {a, d} is not a correction of task 1: d is not its)
  EXPECT_EQ(all<PlanCmd>(p.task_deduced(task(2, {"a", "d"}, "Move"), 2)).size(), 0u);
  EXPECT_EQ(all<PlanCmd>(p.task_deduced(task(3, {"c"}, "Move"), 3)).size(), 1u);  // c is free
  // Task 3's plan comes first: it waits for task 1's, so the result is the same in any order.
  const auto p3 = planned({step("s1", "r2", StepKind::kGrasp, "c")});
  EXPECT_TRUE(all<ExecuteCmd>(p.plan_ready(task(3, {"c"}, "Move"), p3, 3, 0)).empty());
  auto c = p.plan_ready(task(1, {"a"}, "Move"), planned({step("s1", "r1", StepKind::kGrasp, "a")}),
                        3, 0);
  auto exec = all<ExecuteCmd>(c);
  ASSERT_EQ(exec.size(), 2u);
  EXPECT_EQ(exec[0].plan.steps[0].primitive.object, "a");
  EXPECT_EQ(exec[1].plan.steps[0].primitive.object, "c");
  EXPECT_EQ(p.states().at(2), TaskState::kWaiting);
  c = p.reports({report(1, planned({step("s1", "r1", StepKind::kGrasp, "a")}), {"s1"})}, 5);
  EXPECT_EQ(all<PlanCmd>(c).size(), 1u);  // now task 2
  EXPECT_EQ(all<PlanCmd>(c)[0].task.seq, 2u);
}

TEST(PolicyTest, NoPlanOpensARequestThatRetryAnswers) {
  Policy p(options());
  (void)p.task_deduced(task(1, {"a", "b"}), 4);
  auto c = p.plan_ready(task(1, {"a", "b"}), needs_user("IsAgentAvailable", false), 4, 0);
  ASSERT_EQ(all<RequestOpened>(c).size(), 1u);
  EXPECT_EQ(all<EndPlanningCmd>(c).size(), 1u);  // time goes on for the other tasks
  const auto* r = p.request(1);
  ASSERT_NE(r, nullptr);
  EXPECT_TRUE(r->open);
  EXPECT_EQ(r->constraint, "IsAgentAvailable");
  EXPECT_EQ(r->accepts, (std::vector<std::string>{"retry", "robot_available", "cancel"}));
  EXPECT_EQ(p.states().at(1), TaskState::kAwaitingOperator);
  EXPECT_TRUE(p.idle());  // nothing to do but wait for the operator
  c = p.command(answer(K::kRetry, 1), 9);
  ASSERT_EQ(all<CommandReply>(c).size(), 1u);
  EXPECT_TRUE(all<CommandReply>(c)[0].ok);
  EXPECT_EQ(all<RequestClosed>(c).size(), 1u);
  EXPECT_EQ(all<PlanCmd>(c).size(), 1u);
  EXPECT_FALSE(p.request(1)->open);
  EXPECT_EQ(p.request(1)->closed_by, "retry by operator_1");
}

TEST(PolicyTest, RobotAvailableAnswersARequestOrStandsAlone) {
  Policy p(options());
  auto alone = answer(K::kRobotAvailable, 0);
  what<core::command::RobotAvailable>(alone).robot = "r2";
  what<core::command::RobotAvailable>(alone).available = false;
  auto c = p.command(alone, 1);
  ASSERT_EQ(all<SetAvailableCmd>(c).size(), 1u);
  EXPECT_FALSE(all<SetAvailableCmd>(c)[0].available);
  EXPECT_TRUE(all<CommandReply>(c)[0].ok);
  (void)p.task_deduced(task(1, {"a", "b"}), 4);
  (void)p.plan_ready(task(1, {"a", "b"}), needs_user("IsAgentAvailable", false), 4, 0);
  auto back = answer(K::kRobotAvailable, 1);
  what<core::command::RobotAvailable>(back).robot = "r3";
  c = p.command(back, 9);
  ASSERT_EQ(all<SetAvailableCmd>(c).size(), 1u);
  EXPECT_EQ(all<SetAvailableCmd>(c)[0].robot, "r3");
  ASSERT_EQ(all<PlanCmd>(c).size(), 1u);
  // The robot is made available before the task is planned again (the same receiver).
  const auto set_at = std::find_if(
      c.begin(), c.end(), [](auto& x) { return std::holds_alternative<SetAvailableCmd>(x); });
  const auto plan_at =
      std::find_if(c.begin(), c.end(), [](auto& x) { return std::holds_alternative<PlanCmd>(x); });
  EXPECT_LT(set_at - c.begin(), plan_at - c.begin());
}

TEST(PolicyTest, BypassOnlyForTheRequestsBypassableConstraint) {
  Policy p(options());
  (void)p.task_deduced(task(1, {"a", "b"}), 4);
  (void)p.plan_ready(task(1, {"a", "b"}), needs_user("AgentGoalPos_Clear", true), 4, 0);
  EXPECT_EQ(p.request(1)->accepts,
            (std::vector<std::string>{"retry", "robot_available", "bypass", "cancel"}));
  auto wrong = answer(K::kBypass, 1);
  what<core::command::Bypass>(wrong).constraint = "IsAgentAvailable";
  auto c = p.command(wrong, 5);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_FALSE(std::get<CommandReply>(c[0]).ok);
  EXPECT_NE(std::get<CommandReply>(c[0]).error.find("is about AgentGoalPos_Clear"),
            std::string::npos);
  auto right = answer(K::kBypass, 1);
  what<core::command::Bypass>(right).constraint = "AgentGoalPos_Clear";
  c = p.command(right, 5);
  auto plan = all<PlanCmd>(c);
  ASSERT_EQ(plan.size(), 1u);
  EXPECT_EQ(plan[0].bypass, (std::set<std::string>{"AgentGoalPos_Clear"}));
  EXPECT_EQ(plan[0].bypassed_by, "operator_1 (request 1)");
}

TEST(PolicyTest, ACriticalConstraintIsNotBypassedAndTheRequestStaysOpen) {
  Policy p(options());
  (void)p.task_deduced(task(1, {"a", "b"}), 4);
  (void)p.plan_ready(task(1, {"a", "b"}), needs_user("AgentObject_Suitable", false), 4, 0);
  auto c = answer(K::kBypass, 1);
  what<core::command::Bypass>(c).constraint = "AgentObject_Suitable";
  auto out = p.command(c, 5);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_FALSE(std::get<CommandReply>(out[0]).ok);
  EXPECT_NE(std::get<CommandReply>(out[0]).error.find(
                "AgentObject_Suitable cannot be bypassed: pattern weld_objects marks it "
                "safety-critical"),
            std::string::npos)
      << std::get<CommandReply>(out[0]).error;
  EXPECT_TRUE(p.request(1)->open);
  EXPECT_EQ(p.states().at(1), TaskState::kAwaitingOperator);
}

TEST(PolicyTest, EveryBadAnswerGetsAReasonAndChangesNothing) {
  Policy p(options());
  (void)p.task_deduced(task(1, {"a", "b"}), 4);
  (void)p.plan_ready(task(1, {"a", "b"}), needs_user("IsAgentAvailable", false), 4, 0);
  const auto before = p.states();
  auto robot = answer(K::kRobotAvailable, 1);
  what<core::command::RobotAvailable>(robot).robot = "r9";
  auto interrupt = answer(K::kInterrupt, 0);
  what<core::command::Interrupt>(interrupt).task = 1;
  auto cancel_unknown = answer(K::kCancel, 0);
  what<core::command::Cancel>(cancel_unknown).task = 42;
  const std::vector<std::pair<core::OperatorCommand, std::string>> bad = {
      {answer(K::kRetry, 7), "there is no request 7"},
      {answer(K::kApprove, 1), "does not accept 'approve'"},
      {answer(K::kRetry, 0), "give its id"},
      {robot, "there is no robot 'r9'"},
      {interrupt, "task 1 is not executing"},
      {cancel_unknown, "there is no task 42"},
  };
  for (const auto& [cmd, why] : bad) {
    auto out = p.command(cmd, 5);
    ASSERT_EQ(out.size(), 1u) << why;
    const auto& reply = std::get<CommandReply>(out[0]);
    EXPECT_FALSE(reply.ok);
    EXPECT_NE(reply.error.find(why), std::string::npos) << reply.error;
  }
  EXPECT_EQ(p.states(), before);
  EXPECT_TRUE(p.request(1)->open);
  // A stale request: answered once, then again.
  (void)p.command(answer(K::kCancel, 1), 6);
  auto out = p.command(answer(K::kRetry, 1), 7);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NE(std::get<CommandReply>(out[0]).error.find("request 1 is closed (cancel by operator_1"),
            std::string::npos);
  EXPECT_EQ(p.states().at(1), TaskState::kCancelled);
}

TEST(PolicyTest, ApprovalOffersRankedPlansAndExecutesTheChosenOne) {
  auto o = options();
  o.approval = true;
  Policy p(o);
  (void)p.task_deduced(task(1, {"a"}, "Move"), 1);
  auto best = planned({step("s1", "r1", StepKind::kGrasp, "a")}, 3);
  best.alternatives.push_back(planned({step("s1", "r2", StepKind::kGrasp, "a")}, 4));
  best.alternatives.push_back(planned({step("s1", "r3", StepKind::kGrasp, "a")}, 5));
  auto c = p.plan_ready(task(1, {"a"}, "Move"), best, 1, 0);
  EXPECT_TRUE(all<ExecuteCmd>(c).empty());
  EXPECT_EQ(all<EndPlanningCmd>(c).size(), 1u);
  const auto* r = p.request(1);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->kind, Request::Kind::kApproval);
  ASSERT_EQ(r->proposals.size(), 3u);
  EXPECT_EQ(r->proposals[1].rank, 2);
  EXPECT_EQ(r->proposals[1].robots, (std::vector<std::string>{"r2"}));
  EXPECT_EQ(r->proposals[1].differences.front(), "grasp a: r1 -> r2");
  auto bad = answer(K::kApprove, 1);
  what<core::command::Approve>(bad).alternative = 4;
  EXPECT_FALSE(std::get<CommandReply>(p.command(bad, 2)[0]).ok);
  auto choose = answer(K::kApprove, 1);
  what<core::command::Approve>(choose).alternative = 2;
  c = p.command(choose, 2);
  auto exec = all<ExecuteCmd>(c);
  ASSERT_EQ(exec.size(), 1u);
  EXPECT_FALSE(exec[0].ends_planning);  // given back when the request opened
  EXPECT_EQ(exec[0].plan.steps[0].robot, "r2");
  EXPECT_EQ(p.runs().back().origin, "approved 2");
}

TEST(PolicyTest, AFailureBeforeTheGoalIsPlannedAgainAndARepeatGoesToTheOperator) {
  Executing x;
  auto c = x.p.reports({report(1, x.plan, {"s1"}, "s2", "collision at t=4.52 s")}, 5);
  EXPECT_TRUE(all<AnnounceCmd>(c).empty());
  ASSERT_EQ(all<PlanCmd>(c).size(), 1u);  // the goal does not hold: plan again
  auto e = all<ExecuteCmd>(x.p.plan_ready(task(1, {"a", "b"}), x.plan, 5, 0));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(x.p.runs().back().attempt, 2);
  // The same step fails for the same reason (another instant): not a third time.
  c = x.p.reports({report(e[0].id, x.plan, {"s1"}, "s2", "collision at t=7.01 s")}, 8);
  EXPECT_TRUE(all<PlanCmd>(c).empty());
  ASSERT_EQ(all<RequestOpened>(c).size(), 1u);
  const auto* r = x.p.request(1);
  EXPECT_EQ(r->kind, Request::Kind::kExecution);
  EXPECT_NE(r->message.find("failed again the same way"), std::string::npos) << r->message;
  EXPECT_NE(r->message.find("collision"), std::string::npos);
}

// An arm that touched another in execution: the next plan keeps the two robots' motions apart
// (PlanCmd::keep_apart, for the planner's arm check), and keeps doing so for the task.
TEST(PolicyTest, ArmsThatTouchedInExecutionArePlannedApartNextTime) {
  Executing x;
  auto e1 = report(1, x.plan, {"s1"}, "s2", "collision of link_4 with r3/link_6 at t=4.52 s");
  e1.steps.back().outcome.touched_robot = "r3";
  auto c = x.p.reports({e1}, 5);
  auto plan = all<PlanCmd>(c);
  ASSERT_EQ(plan.size(), 1u);
  EXPECT_EQ(plan[0].keep_apart, (std::set<std::pair<std::string, std::string>>{{"r2", "r3"}}));
  // A failure of another kind later: the pair is still kept apart.
  auto e = all<ExecuteCmd>(x.p.plan_ready(task(1, {"a", "b"}), x.plan, 5, 0));
  ASSERT_EQ(e.size(), 1u);
  c = x.p.reports({report(e[0].id, x.plan, {"s1"}, "s2", "no inverse kinematics solution")}, 8);
  plan = all<PlanCmd>(c);
  ASSERT_EQ(plan.size(), 1u);
  EXPECT_EQ(plan[0].keep_apart.size(), 1u);
}

// Arms that touched after the weld: the rest of the plan is not planned again, but the two
// robots' motions in it are ordered so that they no longer run at the same time.
TEST(PolicyTest, ArmsThatTouchedAfterTheWeldMoveOneAfterTheOtherInWhatIsLeft) {
  Executing x;
  auto e1 = report(1, x.plan, {"s1", "s2", "s3", "s4", "s6"}, "s5",
                   "collision of link_4 with r2/link_6 at t=9.5 s");
  e1.steps.back().outcome.touched_robot = "r2";
  auto c = x.p.reports({e1}, 9);
  EXPECT_TRUE(all<PlanCmd>(c).empty());
  auto exec = all<ExecuteCmd>(c);
  ASSERT_EQ(exec.size(), 1u);
  const auto& rest = exec[0].plan.steps;
  ASSERT_EQ(rest.size(), 2u);  // r1's retreat that failed, r2's that did not start
  EXPECT_EQ(rest[0].id, "s5");
  EXPECT_EQ(rest[1].id, "s7");
  const bool ordered = (rest[0].after == std::vector{core::StepId{"s7"}}) !=
                       (rest[1].after == std::vector{core::StepId{"s5"}});
  EXPECT_TRUE(ordered) << "s5 after: " << rest[0].after.size()
                       << ", s7 after: " << rest[1].after.size();
  const auto& why = exec[0].plan.explanation;
  EXPECT_TRUE(std::any_of(why.begin(), why.end(), [](const planner::ExplanationEntry& e) {
    return e.constraint == "ArmsClear" && e.rule == "order";
  }));
  EXPECT_EQ(x.p.runs().back().origin, "remainder");
}

TEST(PolicyTest, AFailureAfterTheWeldFinishesWhatIsLeftNotTheTaskAgain) {
  Executing x;
  auto c = x.p.reports({report(1, x.plan, {"s1", "s2", "s3", "s4", "s5", "s6"}, "s7",
                               "collision of link_3 with robot_1")},
                       9);
  auto made = all<AnnounceCmd>(c);
  ASSERT_EQ(made.size(), 1u);  // the weld was made: deduction hears of the composite
  EXPECT_TRUE(all<PlanCmd>(c).empty());
  auto exec = all<ExecuteCmd>(c);
  ASSERT_EQ(exec.size(), 1u);
  ASSERT_EQ(exec[0].plan.steps.size(), 1u);  // only the retreat that failed
  EXPECT_EQ(exec[0].plan.steps[0].id, "s7");
  EXPECT_TRUE(exec[0].plan.steps[0].after.empty());
  EXPECT_EQ(x.p.runs().back().origin, "remainder");
  // It fails the same way: the operator is asked, naming the failure; nothing is planned.
  c = x.p.reports({report(exec[0].id, exec[0].plan, {}, "s7", "collision of link_3 with robot_1")},
                  10);
  EXPECT_TRUE(all<PlanCmd>(c).empty());
  EXPECT_TRUE(all<ExecuteCmd>(c).empty());
  const auto* r = x.p.request(1);
  ASSERT_NE(r, nullptr);
  EXPECT_NE(r->message.find("s7 (r2 move_to)"), std::string::npos) << r->message;
  EXPECT_NE(r->message.find("goal holds"), std::string::npos) << r->message;
  // Once the operator has cleared the way: retry finishes the rest, and the task is done.
  c = x.p.command(answer(K::kRetry, 1), 11);
  exec = all<ExecuteCmd>(c);
  ASSERT_EQ(exec.size(), 1u);
  (void)x.p.reports({report(exec[0].id, exec[0].plan, {"s7"})}, 12);
  EXPECT_EQ(x.p.states().at(1), TaskState::kDone);
}

TEST(PolicyTest, InterruptStopsThePlanAndAsksWhatNext) {
  Executing x;
  auto i = answer(K::kInterrupt, 0);
  what<core::command::Interrupt>(i).task = 1;
  auto c = x.p.command(i, 6);
  ASSERT_EQ(all<InterruptCmd>(c).size(), 1u);
  EXPECT_EQ(all<InterruptCmd>(c)[0].plan, 1u);
  auto e = report(1, x.plan, {"s1"});
  e.ok = false;
  e.interrupted = true;
  e.failure = "interrupted by the operator";
  c = x.p.reports({e}, 7);
  ASSERT_EQ(all<RequestOpened>(c).size(), 1u);
  EXPECT_EQ(x.p.request(1)->kind, Request::Kind::kInterrupted);
  c = x.p.command(answer(K::kRetry, 1), 8);
  EXPECT_EQ(all<PlanCmd>(c).size(), 1u);
}

TEST(PolicyTest, CancelFreesTheObjectsForTheNextTask) {
  Policy p(options());
  (void)p.task_deduced(task(1, {"a", "b"}), 4);
  (void)p.plan_ready(task(1, {"a", "b"}), needs_user("IsAgentAvailable", false), 4, 0);
  // Not a correction of task 1 (c is not its): a task of its own, behind it.
  EXPECT_TRUE(all<PlanCmd>(p.task_deduced(task(2, {"a", "c"}, "Move"), 5)).empty());
  auto c = p.command(answer(K::kCancel, 1), 6);
  EXPECT_EQ(p.states().at(1), TaskState::kCancelled);
  ASSERT_EQ(all<PlanCmd>(c).size(), 1u);
  EXPECT_EQ(all<PlanCmd>(c)[0].task.seq, 2u);
}

TEST(PolicyTest, AReloadTakesEffectBetweenPlansAndSaysFromWhichTask) {
  Policy p(options());
  (void)p.task_deduced(task(1, {"a"}, "Move"), 1);  // being planned
  auto c = p.reload_checked("operator_1", "r1", 2);
  EXPECT_TRUE(all<ApplyReloadCmd>(c).empty());  // not in the middle of a plan
  EXPECT_TRUE(all<CommandReply>(c)[0].ok);
  c = p.plan_ready(task(1, {"a"}, "Move"), planned({step("s1", "r1", StepKind::kGrasp, "a")}), 2,
                   0);
  ASSERT_EQ(all<ApplyReloadCmd>(c).size(), 1u);
  c = p.task_deduced(task(2, {"c"}, "Move"), 3);
  EXPECT_EQ(all<PlanCmd>(c).size(), 1u);
  ASSERT_EQ(p.reloads().size(), 1u);
  EXPECT_TRUE(p.reloads()[0].applied);
  EXPECT_EQ(p.reloads()[0].from_task, 2u);
}

TEST(PolicyTest, ANoPlanWhileRobotsWereTakenWaitsForThemInsteadOfAsking) {
  Executing x;  // r1, r2, r3 execute task 1
  auto c = x.p.task_deduced(task(2, {"c"}, "Move"), 5);
  ASSERT_EQ(all<PlanCmd>(c).size(), 1u);
  core::WorkcellModel m;
  for (const char* r : {"r1", "r2", "r3"}) {
    core::RobotSpec spec;
    spec.id = r;
    m.robots.push_back(spec);
  }
  ASSERT_TRUE(x.p.described(2, m, 5));
  EXPECT_FALSE(m.robots[0].available);  // described to the planner as taken
  c = x.p.plan_ready(task(2, {"c"}, "Move"), needs_user("IsAgentAvailable", false), 5, 0);
  EXPECT_TRUE(all<RequestOpened>(c).empty());
  EXPECT_EQ(x.p.states().at(2), TaskState::kWaiting);
  c = x.p.reports({report(1, x.plan, {"s1", "s2", "s3", "s4", "s5", "s6", "s7"})}, 9);
  ASSERT_EQ(all<PlanCmd>(c).size(), 1u);  // the robots are back: plan it again
}

}  // namespace
}  // namespace mrs::session

namespace mrs::session {
namespace {

// docs/operator-protocol.md, "Wireframes of a task's parts": a drag of a part of a task whose
// plan is being made corrects it; the plan under way is made again, not executed.
TEST(PolicyTest, ADragWhileTheTaskIsPlannedMakesThePlanAgain) {
  Policy p(options());
  ASSERT_EQ(all<PlanCmd>(p.task_deduced(task(1, {"a", "b"}), 1)).size(), 1u);
  auto c = p.task_deduced(task(2, {"b"}, "Move_Metal_Part"), 1.5);
  EXPECT_TRUE(all<PlanCmd>(c).empty());
  EXPECT_EQ(p.states().at(2), TaskState::kMerged);
  // The plan made before the drag comes: planned again, not executed.
  c = p.plan_ready(task(1, {"a", "b"}), weld_plan(), 2, 0);
  EXPECT_TRUE(all<ExecuteCmd>(c).empty());
  ASSERT_EQ(all<PlanCmd>(c).size(), 1u);
  c = p.plan_ready(task(1, {"a", "b"}), weld_plan(), 2.5, 0);
  EXPECT_EQ(all<ExecuteCmd>(c).size(), 1u);
}

// An executing task is not corrected: a drag of its part is a task of its own, behind it.
TEST(PolicyTest, ADragOfAPartOfAnExecutingTaskWaitsBehindIt) {
  Executing x;
  auto c = x.p.task_deduced(task(2, {"b"}, "Move_Metal_Part"), 2);
  EXPECT_TRUE(all<PlanCmd>(c).empty());
  EXPECT_EQ(x.p.states().at(2), TaskState::kWaiting);
}

}  // namespace
}  // namespace mrs::session
