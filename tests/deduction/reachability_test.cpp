// Reachability analysis on nets with answers known by hand (tests/data and nets built here).
// The Model Checking Contest models are in tests/corpus/mcc_test.cpp.

#include <gtest/gtest.h>

#include <fstream>

#include "cli.hpp"
#include "mrs/deduction/net_report.hpp"
#include "mrs/deduction/pnml.hpp"
#include "mrs/deduction/reachability.hpp"
#include "reachability_checks.hpp"
#include "test_data.hpp"

namespace mrs::deduction {
namespace {

const std::string kTwoPhilosophers = mrs::testing::test_data() + "/nets/two_philosophers.pnml";

TEST(ReachabilityTest, TwoPhilosophersHaveTheirKnownAnswers) {
  auto net = read_pnml_file(kTwoPhilosophers);
  ASSERT_TRUE(net) << net.error().to_string();
  const auto r = analyse_reachability(*net);
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.states, 6U);
  EXPECT_EQ(r.edges, 8U);
  EXPECT_EQ(r.max_tokens_in_place, 1U);
  EXPECT_TRUE(r.deadlock);
  EXPECT_TRUE(r.quasi_live);
  EXPECT_FALSE(r.live);
}

TEST(ReachabilityTest, DeadlockWitnessIsAShortestFiringSequence) {
  auto net = read_pnml_file(kTwoPhilosophers);
  ASSERT_TRUE(net);
  const auto r = analyse_reachability(*net);
  ASSERT_TRUE(r.deadlock);
  // Each philosopher takes the left fork: two firings, and no shorter way exists.
  EXPECT_EQ(r.deadlock_witness.size(), 2U);
  test_support::expect_witness_reaches_the_deadlock(*net, r);
}

// A net of one-token steps: places, each with its initial tokens, and transitions each moving a
// token from one place to another ("from>to").
PtNet steps(std::vector<std::pair<std::string, std::uint32_t>> places,
            std::vector<std::string> moves) {
  PtNet net;
  for (const auto& [id, tokens] : places) net.add_place(id, tokens);
  for (const auto& m : moves) {
    const auto gt = m.find('>');
    const auto t = net.add_transition(m);
    net.add_input(t, *net.find_place(m.substr(0, gt)));
    net.add_output(t, *net.find_place(m.substr(gt + 1)));
  }
  return net;
}

// A ring of `n` places with `tokens` tokens going round: C(n + tokens - 1, tokens) markings.
PtNet ring(int n, std::uint32_t tokens) {
  std::vector<std::pair<std::string, std::uint32_t>> places;
  std::vector<std::string> moves;
  for (int i = 0; i < n; ++i) {
    places.emplace_back("p" + std::to_string(i), i == 0 ? tokens : 0);
    moves.push_back("p" + std::to_string(i) + ">p" + std::to_string((i + 1) % n));
  }
  return steps(places, moves);
}

// Several threads give the very report one thread gives: states are numbered alike, so the
// witness is the same too. Every level is split, however small.
TEST(ReachabilityTest, ThreadsDoNotChangeTheAnswer) {
  auto philosophers = read_pnml_file(kTwoPhilosophers);
  ASSERT_TRUE(philosophers);
  std::vector<PtNet> nets;
  nets.push_back(std::move(*philosophers));
  nets.push_back(ring(6, 5));  // 252 markings
  nets.push_back(steps({{"a", 40}, {"b", 0}, {"c", 0}}, {"a>b", "b>c"}));
  for (const auto& net : nets) {
    const auto one = analyse_reachability(net);
    const auto three = analyse_reachability(net, {.threads = 3, .min_parallel_level = 1});
    EXPECT_EQ(reachability_json(net, one), reachability_json(net, three));
    EXPECT_EQ(one.place_bounds, three.place_bounds);
    EXPECT_EQ(one.deadlock_marking, three.deadlock_marking);
    const auto limited =
        analyse_reachability(net, {.max_states = 100, .threads = 2, .min_parallel_level = 1});
    const auto limited_one = analyse_reachability(net, {.max_states = 100});
    EXPECT_EQ(reachability_json(net, limited), reachability_json(net, limited_one));
  }
}

TEST(ReachabilityTest, RingHasTheCombinatorialCount) {
  const auto r = analyse_reachability(ring(6, 5));
  EXPECT_EQ(r.states, 252U);  // C(10, 5)
  EXPECT_EQ(r.max_tokens_in_place, 5U);
  EXPECT_FALSE(r.deadlock);
  EXPECT_TRUE(r.live);
}

TEST(ReachabilityTest, StateLimitSaysTheReportIsIncomplete) {
  const auto net = ring(6, 5);
  const auto r = analyse_reachability(net, {.max_states = 100});
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.states, 100U);
  EXPECT_NE(reachability_text(net, r).find("INCOMPLETE"), std::string::npos);
}

