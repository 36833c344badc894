// The reachability exploration on several threads, under TSan in CI: the threads share the
// state table and the marking store (read only while a level is expanded), and the answer is
// the one a single thread gives.

#include <gtest/gtest.h>

#include <string>

#include "mrs/deduction/reachability.hpp"

namespace mrs::deduction {
namespace {

// `k` processes of three places each, one token each; with `cycle` each goes round
// a -> b -> c -> a (3^k markings, live), without it stops at c (one deadlock, 2k steps away).
PtNet processes(int k, bool cycle) {
  PtNet net;
  for (int i = 0; i < k; ++i) {
    const std::string n = std::to_string(i);
    const auto a = net.add_place("a" + n, 1);
    const auto b = net.add_place("b" + n);
    const auto c = net.add_place("c" + n);
    const auto step = [&](const std::string& id, std::uint32_t from, std::uint32_t to) {
      const auto t = net.add_transition(id + n);
      net.add_input(t, from);
      net.add_output(t, to);
    };
    step("ab", a, b);
    step("bc", b, c);
    if (cycle) step("ca", c, a);
  }
  return net;
}

TEST(ParallelReachabilityTest, TwoThreadsFindWhatOneFinds) {
  for (const bool cycle : {true, false}) {
    const PtNet net = processes(9, cycle);
    const auto one = analyse_reachability(net);
    const auto two = analyse_reachability(net, {.threads = 2, .min_parallel_level = 1});
    EXPECT_EQ(two.states, 19683U);
    EXPECT_EQ(two.states, one.states);
    EXPECT_EQ(two.edges, one.edges);
    EXPECT_EQ(two.deadlock, !cycle);
    EXPECT_EQ(two.live, cycle);
    EXPECT_EQ(two.deadlock_witness, one.deadlock_witness);
    if (!cycle) {
      EXPECT_EQ(two.deadlock_witness.size(), 18U);
    }
    EXPECT_EQ(two.place_bounds, one.place_bounds);
    // Levels in rounds of 100 states, each split between the threads: the same answer again.
    const auto rounds =
        analyse_reachability(net, {.threads = 2, .min_parallel_level = 1, .round_states = 100});
    EXPECT_EQ(rounds.states, one.states);
    EXPECT_EQ(rounds.edges, one.edges);
    EXPECT_EQ(rounds.live, one.live);
    EXPECT_EQ(rounds.terminal_sccs, one.terminal_sccs);
    EXPECT_EQ(rounds.deadlock_witness, one.deadlock_witness);
    EXPECT_EQ(rounds.deadlock_marking, one.deadlock_marking);
  }
}

}  // namespace
}  // namespace mrs::deduction
