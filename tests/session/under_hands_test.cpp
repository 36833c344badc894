// Issue "the session holds up under what a person does": an interrupt at any moment, then
// replan, finishes both tasks with no request (a held obstacle is put down by the cell itself);
// a hand move of the held obstacle, then one retry, completes; failed executions, not plans, are
// what --max-attempts counts.

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <fstream>
#include <iterator>

#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"
#include "support/case_study.hpp"

namespace mrs::session {
namespace {

/// The case study with `extra` after its script (commands, then optionally a faults section).
config::Scenario with(const std::string& extra) {
  return testing::case_study_variant({testing::AfterScript{extra}});
}

RunResult run_it(const config::Scenario& s, bool threads, std::uint64_t seed = 1) {
  RunOptions o;
  o.deterministic = !threads;
  o.seed = seed;
  auto r = run(s, o);
  EXPECT_TRUE(r) << r.error().message;
  return r ? std::move(*r) : RunResult{};
}

/// Both tasks done, the composite on the pallet, no request, nothing lost, exit 0.
void expect_done_without_asking(const RunResult& r, const std::string& where) {
  const auto b = balance(r);
  EXPECT_EQ(b.tasks_deduced, 2u) << where;
  EXPECT_EQ(b.tasks_done, 2u) << where << "\n" << summary_text(r);
  EXPECT_EQ(b.tasks_unaccounted, 0) << where;
  EXPECT_EQ(b.events_unaccounted, 0) << where;
  EXPECT_TRUE(r.requests.empty()) << where << ": " << r.requests.front().message;
  bool on_pallet = false;
  for (const auto& o : r.objects) {
    if (o.id == "metal_part_1+metal_part_2") on_pallet = o.state == "on pallet_top";
    EXPECT_EQ(o.state.rfind("held by", 0), std::string::npos) << where << ": " << o.id;
  }
  EXPECT_TRUE(on_pallet) << where;
  EXPECT_EQ(exit_code(r), 0) << where;
}

TEST(UnderHandsTest, AnInterruptAtAnyMomentOfTheWeldThenReplanFinishesWithoutAsking) {
  spdlog::set_level(spdlog::level::warn);
  // The weld's plan runs from 4.0 s to about 14.2 s; robot_1 carries the obstacle from 5.0 s
  // to 6.6 s. Every 0.25 s, on the deterministic runtime.
  int held_obstacle = 0;
  for (int k = 0; k <= 42; ++k) {
    const double t = 4.0 + 0.25 * k;
    const auto r = run_it(
        with(fmt::format("\n  - {{time_s: {:.2f}, command: interrupt, task: 1, then: replan}}", t)),
        false);
    const auto where = fmt::format("interrupted at {:.2f} s", t);
    expect_done_without_asking(r, where);
    for (const auto& run : r.tasks) {
      for (const auto& e : run.plan.explanation)
        held_obstacle += e.constraint == "Put_Down(obstacle)";
    }
  }
  EXPECT_GT(held_obstacle, 0) << "no interrupt came while a robot held the obstacle";
  // A sample on the thread pool: where the interrupt lands is up to the threads' timing.
  for (const double t : {4.2, 5.1, 5.4, 5.8, 6.3, 7.0, 8.4, 9.9, 11.1, 12.6}) {
    const auto r = run_it(
        with(fmt::format("\n  - {{time_s: {:.2f}, command: interrupt, task: 1, then: replan}}", t)),
        true);
    expect_done_without_asking(r, fmt::format("threads, interrupted at {:.2f} s", t));
  }
}

TEST(UnderHandsTest, AHandMoveOfTheHeldObstacleThenOneRetryCompletes) {
  spdlog::set_level(spdlog::level::warn);
  // The operator stops the weld while robot_1 carries the obstacle, takes it out of the gripper
  // by hand, and answers retry: the plan made then knows it is free, and it is the last.
  for (const bool threads : {false, true}) {
    const auto r = run_it(with(R"(
  - {time_s: 5.5, command: interrupt, task: 1, then: ask}
  - {time_s: 8.0, command: retry, request: 1}
faults:
  - {event: moved_by_hand, object: obstacle, time_s: 7.0, to: [1.2, -0.6, 0.06]})"),
                          threads);
    const auto where = threads ? std::string("threads") : std::string("deterministic");
    ASSERT_EQ(r.requests.size(), 1u) << where << "\n" << summary_text(r);
    EXPECT_EQ(r.requests[0].kind, Request::Kind::kInterrupted) << where;
    int failed = 0;
    for (const auto& t : r.tasks) {
      if (t.execution && !t.execution->ok && !t.execution->interrupted) ++failed;
    }
    EXPECT_EQ(failed, 0) << where << "\n" << summary_text(r);
    const auto b = balance(r);
    EXPECT_EQ(b.tasks_done, 2u) << where;
    EXPECT_EQ(b.requests_open, 0u) << where;
    EXPECT_EQ(exit_code(r), 0) << where;
  }
}

TEST(UnderHandsTest, MaxAttemptsCountsFailedExecutionsNotInterrupts) {
  spdlog::set_level(spdlog::level::warn);
  // Two interrupts (each replanned) and then one failed grasp: with --max-attempts 2 the
  // failure is repaired by the cell, as the first failed execution, not handed to the operator.
  auto s = with(R"(
  - {time_s: 4.5, command: interrupt, task: 1, then: replan}
  - {time_s: 6.5, command: interrupt, task: 1, then: replan}
faults:
  - {event: grasp_fails, object: metal_part_2, time_s: 7.0})");
  RunOptions o;
  o.deterministic = true;
  o.max_attempts = 2;
  auto r = run(s, o);
  ASSERT_TRUE(r) << r.error().message;
  int failed = 0, attempts = 0;
  for (const auto& t : r->tasks) {
    if (t.task.seq != 1) continue;
    attempts = std::max(attempts, t.attempt);
    if (t.execution && !t.execution->ok && !t.execution->interrupted) ++failed;
  }
  EXPECT_EQ(failed, 1) << summary_text(*r);
  EXPECT_GE(attempts, 4) << summary_text(*r);
  EXPECT_TRUE(r->requests.empty()) << r->requests.front().message;
  EXPECT_EQ(exit_code(*r), 0) << summary_text(*r);
}

}  // namespace
}  // namespace mrs::session

