// `mrs run` end to end (issue "mrs run"): the case study runs to the end, with the same plans
// and final state for every seed and both runtimes.

#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>

#include "mrs/planner/plan_json.hpp"
#include "support/case_study.hpp"

namespace mrs::session {
namespace {

using testing::case_study;

RunResult run_case_study(RunOptions o) {
  auto r = run(case_study(), o);
  EXPECT_TRUE(r) << r.error().message;
  return std::move(*r);
}

/// What must not depend on the seed or the runtime: the plans (trees and steps) and where
/// every object ends up (to the millimetre).
std::string outcome(const RunResult& r) {
  std::string out;
  for (const auto& t : r.tasks) {
    out += t.task.action + " " + planner::to_string(t.plan.status) + " " +
           planner::tree_text(t.plan.tree);
    for (const auto& s : t.plan.steps)
      out += fmt::format("{}:{}:{}:{} ", s.id, s.robot, planner::to_string(s.primitive.kind),
                         s.primitive.object);
    out += t.execution && t.execution->ok ? " executed\n" : " NOT executed\n";
  }
  for (const auto& o : r.objects) {
    out += fmt::format("{} [{:.3f} {:.3f} {:.3f}] {}\n", o.id, o.solid.x(), o.solid.y(),
                       o.solid.z(), o.state);
  }
  return out;
}

TEST(RunTest, TheCaseStudyRunsToTheEnd) {
  RunOptions o;
  o.deterministic = true;
  const auto r = run_case_study(o);
  // Deduced: the weld after part 2's release, then the composite's move.
  ASSERT_EQ(r.deduced.size(), 2u);
  EXPECT_EQ(r.deduced[0].action, "Weld_Metal_Part");
  EXPECT_EQ(r.deduced[0].objects, (std::vector<std::string>{"metal_part_1", "metal_part_2"}));
  EXPECT_DOUBLE_EQ(r.deduced[0].time_s, 4.0);
  EXPECT_EQ(r.deduced[1].action, "Move_Metal_Part");
  EXPECT_EQ(r.deduced[1].objects, (std::vector<std::string>{"metal_part_1+metal_part_2"}));
  EXPECT_TRUE(r.rejected.empty());

  ASSERT_EQ(r.tasks.size(), 2u);
  const auto& weld = r.tasks[0];
  ASSERT_EQ(weld.plan.status, planner::Plan::Status::kPlanned);
  EXPECT_EQ(
      planner::tree_text(weld.plan.tree),
      "1. weld_objects (level 1)  ?object_1=metal_part_1  ?object_2=metal_part_2  ?agent=robot_3\n"
      "  2. move_object (level 2) <- IsObj_1_InPosition  ?object=metal_part_1  ?agent=robot_2\n"
      "    3. move_object (level 3) <- IsGoalPositionFree  ?object=obstacle  ?agent=robot_1\n"
      "  4. move_object (level 2) <- IsObj_2_InPosition  ?object=metal_part_2  ?agent=robot_1\n");
  ASSERT_TRUE(weld.execution);
  EXPECT_TRUE(weld.execution->ok) << weld.execution->failure;
  EXPECT_EQ(weld.execution->steps.size(), weld.plan.steps.size());
  const auto& place = r.tasks[1];
  EXPECT_EQ(place.plan.pattern, "place_on_pallet");
  ASSERT_TRUE(place.execution);
  EXPECT_TRUE(place.execution->ok) << place.execution->failure;

  // The composite's solid is on the pallet; the obstacle is off the welding location.
  const auto find = [&](const std::string& id) {
    return std::find_if(r.objects.begin(), r.objects.end(),
                        [&](const ObjectState& s) { return s.id == id; });
  };
  const auto composite = find("metal_part_1+metal_part_2");
  ASSERT_NE(composite, r.objects.end());
  EXPECT_TRUE(case_study().model.location("pallet_top")->contains(composite->solid))
      << composite->solid.transpose();
  EXPECT_EQ(composite->state, "on pallet_top");
  const auto obstacle = find("obstacle");
  ASSERT_NE(obstacle, r.objects.end());
  EXPECT_FALSE(case_study().model.location("welding_location")->contains(obstacle->solid));
  EXPECT_EQ(find("metal_part_1"), r.objects.end());  // welded into the composite
  ASSERT_EQ(r.composites.size(), 1u);
  EXPECT_EQ(r.composites[0].second, (std::vector<std::string>{"metal_part_1", "metal_part_2"}));
  // The robots worked at the same time.
  EXPECT_GT(r.makespan_s, 0);
  EXPECT_LT(r.makespan_s, r.sequential_s);

  // Every event and task accounted for: 9 events (3 selects, 3 drags, 3 releases) handled.
  const auto b = balance(r);
  EXPECT_EQ(b.events_in, 9u);
  EXPECT_EQ(b.events_handled, 9u);
  EXPECT_EQ(b.events_rejected, 0u);
  EXPECT_EQ(b.events_unaccounted, 0);
  EXPECT_EQ(b.tasks_deduced, 2u);
  EXPECT_EQ(b.tasks_done, 2u);
  EXPECT_EQ(b.tasks_unaccounted, 0);

  const auto report = report_json(r);
  EXPECT_EQ(report["balance"]["events_unaccounted"], 0);
  for (const char* key :
       {"scenario", "seed", "runtime", "threads", "remote_robots", "trace_digest", "locations",
        "deduced_tasks", "rejected_events", "plans", "execution", "metrics", "balance"}) {
    EXPECT_TRUE(report.contains(key)) << key;
  }
  EXPECT_EQ(report["plans"][0]["tree"]["children"][0]["bindings"]["?agent"], "robot_2");
  EXPECT_EQ(report["execution"]["objects"]["metal_part_1+metal_part_2"]["state"], "on pallet_top");
  EXPECT_GT(report["metrics"]["simulation"]["handled"].get<int>(), 0);
}

// A burst of 3000 events (an operator hammering the obstacle, which has no task net) against an
// admission limit of 100: 100 are taken and rejected with a reason, 2900 are refused and counted,
// and the case study around them runs as it does alone.
TEST(RunTest, AFloodIsRefusedAtAdmissionAndLosesNothingAdmitted) {
  auto s = case_study();
  std::vector<config::ScriptEvent> flood;
  for (int i = 0; i < 3000; ++i) {
    config::ScriptEvent e;
    e.time_s = 0.25;
    e.operator_id = "operator_2";
    e.kind = i % 2 == 0 ? core::PhysicalEvent::Kind::kSelect : core::PhysicalEvent::Kind::kRelease;
    e.object = "obstacle";
    flood.push_back(e);
  }
  ASSERT_GT(s.script.front().time_s, 0.25);
  s.script.insert(s.script.begin(), flood.begin(), flood.end());
  RunOptions o;
  o.deterministic = true;
  o.bursts = true;
  o.max_in_flight = 100;
  auto r = run(s, o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->events_refused, 2900u);
  const auto b = balance(*r);
  EXPECT_EQ(b.events_in, 109u);
  EXPECT_EQ(b.events_handled, 9u);
  EXPECT_EQ(b.events_rejected, 100u);
  EXPECT_EQ(b.events_unaccounted, 0);
  for (const auto& rej : r->rejected) EXPECT_EQ(rej.reason, "no task net for this object's kind");
  EXPECT_EQ(b.tasks_done, 2u);
  RunOptions alone;
  alone.deterministic = true;
  EXPECT_EQ(outcome(*r), outcome(run_case_study(alone)));
}

TEST(RunTest, EverySeedGivesTheSamePlansAndFinalState) {
  RunOptions o;
  o.deterministic = true;
  o.seed = 1;
  const auto first = run_case_study(o);
  const std::string expected = outcome(first);
  for (std::uint64_t seed = 2; seed <= 12; ++seed) {
    o.seed = seed;
    EXPECT_EQ(outcome(run_case_study(o)), expected) << "seed " << seed;
  }
  // The same seed, the same delivery trace.
  o.seed = 1;
  EXPECT_EQ(run_case_study(o).trace_digest, first.trace_digest);
  o.seed = 2;
  EXPECT_NE(run_case_study(o).trace_digest, first.trace_digest);
}

TEST(RunTest, TheThreadPoolGivesTheSameOutcome) {
  RunOptions det;
  det.deterministic = true;
  RunOptions threads;
  threads.threads = 2;
  const auto r = run_case_study(threads);
  EXPECT_EQ(r.runtime, "threads");
  EXPECT_EQ(r.threads, 2);
  EXPECT_EQ(outcome(r), outcome(run_case_study(det)));
}

// An actor in the middle of the pipeline whose handler throws is restarted by its supervisor,
// gets the message again, and the run ends as it does without the fault.
TEST(RunTest, AnActorThatThrowsIsRestartedAndTheRunEndsTheSame) {
  RunOptions o;
  o.deterministic = true;
  o.seed = 1;
  const auto clean = run_case_study(o);
  const std::string expected =
      outcome(clean) +
      fmt::format("deduced {} rejected {}", clean.deduced.size(), clean.rejected.size());
  struct Case {
    const char* actor;
    std::uint64_t nth;
  };
  std::uint64_t seed = 1;
  for (const Case c :
       {Case{"user_action_detector", 1}, Case{"user_action_detector", 7}, Case{"messenger", 2},
        Case{"messenger", 5}, Case{"task_manager", 1}, Case{"task_manager", 3},
        Case{"task_interpreter", 1}, Case{"task_interpreter", 2}, Case{"action_controller", 1},
        Case{"action_controller", 4}, Case{"action_dispatcher", 2}, Case{"planner:weld_objects", 1},
        Case{"planner:place_on_pallet", 1}}) {
    o.seed = ++seed;
    o.crashes = {{c.actor, c.nth}};
    const auto r = run_case_study(o);
    EXPECT_EQ(
        outcome(r) + fmt::format("deduced {} rejected {}", r.deduced.size(), r.rejected.size()),
        expected)
        << c.actor << " crashed at its message " << c.nth;
    const auto m = std::find_if(r.metrics.begin(), r.metrics.end(),
                                [&](const auto& a) { return a.name == c.actor; });
    ASSERT_NE(m, r.metrics.end());
    EXPECT_EQ(m->failures, 1U) << c.actor;
    EXPECT_EQ(m->restarts, 1U) << c.actor;
  }
  o.crashes = {{"no_such_actor", 1}};
  const auto bad = run(case_study(), o);
  ASSERT_FALSE(bad);
  EXPECT_TRUE(bad.error().message.starts_with(kNoSuchActor)) << bad.error().message;
  EXPECT_NE(bad.error().message.find("task_interpreter"), std::string::npos);
}

// The session's actor restarted at every third of its messages (a planning pause taken, a
// description or a report's Sync asked for, an event waiting for its wireframe, commands not
// carried out): the fresh instance carries on from the session's state and asks again what
// the one before waited for. Time goes on, and the run ends as it does without the fault.
TEST(RunTest, TheSessionRestartedMidRunCarriesOnAndTimeGoesOn) {
  RunOptions o;
  o.deterministic = true;
  o.seed = 1;
  const auto clean = run_case_study(o);
  const auto session = std::find_if(clean.metrics.begin(), clean.metrics.end(),
                                    [](const auto& a) { return a.name == "session"; });
  ASSERT_NE(session, clean.metrics.end());
  ASSERT_GT(session->handled, 30u);
  for (std::uint64_t nth = 1; nth <= session->handled; nth += 3) {
    o.crashes = {{"session", nth}};
    const auto r = run_case_study(o);
    EXPECT_EQ(outcome(r), outcome(clean)) << "the session crashed at its message " << nth;
    EXPECT_DOUBLE_EQ(r.sim_time_s, clean.sim_time_s) << "at its message " << nth;
    const auto m = std::find_if(r.metrics.begin(), r.metrics.end(),
                                [](const auto& a) { return a.name == "session"; });
    ASSERT_NE(m, r.metrics.end());
    EXPECT_EQ(m->restarts, 1U) << nth;
  }
}

}  // namespace
}  // namespace mrs::session
