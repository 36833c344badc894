// The deadlock search with stubborn sets gives the answer of the full graph: on nets with known
// answers, and against a brute-force search of its own on seeded random nets. The corpus models
// are in tests/corpus/mcc_test.cpp.

#include "mrs/deduction/deadlock.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <deque>
#include <map>
#include <set>
#include <string>

#include "cli.hpp"
#include "mrs/deduction/net_report.hpp"
#include "mrs/deduction/pnml.hpp"
#include "reachability_checks.hpp"
#include "test_data.hpp"

namespace mrs::deduction {
namespace {

const std::string kPhilosophers = mrs::testing::test_data() + "/nets/two_philosophers.pnml";

// Whether `net` can reach a deadlock, by a search over every reachable marking; nullopt beyond
// `limit` markings (the search goes on past a deadlock, so that a net it answers is bounded and
// the searches under test terminate on it).
std::optional<bool> brute_force_deadlock(const PtNet& net, std::size_t limit) {
  std::set<Marking> seen{net.initial_marking()};
  std::deque<Marking> queue{net.initial_marking()};
  bool deadlock = false;
  while (!queue.empty()) {
    const Marking m = queue.front();
    queue.pop_front();
    bool any = false;
    for (std::uint32_t t = 0; t < net.transitions.size(); ++t) {
      if (!net.enabled(m, t)) continue;
      any = true;
      Marking next = net.fire(m, t);
      if (seen.insert(next).second) {
        if (seen.size() > limit) return std::nullopt;
        queue.push_back(std::move(next));
      }
    }
    deadlock = deadlock || !any;
  }
  return deadlock;
}

// A small random net from `seed` (splitmix64, so the nets are the same on every platform):
// 3-7 places, 2-8 transitions. Half the nets conserve tokens (each transition puts as many as it
// takes, one an arc: bounded, often without deadlocks); the others have one or two input and
// zero to two output arcs of weight 1 or 2.
PtNet random_net(std::uint64_t seed) {
  const auto next = [&seed](std::uint64_t n) {
    seed += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = seed;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<std::uint32_t>((z ^ (z >> 31)) % n);
  };
  const bool conserving = next(2) == 0;
  PtNet net;
  const std::uint32_t places = 3 + next(5);
  for (std::uint32_t p = 0; p < places; ++p) {
    net.add_place("p" + std::to_string(p), next(3) == 0 ? 1 + next(2) : 0);
  }
  const auto weight = [&] { return conserving ? 1U : 1U + (next(4) == 0 ? 1U : 0U); };
  const std::uint32_t transitions = 2 + next(7);
  for (std::uint32_t i = 0; i < transitions; ++i) {
    const auto t = net.add_transition("t" + std::to_string(i));
    const std::uint32_t inputs = 1 + next(2);
    for (std::uint32_t k = 0; k < inputs; ++k) net.add_input(t, next(places), weight());
    const std::uint32_t outputs = conserving ? inputs : next(3);
    for (std::uint32_t k = 0; k < outputs; ++k) net.add_output(t, next(places), weight());
  }
  return net;
}

void expect_witness_is_a_deadlock(const PtNet& net, const DeadlockReport& r) {
  ASSERT_TRUE(r.deadlock);
  ReachabilityReport as_full;
  as_full.deadlock = true;
  as_full.deadlock_witness = r.witness;
  as_full.deadlock_marking = r.deadlock_marking;
  test_support::expect_witness_reaches_the_deadlock(net, as_full);
}

TEST(DeadlockSearchTest, TwoPhilosophersDeadlockWithAWitness) {
  auto net = read_pnml_file(kPhilosophers);
  ASSERT_TRUE(net) << net.error().to_string();
  const auto r = find_deadlock(*net);
  EXPECT_TRUE(r.complete);
  EXPECT_TRUE(r.stubborn_sets);
  expect_witness_is_a_deadlock(*net, r);
}

// Independent processes: the stubborn sets fire one process at a time, so the search stores a
// line of markings instead of the 3^k of the full graph, and finds the one deadlock.
TEST(DeadlockSearchTest, IndependentProcessesAreNotInterleaved) {
  const PtNet stopping = test_support::processes(9, false);
  const auto r = find_deadlock(stopping);
  expect_witness_is_a_deadlock(stopping, r);
  EXPECT_EQ(r.witness.size(), 18U);
  EXPECT_LE(r.states, 19U);
  EXPECT_TRUE(find_deadlock(stopping, {.stubborn_sets = false}).deadlock);

  const PtNet cycling = test_support::processes(9, true);
  const auto live = find_deadlock(cycling);
  EXPECT_TRUE(live.complete);
  EXPECT_FALSE(live.deadlock);
  EXPECT_LT(live.states, 100U);
  const auto full = find_deadlock(cycling, {.stubborn_sets = false});
  EXPECT_FALSE(full.deadlock);
  EXPECT_EQ(full.states, 19683U);
}

TEST(DeadlockSearchTest, StateLimitLeavesTheAnswerOpen) {
  const auto r =
      find_deadlock(test_support::processes(9, true), {.max_states = 5, .stubborn_sets = false});
  EXPECT_FALSE(r.complete);
  EXPECT_FALSE(r.deadlock);
  EXPECT_EQ(r.states, 5U);
}

// Seeded random nets, with and without deadlocks: the reduced search, the unreduced one and a
// brute-force search of the test's own agree, and every witness replays to a dead marking.
TEST(DeadlockSearchTest, RandomNetsAgreeWithBruteForce) {
  int with = 0;
  int without = 0;
  int reduced_fewer = 0;  // nets without a deadlock whose reduced graph is smaller
  for (std::uint64_t seed = 1; seed <= 1000; ++seed) {
    const PtNet net = random_net(seed);
    const auto expected = brute_force_deadlock(net, 5000);
    if (!expected) continue;  // unbounded, or too large to settle here
    const auto reduced = find_deadlock(net);
    const auto full = find_deadlock(net, {.stubborn_sets = false});
    ASSERT_TRUE(reduced.complete) << "seed " << seed;
    EXPECT_EQ(reduced.deadlock, *expected) << "seed " << seed;
    EXPECT_EQ(full.deadlock, *expected) << "seed " << seed;
    // Without a deadlock both searches see their whole graphs, the reduced one a part of the
    // full one.
    if (!*expected) {
      EXPECT_LE(reduced.states, full.states) << "seed " << seed;
      reduced_fewer += reduced.states < full.states ? 1 : 0;
    }
    if (reduced.deadlock) expect_witness_is_a_deadlock(net, reduced);
    (*expected ? with : without) += 1;
  }
  std::printf("random nets: %d with a deadlock, %d without (%d of them reduced)\n", with, without,
              reduced_fewer);
  EXPECT_GE(with, 50);
  EXPECT_GE(without, 50);
  EXPECT_GE(reduced_fewer, 10);  // the reduction is exercised, not only the full search
}

using mrs::testing::run_mrs;

TEST(NetsCommandTest, DeadlockOnlySaysWhichSearchAnswered) {
  const auto text = run_mrs("nets check --deadlock " + kPhilosophers);
  ASSERT_EQ(text.exit_code, 0) << text.out;
  EXPECT_NE(text.out.find("stubborn sets"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("exact"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("deadlock: yes"), std::string::npos) << text.out;
  const auto json = run_mrs("nets check --deadlock --json " + kPhilosophers);
  ASSERT_EQ(json.exit_code, 0) << json.out;
  const auto j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j["question"], "deadlock");
  EXPECT_EQ(j["search"], "stubborn_sets");
  EXPECT_EQ(j["exact"], true);
  EXPECT_EQ(j["deadlock"], true);
  EXPECT_EQ(j["deadlock_witness"].size(), 2U);
}

}  // namespace
}  // namespace mrs::deduction