namespace mrs::session {
namespace {

const std::string kPart2Drag =
    "event: drag, object: metal_part_2, to: welding_location, offset_m: [-0.08, 0, 0]}";

/// The case study with its script's lines edited (each `from` must occur) and `extra` after it.
config::Scenario edited_with(const std::vector<std::pair<std::string, std::string>>& edits,
                             const std::string& extra) {
  std::vector<testing::TextEdit> all;
  for (const auto& [from, to] : edits) all.emplace_back(testing::Replace{from, to});
  all.emplace_back(testing::AfterScript{extra});
  return testing::case_study_variant(all);
}

const std::string kPallet =
    "  - {time_s: 60.0, operator: operator_1, event: select, object: "
    "metal_part_1+metal_part_2}";

/// metal_part_2 dragged again at `t` s to `offset` from the welding location.
std::string drag_part_2(double t, const std::string& offset) {
  return fmt::format(
      "  - {{time_s: {:.1f}, operator: operator_1, event: select, object: metal_part_2}}\n"
      "  - {{time_s: {:.1f}, operator: operator_1, event: drag, object: metal_part_2, to: "
      "welding_location, offset_m: {}}}\n"
      "  - {{time_s: {:.1f}, operator: operator_1, event: release, object: metal_part_2}}\n",
      t, t + 0.5, offset, t + 1.0);
}

/// Both tasks done, `merged` drags folded into them, the composite on the pallet, exit 0.
void expect_welded_and_placed(const RunResult& r, std::uint64_t merged, const std::string& where) {
  const auto b = balance(r);
  EXPECT_EQ(b.tasks_done, 2u) << where << "\n" << summary_text(r);
  EXPECT_EQ(b.tasks_merged, merged) << where;
  EXPECT_EQ(b.tasks_failed, 0u) << where;
  EXPECT_EQ(b.tasks_unaccounted, 0) << where;
  EXPECT_EQ(b.events_unaccounted, 0) << where;
  EXPECT_EQ(b.requests_open, 0u) << where;
  bool on_pallet = false;
  for (const auto& o : r.objects)
    on_pallet |= o.id == "metal_part_1+metal_part_2" && o.state == "on pallet_top";
  EXPECT_TRUE(on_pallet) << where;
  EXPECT_EQ(exit_code(r), 0) << where;
}

TEST(WireframeRulesTest, ANearMissCorrectedByADragThenRetryWelds) {
  spdlog::set_level(spdlog::level::warn);
  // metal_part_2's wireframe 2.5 cm from aligned: the spots do not meet and a request opens.
  // The operator drags it to the aligned pose (a correction of task 1, not a task of its own)
  // and answers retry: the weld runs, then the composite goes to the pallet.
  const auto s =
      edited_with({{kPart2Drag,
                    "event: drag, object: metal_part_2, to: welding_location, offset_m: [-0.055, "
                    "0, 0]}"},
                   {kPallet, drag_part_2(7.0, "[-0.08, 0, 0]") + kPallet}},
                  "\n  - {time_s: 9.0, command: retry, request: 1}");
  for (const bool threads : {false, true}) {
    const auto r = run_it(s, threads);
    const auto where = threads ? std::string("threads") : std::string("deterministic");
    ASSERT_EQ(r.requests.size(), 1u) << where << "\n" << summary_text(r);
    expect_welded_and_placed(r, 1, where);
  }
}

TEST(WireframeRulesTest, ADragWhileThePlanAwaitsApprovalPlansAgainForApproval) {
  spdlog::set_level(spdlog::level::warn);
  // The weld's plan waits for approval; the operator moves metal_part_2's wireframe 1 cm along
  // the seam: the approval request closes, and the plan offered next is made for the new goal.
  const auto s = edited_with({{kPallet, drag_part_2(5.0, "[-0.08, 0.01, 0]") + kPallet}}, R"(
  - {time_s: 0.5, command: approval, on: true}
  - {when_request: 2, command: approve, alternative: 1}
  - {when_request: 3, command: approve, alternative: 1})");
  const auto r = run_it(s, false);
  ASSERT_EQ(r.requests.size(), 3u) << summary_text(r);
  EXPECT_EQ(r.requests[0].kind, Request::Kind::kApproval);
  EXPECT_NE(r.requests[0].closed_by.find("the goal changed"), std::string::npos)
      << r.requests[0].closed_by;
  expect_welded_and_placed(r, 1, "approval");
}

TEST(WireframeRulesTest, ADragOfAPartOfTheExecutingWeldIsOvertakenByIt) {
  spdlog::set_level(spdlog::level::warn);
  // While the robots weld, the operator drags metal_part_2 elsewhere: a task of its own, behind
  // the weld; the weld makes the part a composite's, so that drag is merged, not a failure.
  const auto s = edited_with({{kPallet, drag_part_2(7.0, "[-0.08, 0.05, 0]") + kPallet}}, "");
  for (const bool threads : {false, true}) {
    const auto r = run_it(s, threads);
    expect_welded_and_placed(r, 1, threads ? "threads" : "deterministic");
  }
}

TEST(WireframeRulesTest, ADragOfAPartInsideAcompositeIsRejected) {
  spdlog::set_level(spdlog::level::warn);
  const auto s = edited_with(
      {}, "\n" + [] {
        auto lines = drag_part_2(70.0, "[0, 0, 0]");
        lines.pop_back();
        return lines;
      }());
  const auto r = run_it(s, false);
  ASSERT_EQ(r.rejected.size(), 3u) << summary_text(r);
  for (const auto& e : r.rejected) {
    EXPECT_EQ(e.reason,
              "unknown object: metal_part_2 is now part of metal_part_1+metal_part_2; drag "
              "metal_part_1+metal_part_2 to move it");
  }
  expect_welded_and_placed(r, 0, "a part of the composite");
}

}  // namespace
}  // namespace mrs::session
