// The reachability exploration on several threads, under TSan in CI: the threads share the
// state table and the marking store (read only while a level is expanded), and the answer is
// the one a single thread gives.

#include <gtest/gtest.h>

#include <string>

#include "mrs/deduction/reachability.hpp"
#include "reachability_checks.hpp"

namespace mrs::deduction {
namespace {

TEST(ParallelReachabilityTest, TwoThreadsFindWhatOneFinds) {
  for (const bool cycle : {true, false}) {
    const PtNet net = test_support::processes(9, cycle);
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
