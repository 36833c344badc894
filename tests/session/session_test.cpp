// The live cell session with the operator in it (issue "the operator in the loop"): variants of
// the case study in which the cell cannot go on alone, and the script's answers that let it.
// Each runs on the deterministic runtime under several seeds and once on the thread pool.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "mrs/core/diagnostics.hpp"
#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"
#include "support/case_study.hpp"

namespace mrs::session {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kSeeds = 3;

RunResult run_with(const config::Scenario& s, std::uint64_t seed, bool threads = false,
                   RunOptions o = {}) {
  o.deterministic = !threads;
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

/// The last plan made for task `seq` that was executed.
const TaskRun* executed(const RunResult& r, std::uint64_t seq) {
  const TaskRun* last = nullptr;
  for (const auto& t : r.tasks) {
    if (t.task.seq == seq && t.execution) last = &t;
  }
  return last;
}

/// Everything a test of a completed case study checks: the composite on the pallet, both tasks
/// done (or `cancelled` of them cancelled by the operator), nothing lost, no robot left holding,
/// exit code 0.
void expect_completed(const RunResult& r, const std::string& where, std::uint64_t cancelled = 0) {
  const auto* c = object(r, "metal_part_1+metal_part_2");
  ASSERT_NE(c, nullptr) << where;
  EXPECT_EQ(c->state, "on pallet_top") << where;
  const auto b = balance(r);
  EXPECT_EQ(b.tasks_deduced, 2u) << where;
  EXPECT_EQ(b.tasks_done, 2u - cancelled) << where;
  EXPECT_EQ(b.tasks_cancelled, cancelled) << where;
  EXPECT_EQ(b.tasks_unaccounted, 0) << where;
  EXPECT_EQ(b.events_unaccounted, 0) << where;
  EXPECT_EQ(b.requests_open, 0u) << where;
  for (const auto& o : r.objects) EXPECT_EQ(o.state.rfind("held by", 0), std::string::npos) << o.id;
  EXPECT_EQ(exit_code(r), 0) << where << "\n" << summary_text(r);
}

template <typename Name>
bool names(const std::vector<Name>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

const std::string kWelderOut = "    capabilities: [weld]\n    available: false";
const std::string& kScriptEnd = testing::kCaseStudyScriptEnd;

TEST(SessionTest, TheWelderIsBackAndTheRequestForItIsAnswered) {
  const auto s = testing::parse_variant(testing::replaced(
      testing::case_study_text(),
      {{"    capabilities: [weld]", kWelderOut},
       {kScriptEnd, kScriptEnd + "\n  - {time_s: 20.0, command: robot_available, robot: robot_3, "
                                 "available: true, request: 1}"}}));
  for (std::uint64_t seed = 1; seed <= kSeeds + 1; ++seed) {
    const bool threads = seed == kSeeds + 1;
    const auto where = threads ? std::string("threads") : "seed " + std::to_string(seed);
    const auto r = run_with(s, seed, threads);
    ASSERT_EQ(r.requests.size(), 1u) << where;
    const auto& q = r.requests[0];
    EXPECT_EQ(q.kind, Request::Kind::kNeedsUser);
    EXPECT_EQ(q.constraint, "IsAgentAvailable") << q.message;
    EXPECT_TRUE(names(q.objects, "robot_3")) << q.message;
    EXPECT_DOUBLE_EQ(q.opened_at_s, 4.0);
    EXPECT_FALSE(q.open);
    EXPECT_DOUBLE_EQ(q.closed_at_s, 20.0);
    EXPECT_EQ(q.closed_by, "robot_available robot_3 true by operator_1");
    const auto* weld = executed(r, 1);
    ASSERT_NE(weld, nullptr) << where;
    EXPECT_TRUE(weld->execution->ok);
    EXPECT_GE(weld->execution->steps.front().outcome.start_s, 20.0);  // planned after the answer
    expect_completed(r, where);
  }
}

TEST(SessionTest, AnObstacleNoRobotCanLiftIsMovedByHandAndRetried) {
  const auto s = testing::parse_variant(testing::replaced(
      testing::case_study_text(), {{"    size_m: [0.12, 0.12, 0.12]\n    mass_kg: 0.8",
                                    "    size_m: [0.12, 0.12, 0.12]\n    mass_kg: 40"},
                                   {kScriptEnd, kScriptEnd + R"(
  - {time_s: 8.5, command: retry, request: 1}
faults:
  - {time_s: 8.0, event: moved_by_hand, object: obstacle, to: [1.2, -0.6, 0.06]})"}}));
  for (std::uint64_t seed = 1; seed <= kSeeds + 1; ++seed) {
    const bool threads = seed == kSeeds + 1;
    const auto where = threads ? std::string("threads") : "seed " + std::to_string(seed);
    const auto r = run_with(s, seed, threads);
    ASSERT_EQ(r.requests.size(), 1u) << where << summary_text(r);
    const auto& q = r.requests[0];
    EXPECT_EQ(q.kind, Request::Kind::kNeedsUser);
    EXPECT_TRUE(names(q.objects, "obstacle")) << q.message;
    EXPECT_FALSE(q.open);
    EXPECT_EQ(q.closed_by, "retry by operator_1");
    EXPECT_EQ(object(r, "obstacle")->state, "on parking_1");
    expect_completed(r, where);
  }
}

TEST(SessionTest, ABypassableConstraintIsBypassedAndTheExplanationSaysSo) {
  // Smaller parts put side by side: the two grippers' tips would be 0.18 m apart, under the
  // 0.2 m margin of AgentGoalPos_Clear, which the pattern marks bypassable.
  std::string text = testing::case_study_text();
  for (int i = 0; i < 2; ++i) {
    text = testing::replaced(
        text,
        {{"    size_m: [0.16, 0.08, 0.08]", "    size_m: [0.12, 0.08, 0.08]"},
         {"{name: east_top, xyz: [0.04, 0, 0.04]", "{name: east_top, xyz: [0.03, 0, 0.04]"},
         {"{name: west_top, xyz: [-0.04, 0, 0.04]", "{name: west_top, xyz: [-0.03, 0, 0.04]"},
         {"{name: west_edge, xyz: [-0.08, 0, 0.04]", "{name: west_edge, xyz: [-0.06, 0, 0.04]"},
         {"{name: east_edge, xyz: [0.08, 0, 0.04]", "{name: east_edge, xyz: [0.06, 0, 0.04]"}});
  }
  text =
      testing::replaced(text, {{"offset_m: [0.08, 0, 0]", "offset_m: [0.06, 0, 0]"},
                               {"offset_m: [-0.08, 0, 0]", "offset_m: [-0.06, 0, 0]"},
                               {kScriptEnd, kScriptEnd + "\n  - {when_request: 1, command: bypass, "
                                                         "constraint: AgentGoalPos_Clear}"}});
  const auto s = testing::parse_variant(text);
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const auto r = run_with(s, seed);
    ASSERT_GE(r.requests.size(), 1u) << summary_text(r);
    const auto& q = r.requests[0];
    EXPECT_EQ(q.constraint, "AgentGoalPos_Clear") << q.message;
    EXPECT_TRUE(q.bypassable);
    EXPECT_EQ(q.closed_by, "bypass AgentGoalPos_Clear by operator_1");
    const auto* weld = executed(r, 1);
    ASSERT_NE(weld, nullptr) << summary_text(r);
    const auto& ex = weld->plan.explanation;
    const auto bypassed =
        std::find_if(ex.begin(), ex.end(),
                     [](const planner::ExplanationEntry& e) { return e.rule == "bypass"; });
    ASSERT_NE(bypassed, ex.end());
    EXPECT_EQ(bypassed->constraint.rfind("AgentGoalPos_Clear", 0), 0u) << bypassed->constraint;
    EXPECT_EQ(bypassed->solution, "bypassed by operator_1 (request 1)");
    EXPECT_EQ(balance(r).tasks_unaccounted, 0);
  }
}

TEST(SessionTest, ACriticalConstraintIsNotBypassedAndItsRequestStaysOpen) {
  const auto s = testing::parse_variant(testing::replaced(
      testing::case_study_text(),
      {{"    capabilities: [weld]", kWelderOut},
       {kScriptEnd, kScriptEnd + "\n  - {when_request: 1, command: bypass, constraint: "
                                 "IsAgentAvailable}"}}));
  std::vector<nlohmann::json> out;
  std::mutex mu;
  RunOptions o;
  o.output = [&](const nlohmann::json& j) {
    std::lock_guard lock(mu);
    out.push_back(j);
  };
  const auto r = run_with(s, 1, false, o);
  ASSERT_EQ(r.requests.size(), 1u);
  EXPECT_TRUE(r.requests[0].open);
  EXPECT_EQ(r.operator_errors, 1u);
  const auto refused = std::find_if(out.begin(), out.end(), [](const nlohmann::json& j) {
    return j["type"] == "error" && j.value("command", "") == "bypass";
  });
  ASSERT_NE(refused, out.end());
  EXPECT_NE(
      (*refused)["error"].get<std::string>().find(
          "IsAgentAvailable cannot be bypassed: pattern weld_objects marks it safety-critical"),
      std::string::npos)
      << refused->dump();
  EXPECT_EQ(executed(r, 1), nullptr);
  EXPECT_EQ(exit_code(r), 4);
  EXPECT_EQ(balance(r).tasks_needing_operator, 1u);
}

TEST(SessionTest, ApprovingTheSecondPlanExecutesItsSteps) {
  // The operator's plans wait for approval: the weld's best plan is approved, and for the
  // pallet the second ranked one (the composite taken at its other grip point).
  const auto s = testing::parse_variant(
      testing::replaced(testing::case_study_text(), {{kScriptEnd, kScriptEnd + R"(
  - {time_s: 0.5, command: approval, on: true}
  - {when_request: 1, command: approve, alternative: 1}
  - {when_request: 2, command: approve, alternative: 2})"}}));
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const auto r = run_with(s, seed);
    ASSERT_EQ(r.requests.size(), 2u) << summary_text(r);
    const auto& q = r.requests[1];
    EXPECT_EQ(q.kind, Request::Kind::kApproval);
    ASSERT_GE(q.proposals.size(), 2u);
    EXPECT_LE(q.proposals[0].makespan_s, q.proposals[1].makespan_s);  // ranked
    const TaskRun* proposed = nullptr;
    for (const auto& t : r.tasks) {
      if (t.task.seq == 2 && t.origin == "proposed") proposed = &t;
    }
    ASSERT_NE(proposed, nullptr);
    ASSERT_GE(proposed->plan.alternatives.size(), 1u);
    const auto& best = proposed->plan;
    const auto& second = best.alternatives[0];
    const auto* pallet = executed(r, 2);
    ASSERT_NE(pallet, nullptr);
    EXPECT_EQ(pallet->origin, "approved 2");
    // What was executed is the second plan, step by step (robot, primitive, object, grip point,
    // target), and it is not the best plan.
    ASSERT_EQ(pallet->plan.steps.size(), second.steps.size());
    bool differs = false;
    for (std::size_t i = 0; i < second.steps.size(); ++i) {
      const auto& a = pallet->plan.steps[i];
      const auto& b = second.steps[i];
      EXPECT_EQ(a.id, b.id);
      EXPECT_EQ(a.robot, b.robot);
      EXPECT_EQ(a.primitive.kind, b.primitive.kind);
      EXPECT_EQ(a.primitive.object, b.primitive.object);
      EXPECT_EQ(a.grip_point, b.grip_point);
      EXPECT_TRUE(a.primitive.target.isApprox(b.primitive.target));
      if (i < best.steps.size()) {
        differs = differs || a.robot != best.steps[i].robot ||
                  a.grip_point != best.steps[i].grip_point ||
                  !a.primitive.target.isApprox(best.steps[i].primitive.target);
      }
    }
    EXPECT_TRUE(differs);
    ASSERT_EQ(pallet->execution->steps.size(), second.steps.size());
    for (const auto& done : pallet->execution->steps) {
      auto it = std::find_if(second.steps.begin(), second.steps.end(),
                             [&](const planner::PlanStep& p) { return p.id == done.id; });
      ASSERT_NE(it, second.steps.end()) << done.id;
      EXPECT_EQ(it->robot, done.robot) << done.id;
    }
    EXPECT_FALSE(q.proposals[1].differences.empty());
    expect_completed(r, "seed " + std::to_string(seed));
  }
}

TEST(SessionTest, AnInterruptedWeldIsPlannedAgainAndEndsOnThePallet) {
  const auto s = testing::parse_variant(
      testing::replaced(testing::case_study_text(), {{kScriptEnd, kScriptEnd + R"(
  - {time_s: 7.0, command: interrupt, task: 1}
  - {when_request: 1, command: retry})"}}));
  for (std::uint64_t seed = 1; seed <= kSeeds + 1; ++seed) {
    const bool threads = seed == kSeeds + 1;
    const auto where = threads ? std::string("threads") : "seed " + std::to_string(seed);
    const auto r = run_with(s, seed, threads);
    ASSERT_GE(r.requests.size(), 1u) << where;
    EXPECT_EQ(r.requests[0].kind, Request::Kind::kInterrupted) << where;
    const TaskRun* first = nullptr;
    for (const auto& t : r.tasks) {
      if (t.task.seq == 1 && t.execution && !first) first = &t;
    }
    ASSERT_NE(first, nullptr);
    EXPECT_TRUE(first->execution->interrupted);
    // Nothing started after the interrupt.
    for (const auto& st : first->execution->steps)
      EXPECT_LE(st.outcome.start_s, 7.0 + 1e-9) << st.id;
    expect_completed(r, where);
  }
}

// Thesis 5.5: the robot that places the composite may be one that still holds it. The operator
// stops the weld task once the weld is made (the holders keep what they hold) and cancels the
// rest; when the composite's wireframe goes to the pallet, robot_1 carries it from where it holds
// it (no approach, no grasp), and robot_2 lets go first and gets clear.
TEST(SessionTest, AHolderStillHoldingTheCompositeCarriesItToThePallet) {
  const auto s = testing::parse_variant(
      testing::replaced(testing::case_study_text(), {{kScriptEnd, kScriptEnd + R"(
  - {time_s: 11.0, command: interrupt, task: 1, then: cancel})"}}));
  // The same placement from the composite nobody holds any more (the case study as shipped).
  const auto usual = run_with(testing::parse_variant(testing::case_study_text()), 1);
  const TaskRun* from_free = executed(usual, 2);
  ASSERT_NE(from_free, nullptr);
  for (std::uint64_t seed = 1; seed <= kSeeds + 1; ++seed) {
    const bool threads = seed == kSeeds + 1;
    const auto where = threads ? std::string("threads") : "seed " + std::to_string(seed);
    const auto r = run_with(s, seed, threads);
    const TaskRun* weld = executed(r, 1);
    const TaskRun* place = executed(r, 2);
    ASSERT_NE(weld, nullptr) << where;
    ASSERT_NE(place, nullptr) << where;
    EXPECT_TRUE(weld->execution->interrupted) << where;
    const auto& steps = place->plan.steps;
    const auto first_of = [&](const std::string& robot) {
      return std::find_if(steps.begin(), steps.end(),
                          [&](const planner::PlanStep& x) { return x.robot == robot; });
    };
    const auto carrier = first_of("robot_1");
    const auto other = first_of("robot_2");
    ASSERT_NE(carrier, steps.end()) << where;
    ASSERT_NE(other, steps.end()) << where;
    for (const auto& x : steps) {
      EXPECT_FALSE(x.robot == "robot_1" && x.primitive.kind == planner::StepKind::kGrasp) << where;
      EXPECT_NE(x.robot, "robot_3") << where;
    }
    // robot_2 lets go before robot_1 moves the composite.
    EXPECT_EQ(other->primitive.kind, planner::StepKind::kRelease) << where;
    EXPECT_EQ(carrier->primitive.object, "metal_part_1+metal_part_2") << where;
    EXPECT_TRUE(names(carrier->after, other->id.str())) << where;
    ASSERT_TRUE(place->execution->ok) << where << ": " << place->execution->failure;
    // Cheaper than reaching for it and grasping it again.
    EXPECT_LT(place->plan.makespan_s, from_free->plan.makespan_s - 0.3) << where;
    expect_completed(r, where, 1);  // the weld task was cancelled once the weld was made
  }
}

TEST(SessionTest, AFailureAfterTheWeldAsksTheOperatorAndNeverLosesThePart) {
  // robot_2 is lost once it has held metal_part_1 for the weld (its 7th step): its release
  // fails after the weld was made.
  const std::string faults = "\nfaults:\n  - {robot: robot_2, event: unavailable, after_steps: 7}";
  const auto lost = testing::parse_variant(
      testing::replaced(testing::case_study_text(), {{kScriptEnd, kScriptEnd + faults}}));
  const auto back = testing::parse_variant(testing::replaced(
      testing::case_study_text(),
      {{kScriptEnd, kScriptEnd +
                        "\n  - {when_request: 1, command: robot_available, robot: robot_2, "
                        "available: true}" +
                        faults}}));
  for (std::uint64_t seed = 1; seed <= kSeeds; ++seed) {
    const auto where = "seed " + std::to_string(seed);
    auto r = run_with(lost, seed);
    const auto text = summary_text(r);
    EXPECT_EQ(text.find("no object 'metal_part_1'"), std::string::npos) << text;
    ASSERT_GE(r.requests.size(), 1u) << text;
    const auto& q = r.requests[0];
    EXPECT_EQ(q.task, 1u);
    EXPECT_EQ(q.kind, Request::Kind::kExecution);
    EXPECT_NE(q.message.find("robot_2 is unavailable"), std::string::npos) << q.message;
    EXPECT_NE(q.message.find("goal holds"), std::string::npos) << q.message;
    EXPECT_TRUE(q.open);
    // The weld was made and deduction knows the composite; no attempt planned the weld again.
    EXPECT_NE(object(r, "metal_part_1+metal_part_2"), nullptr);
    for (const auto& t : r.tasks) {
      if (t.task.seq == 1 && t.attempt > 1) {
        EXPECT_EQ(t.origin, "remainder") << where;
      }
    }
    EXPECT_EQ(exit_code(r), 4) << text;

    r = run_with(back, seed);
    ASSERT_GE(r.requests.size(), 1u);
    EXPECT_FALSE(r.requests[0].open);
    expect_completed(r, where + " (robot_2 back)");
  }
}

TEST(SessionTest, AReloadWithABrokenPatternKeepsTheOldOnesAndAGoodOneIsUsedNext) {
  const auto dir = fs::temp_directory_path() / ("mrs_reload_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "scenarios");
  fs::copy(fs::path(MRS_SOURCE_DIR) / "config/patterns", dir / "patterns");
  fs::copy(fs::path(MRS_SOURCE_DIR) / "config/nets", dir / "nets");
  fs::copy(fs::path(MRS_SOURCE_DIR) / "config/robots", dir / "robots");
  const auto weld_file = (dir / "patterns/weld_objects.yaml").string();
  const auto original = testing::read_file(weld_file);
  const auto s = testing::parse_variant(
      testing::replaced(testing::case_study_text(), {{kScriptEnd, kScriptEnd + R"(
  - {time_s: 0.5, command: reload})"}}),
      (dir / "scenarios").string());
  auto write = [&](const std::string& text) { std::ofstream(weld_file) << text; };
  std::vector<nlohmann::json> out;
  std::mutex mu;
  RunOptions o;
  o.output = [&](const nlohmann::json& j) {
    std::lock_guard lock(mu);
    out.push_back(j);
  };

  // Broken: the reload is refused with the file's place, the old patterns stay.
  write(original + "\nunary: [\n");
  auto r = run_with(s, 1, false, o);
  EXPECT_TRUE(r.reloads.empty());
  EXPECT_EQ(r.operator_errors, 1u);
  const auto refused = std::find_if(out.begin(), out.end(), [](const nlohmann::json& j) {
    return j.value("command", "") == "reload" && !j.value("ok", true);
  });
  ASSERT_NE(refused, out.end());
  EXPECT_NE((*refused)["error"].get<std::string>().find(weld_file + ":"), std::string::npos)
      << refused->dump();
  expect_completed(r, "broken reload");

  // Good and changed (the weld takes 3 s): the next task is planned with it.
  write(testing::replaced(original, {{"    composite: ?composite\n    duration_s: 2.0",
                                      "    composite: ?composite\n    duration_s: 3.0"}}));
  r = run_with(s, 1, false, o);
  ASSERT_EQ(r.reloads.size(), 1u);
  EXPECT_TRUE(r.reloads[0].applied);
  EXPECT_EQ(r.reloads[0].from_task, 1u);
  const auto* weld = executed(r, 1);
  ASSERT_NE(weld, nullptr);
  const auto step =
      std::find_if(weld->plan.steps.begin(), weld->plan.steps.end(),
                   [](const auto& x) { return x.primitive.kind == planner::StepKind::kWeld; });
  ASSERT_NE(step, weld->plan.steps.end());
  EXPECT_DOUBLE_EQ(step->primitive.duration_s, 3.0);
  expect_completed(r, "good reload");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mrs::session