// Liveness when the graph is not one strongly connected component (the search over terminal
// components) and when it is (the sweeps back to the initial marking).
TEST(ReachabilityTest, LivenessLooksAtEveryTerminalComponent) {
  // A token in `start` goes left or right and then loops there for ever: two terminal
  // components, each with one transition, no deadlock, every transition fires.
  const auto r =
      analyse_reachability(steps({{"start", 1}, {"left", 0}, {"right", 0}},
                                 {"start>left", "start>right", "left>left", "right>right"}));
  EXPECT_EQ(r.states, 3U);
  EXPECT_EQ(r.edges, 4U);
  EXPECT_FALSE(r.deadlock);
  EXPECT_TRUE(r.quasi_live);
  EXPECT_FALSE(r.live);
  EXPECT_EQ(r.terminal_sccs, 2U);

  // Both ways lead back to the start: one component holding every transition.
  const auto live =
      analyse_reachability(steps({{"a", 1}, {"b", 0}, {"c", 0}}, {"a>b", "a>c", "b>a", "c>a"}));
  EXPECT_TRUE(live.live);
  EXPECT_EQ(live.terminal_sccs, 1U);

  // A first step that never comes back: the one terminal component lacks it.
  const auto once =
      analyse_reachability(steps({{"p0", 1}, {"p1", 0}, {"p2", 0}}, {"p0>p1", "p1>p2", "p2>p1"}));
  EXPECT_TRUE(once.quasi_live);
  EXPECT_FALSE(once.deadlock);
  EXPECT_FALSE(once.live);
  EXPECT_EQ(once.terminal_sccs, 1U);
}

TEST(ReachabilityTest, WideTokenCountsAreExploredExactly) {
  // 300 tokens do not fit in an 8-bit cell: the exploration must widen, not wrap.
  PtNet net;
  const auto a = net.add_place("a", 300);
  const auto b = net.add_place("b");
  const auto t = net.add_transition("t");
  net.add_input(t, a);
  net.add_output(t, b);
  const auto r = analyse_reachability(net);
  EXPECT_EQ(r.states, 301U);
  EXPECT_EQ(r.max_tokens_in_place, 300U);
  EXPECT_TRUE(r.deadlock);
  EXPECT_EQ(r.deadlock_witness.size(), 300U);
}

// Places that can never hold a token and transitions that can never fire are left out of the
// exploration; the report still speaks of the whole net, in its own numbering.
TEST(ReachabilityTest, ThePartThatNeverActsIsReportedAsTheWholeNet) {
  PtNet net;
  const auto never = net.add_place("never");  // no transition puts a token here
  const auto a = net.add_place("a", 1);
  const auto b = net.add_place("b");
  const auto out = net.add_place("out");
  const auto dead = net.add_transition("dead");
  net.add_input(dead, never);
  net.add_output(dead, out);
  const auto go = net.add_transition("go");
  net.add_input(go, a);
  net.add_output(go, b);
  const auto both = net.add_transition("both");  // needs `never` as well
  net.add_input(both, b);
  net.add_input(both, never);
  net.add_output(both, a);
  const auto r = analyse_reachability(net);
  EXPECT_EQ(r.states, 2U);
  EXPECT_EQ(r.edges, 1U);
  EXPECT_EQ(r.place_bounds, (std::vector<std::uint32_t>{0, 1, 1, 0}));
  EXPECT_EQ(r.dead_transitions, (std::vector<std::uint32_t>{dead, both}));
  EXPECT_FALSE(r.quasi_live);
  ASSERT_TRUE(r.deadlock);
  EXPECT_EQ(r.deadlock_witness, (std::vector<std::uint32_t>{go}));
  EXPECT_EQ(r.deadlock_marking, (Marking{0, 0, 1, 0}));
  test_support::expect_witness_reaches_the_deadlock(net, r);
  EXPECT_FALSE(r.live);
  EXPECT_FALSE(r.terminal_sccs.has_value());

  // Going back and forth: no deadlock, but the dead transitions still make the net not live,
  // without the search over components.
  const auto back = net.add_transition("back");
  net.add_input(back, b);
  net.add_output(back, a);
  const auto cycle = analyse_reachability(net);
  EXPECT_FALSE(cycle.deadlock);
  EXPECT_EQ(cycle.dead_transitions, (std::vector<std::uint32_t>{dead, both}));
  EXPECT_FALSE(cycle.live);
  EXPECT_FALSE(cycle.terminal_sccs.has_value());
}

using mrs::testing::run_mrs;

TEST(NetsCommandTest, BadInputExitsWithTwoAndAPlace) {
  const std::string path = ::testing::TempDir() + "/bad_net.yaml";
  {
    std::ofstream f(path);
    f << "task_net: x\ninitial_state: A\nconditions: []\nquadruples:\n  - [A, Grab, ~, B]\n";
  }
  const auto bad = run_mrs("nets check " + path);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find(path + ":5:"), std::string::npos) << bad.out;
  const auto missing = run_mrs("nets check /no/such/file.pnml");
  EXPECT_EQ(missing.exit_code, 2) << missing.out;
  const auto usage = run_mrs("nets frobnicate");
  EXPECT_EQ(usage.exit_code, 2) << usage.out;
  EXPECT_EQ(run_mrs("--version").exit_code, 0);
}

TEST(NetsCommandTest, CheckJsonOnTheCommandLine) {
  const auto r = run_mrs("nets check --json " + kTwoPhilosophers);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["states"], 6);
  EXPECT_EQ(j["edges"], 8);
  EXPECT_EQ(j["deadlock"], true);
  EXPECT_EQ(j["live"], false);
}

}  // namespace
}  // namespace mrs::deduction
