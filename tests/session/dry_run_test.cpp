// Issue "every plan offered can be executed": each offered plan (--alternatives 5) executed in
// the simulation from the state it was planned in, on the deterministic runtime: the case study,
// without parking_2, with its robots listed in other orders, and generated cells of 10 and 30
// robots; and the operator's approval of the weld's second plan executes that plan.

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "mrs/config/generate.hpp"
#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"
#include "support/case_study.hpp"

namespace mrs::session {
namespace {

const std::string kParking2 =
    "  - {name: parking_2, kind: parking, at: [0.35, 0.45, 0.0], size_m: [0.2, 0.2, 0.2]}\n";

RunOptions five_alternatives() {
  RunOptions o;
  o.solver.alternatives = 5;
  return o;
}

/// Every plan ran and succeeded; returns how many there were.
std::size_t expect_all_ok(const std::vector<DryRun>& runs, const std::string& where) {
  for (const auto& d : runs) {
    EXPECT_TRUE(d.executed && d.ok) << where << ": task " << d.task_seq << " " << d.action
                                    << " plan " << d.rank << ": " << d.failure;
  }
  return runs.size();
}

std::size_t dry_run(const config::Scenario& s, const std::string& where, bool by_rank = false) {
  spdlog::set_level(spdlog::level::warn);  // a run per plan: the progress log is noise here
  auto runs = dry_run_alternatives(s, five_alternatives(), {}, by_rank);
  EXPECT_TRUE(runs) << where << ": " << runs.error().message;
  if (!runs) return 0;
  const auto ranks = std::count_if(runs->begin(), runs->end(), [](auto& d) { return d.rank > 1; });
  EXPECT_GT(ranks, 0) << where << ": no alternative was offered";
  return expect_all_ok(*runs, where);
}

TEST(DryRunTest, EveryOfferedPlanOfTheCaseStudyAndItsVariantsExecutes) {
  const auto shipped = testing::case_study_text();
  const std::size_t n = dry_run(testing::parse_variant(shipped), "case study") +
                        dry_run(testing::parse_variant(testing::replaced(shipped, kParking2, "")),
                                "without parking_2");
  EXPECT_GE(n, 10u);
  // The robots listed in other orders: the search meets them in another order.
  for (int turn = 1; turn <= 2; ++turn) {
    auto s = testing::parse_variant(shipped);
    std::rotate(s.model.robots.begin(), s.model.robots.begin() + turn, s.model.robots.end());
    dry_run(s, fmt::format("robots rotated by {}", turn));
  }
}

/// A generated cell with about one assembly per station (weld, then pallet), an operator each.
config::Scenario generated(int robots, std::uint64_t seed) {
  config::GenerateOptions g;
  g.robots = robots;
  g.parts = robots;
  g.operators = robots / 3;
  g.seed = seed;
  g.config_dir = std::string(MRS_SOURCE_DIR) + "/config";
  return testing::parse_variant(config::generate_scenario(g));
}

TEST(DryRunTest, EveryOfferedPlanOfGeneratedCellsOfTenRobotsExecutes) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed)
    dry_run(generated(10, seed), fmt::format("10 robots seed {}", seed));
}

// One test per seed: ctest spreads them over the cores.
class ThirtyRobotDryRunTest : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(ThirtyRobotDryRunTest, EveryOfferedPlanExecutesRankByRank) {
  dry_run(generated(30, GetParam()), fmt::format("30 robots seed {}", GetParam()), true);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ThirtyRobotDryRunTest, ::testing::Values(1, 2, 3, 4, 5));

TEST(DryRunTest, WithoutParking2TheFirstPlanExecutesAtTheFirstAttempt) {
  RunOptions o;
  o.deterministic = true;
  auto r =
      run(testing::parse_variant(testing::replaced(testing::case_study_text(), kParking2, "")), o);
  ASSERT_TRUE(r) << r.error().message;
  for (const auto& t : r->tasks) {
    EXPECT_EQ(t.attempt, 1) << "task " << t.task.seq << " was planned again: " << t.repairs;
    ASSERT_TRUE(t.execution) << "task " << t.task.seq;
    EXPECT_TRUE(t.execution->ok) << t.execution->failure;
  }
  EXPECT_EQ(r->tasks.size(), 2u) << summary_text(*r);
  EXPECT_EQ(exit_code(*r), 0);
}

TEST(DryRunTest, TheWeldsSecondPlanApprovedByTheOperatorIsThePlanExecuted) {
  const std::string end =
      "  - {time_s: 61.0, operator: operator_1, event: release, object: metal_part_1+metal_part_2}";
  const auto s = testing::parse_variant(testing::replaced(testing::case_study_text(), end, end + R"(
  - {time_s: 0.5, command: approval, on: true}
  - {when_request: 1, command: approve, alternative: 2}
  - {when_request: 2, command: approve, alternative: 1})"));
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    RunOptions o;
    o.deterministic = true;
    o.seed = seed;
    auto r = run(s, o);
    ASSERT_TRUE(r) << r.error().message;
    const TaskRun* proposed = nullptr;
    std::vector<const TaskRun*> executed;
    for (const auto& t : r->tasks) {
      if (t.task.seq != 1) continue;
      if (t.origin == "proposed") proposed = &t;
      if (t.execution) executed.push_back(&t);
    }
    ASSERT_NE(proposed, nullptr) << summary_text(*r);
    ASSERT_GE(proposed->plan.alternatives.size(), 1u);
    // One execution, the approved plan, with no failure.
    ASSERT_EQ(executed.size(), 1u) << summary_text(*r);
    EXPECT_EQ(executed[0]->origin, "approved 2");
    EXPECT_TRUE(executed[0]->execution->ok) << executed[0]->execution->failure;
    const auto& second = proposed->plan.alternatives[0];
    ASSERT_EQ(executed[0]->plan.steps.size(), second.steps.size());
    for (std::size_t i = 0; i < second.steps.size(); ++i) {
      EXPECT_EQ(executed[0]->plan.steps[i].robot, second.steps[i].robot);
      EXPECT_EQ(executed[0]->plan.steps[i].after, second.steps[i].after);
    }
    EXPECT_EQ(r->requests.size(), 2u) << summary_text(*r);
    EXPECT_EQ(exit_code(*r), 0);
  }
}

}  // namespace
}  // namespace mrs::session
