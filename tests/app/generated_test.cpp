// Generated cells (`mrs generate`) run end to end: stations work side by side, every task and
// event is accounted for, and the same seed gives the same file and the same outcome.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "mrs/config/generate.hpp"
#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"

namespace mrs::session {
namespace {

config::GenerateOptions two_stations() {
  config::GenerateOptions g;
  g.robots = 6;
  g.parts = 12;
  g.operators = 2;
  g.seed = 1;
  g.config_dir = std::string(MRS_SOURCE_DIR) + "/config";
  return g;
}

config::Scenario load(const config::GenerateOptions& g) {
  auto s = config::parse_scenario(config::generate_scenario(g), "generated.yaml", MRS_SOURCE_DIR);
  EXPECT_TRUE(s) << s.error().to_string();
  return std::move(*s);
}

/// [first step's start, last step's end] of an execution, in simulated time.
std::pair<double, double> span(const sim::ExecutionReport& e) {
  double lo = 1e18, hi = -1e18;
  for (const auto& s : e.steps) {
    lo = std::min(lo, s.outcome.start_s);
    hi = std::max(hi, s.outcome.end_s);
  }
  return {lo, hi};
}

TEST(GeneratedCellTest, TheSameOptionsGiveTheSameFile) {
  const auto g = two_stations();
  EXPECT_EQ(config::generate_scenario(g), config::generate_scenario(g));
  auto other = g;
  other.seed = 2;
  EXPECT_NE(config::generate_scenario(g), config::generate_scenario(other));
  const auto s = load(g);
  EXPECT_EQ(s.model.robots.size(), 6u);
  // Three pallets per station, and as many assemblies per station at most.
  EXPECT_EQ(std::count_if(s.model.locations.begin(), s.model.locations.end(),
                          [](const core::LocationSpec& l) { return l.kind == "pallet"; }),
            6);
  EXPECT_EQ(config::generated_assemblies(g), 4);
}

TEST(GeneratedCellTest, TwoStationsWorkSideBySideAndEverythingIsAccountedFor) {
  const auto s = load(two_stations());
  RunOptions o;
  o.deterministic = true;
  auto r = run(s, o);
  ASSERT_TRUE(r) << r.error().message;

  // Two assemblies per station: a weld and a move to a pallet each, all planned and executed.
  ASSERT_EQ(r->deduced.size(), 8u);
  ASSERT_EQ(r->tasks.size(), 8u);
  for (const auto& t : r->tasks) {
    ASSERT_EQ(t.plan.status, planner::Plan::Status::kPlanned) << t.task.action << " " << t.task.seq;
    ASSERT_TRUE(t.execution);
    EXPECT_TRUE(t.execution->ok) << t.execution->failure;
  }
  const auto b = balance(*r);
  EXPECT_EQ(b.events_in, 36u);
  EXPECT_EQ(b.events_handled, 36u);
  EXPECT_EQ(b.events_unaccounted, 0);
  EXPECT_EQ(b.tasks_done, 8u);
  EXPECT_EQ(b.tasks_unaccounted, 0);

  // The two stations' first welds (deduced at the same instant) are executed at the same time,
  // each by its own station's robots.
  const auto& w1 = r->tasks[0];
  const auto& w2 = r->tasks[1];
  ASSERT_EQ(w1.task.action, "Weld_Metal_Part");
  ASSERT_EQ(w2.task.action, "Weld_Metal_Part");
  const auto [a0, a1] = span(*w1.execution);
  const auto [b0, b1] = span(*w2.execution);
  EXPECT_LT(std::max(a0, b0), std::min(a1, b1))
      << "[" << a0 << ", " << a1 << "] and [" << b0 << ", " << b1 << "]";
  std::set<std::string> robots1, robots2;
  for (const auto& st : w1.plan.steps) robots1.insert(st.robot.str());
  for (const auto& st : w2.plan.steps) robots2.insert(st.robot.str());
  for (const auto& robot : robots1) EXPECT_FALSE(robots2.count(robot)) << robot;

  // Each composite is on a pallet of its own.
  std::map<std::string, int> on_pallet;
  for (const auto& obj : r->objects) {
    if (obj.id.find('+') != std::string::npos) ++on_pallet[obj.state];
  }
  EXPECT_EQ(on_pallet.size(), 4u);
  for (const auto& [state, n] : on_pallet) {
    EXPECT_EQ(state.rfind("on pallet_top_", 0), 0u) << state;
    EXPECT_EQ(n, 1) << state;
  }
}

// Issue "a plan whenever one exists": `mrs generate --robots 6 --parts 12 --operators 2 --seed 2`.
// Its second station's first weld was once refused (a false "cannot reach" of the sampled inverse
// kinematics), and its parts stayed on the welding location; the parts released there later must
// never count as their partners. Every weld names exactly two parts; every weld is planned, and
// one that needed the operator would have to be a proof.
TEST(GeneratedCellTest, WeldsNameTwoPartsAndOnlyImpossibleOnesNeedTheOperator) {
  auto g = two_stations();
  g.seed = 2;
  const auto s = load(g);
  RunOptions o;
  o.deterministic = true;
  auto r = run(s, o);
  ASSERT_TRUE(r) << r.error().message;
  int welds = 0, planned = 0;
  for (const auto& t : r->deduced) {
    if (t.action != "Weld_Metal_Part") continue;
    ++welds;
    EXPECT_EQ(t.objects.size(), 2U) << "task " << t.seq;
  }
  for (const auto& t : r->tasks) {
    if (t.task.action != "Weld_Metal_Part" || t.origin == "remainder") continue;
    if (t.plan.status == planner::Plan::Status::kPlanned) {
      ++planned;
      continue;
    }
    // A weld that needs the operator is one no binding of the patterns' choices can do.
    EXPECT_TRUE(t.plan.search.proof()) << "task " << t.task.seq << ": " << t.plan.search.stopped_by;
    ASSERT_TRUE(t.plan.user_request);
    EXPECT_NE(t.plan.user_request->message.find("every choice was tried"), std::string::npos)
        << t.plan.user_request->message;
  }
  EXPECT_GE(welds, 5);
  EXPECT_EQ(planned, welds);
  const auto b = balance(*r);
  EXPECT_EQ(b.events_unaccounted, 0);
  EXPECT_EQ(b.tasks_unaccounted, 0);
}

// Reach is a fact (docs/robots.md, "Inverse kinematics"): the generator puts every part within
// reach of a station's robots, and in generated cells of 10 robots every weld is planned (with
// the sampled inverse kinematics before, 8 of the welds of these and the 30-robot cells were
// refused as out of reach, wrongly). Changing only the seed (the scenario's `seed:` and the
// run's `--seed`) changes no plan: which tasks plan, their robots and estimated makespans.
TEST(GeneratedCellTest, EveryWeldIsPlannedAndTheSeedChangesNoPlan) {
  const auto outcome = [](const RunResult& r) {
    std::vector<std::string> out;
    for (const auto& t : r.tasks) {
      std::string line = t.task.action + " " + planner::to_string(t.plan.status) + " " +
                         fmt::format("{:.3f}", t.plan.makespan_s);
      for (const auto& st : t.plan.steps) line += " " + st.robot.str();
      out.push_back(std::move(line));
    }
    return out;
  };
  for (const std::uint64_t seed : {1U, 2U, 3U, 4U, 5U}) {
    config::GenerateOptions g;
    g.robots = 10;
    g.parts = 100;
    g.seed = seed;
    g.config_dir = std::string(MRS_SOURCE_DIR) + "/config";
    auto s = load(g);
    RunOptions o;
    o.deterministic = true;
    const auto r = run(s, o);
    ASSERT_TRUE(r) << r.error().message;
    int welds = 0;
    for (const auto& t : r->tasks) {
      if (t.task.action != "Weld_Metal_Part") continue;
      ++welds;
      EXPECT_EQ(t.plan.status, planner::Plan::Status::kPlanned)
          << "seed " << seed << ", task " << t.task.seq << " ("
          << (t.plan.search.proof() ? "proved" : "not proven")
          << "): " << (t.plan.user_request ? t.plan.user_request->message : t.plan.failure);
    }
    EXPECT_GE(welds, 9) << "seed " << seed;
    if (seed > 1) continue;  // the first cell again with other seeds
    s.seed = 77;
    RunOptions other = o;
    other.seed = 5;
    const auto again = run(s, other);
    ASSERT_TRUE(again) << again.error().message;
    EXPECT_EQ(outcome(*again), outcome(*r)) << "seed " << seed;
  }
}

TEST(GeneratedCellTest, EverySeedAndTheThreadPoolGiveTheSamePlans) {
  const auto s = load(two_stations());
  RunOptions det;
  det.deterministic = true;
  RunOptions threads;
  threads.threads = 2;
  auto a = run(s, det);
  auto b = run(s, threads);
  ASSERT_TRUE(a && b);
  // Tasks are planned side by side, so the order in which plans arrive may differ: compare by task.
  auto plans = [](const RunResult& r) {
    std::map<std::uint64_t, std::string> out;
    for (const auto& t : r.tasks) {
      std::string steps;
      for (const auto& st : t.plan.steps) steps += st.id.str() + ":" + st.robot.str() + " ";
      out[t.task.seq] += std::string(planner::to_string(t.plan.status)) + " " + steps +
                         (t.execution && t.execution->ok ? "ok" : "-");
    }
    return out;
  };
  EXPECT_EQ(plans(*a), plans(*b));
  for (std::uint64_t seed = 2; seed <= 4; ++seed) {
    det.seed = seed;
    auto c = run(s, det);
    ASSERT_TRUE(c);
    EXPECT_EQ(plans(*c), plans(*a)) << "seed " << seed;
  }
  EXPECT_EQ(balance(*b).events_unaccounted, 0);
  EXPECT_EQ(balance(*b).tasks_unaccounted, 0);
}

}  // namespace
}  // namespace mrs::session

namespace mrs::session {
namespace {

TEST(GeneratedCellTest, ARequestLeadsWithTheCauseTheOperatorCanFix) {
  // Two stations; station 2's welder robot_6 is marked unavailable. Its weld has two welders to
  // choose from: robot_6 (unavailable: robot_available fixes it) and robot_3 (out of reach of
  // station 2: nothing fixes it). The request leads with robot_6 and acts on IsAgentAvailable.
  auto s = load(two_stations());
  for (auto& r : s.model.robots) {
    if (r.id == "robot_6") r.available = false;
  }
  RunOptions o;
  o.deterministic = true;
  auto r = run(s, o);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_FALSE(r->requests.empty()) << summary_text(*r);
  const auto& q = r->requests.front();
  EXPECT_EQ(q.constraint, "IsAgentAvailable") << q.message;
  const auto colon = q.message.find(": ");
  ASSERT_NE(colon, std::string::npos) << q.message;
  EXPECT_EQ(q.message.substr(colon + 2, 8), "robot_6:") << q.message;
  EXPECT_LT(q.message.find("robot_6 is marked unavailable"), q.message.find("robot_3"))
      << q.message;
}

}  // namespace
}  // namespace mrs::session
