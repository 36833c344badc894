#pragma once

#include <gtest/gtest.h>

#include <string>

#include "mrs/deduction/pt_net.hpp"
#include "mrs/deduction/reachability.hpp"

namespace mrs::deduction::test_support {

/// Replaying the deadlock witness of `r` from the initial marking of `net` reaches the deadlock
/// marking, firing only enabled transitions, and that marking enables nothing.
inline void expect_witness_reaches_the_deadlock(const PtNet& net, const ReachabilityReport& r) {
  ASSERT_TRUE(r.deadlock);
  Marking m = net.initial_marking();
  for (const auto t : r.deadlock_witness) {
    ASSERT_TRUE(net.enabled(m, t));
    m = net.fire(m, t);
  }
  EXPECT_EQ(m, r.deadlock_marking);
  for (std::uint32_t t = 0; t < net.transitions.size(); ++t) EXPECT_FALSE(net.enabled(m, t));
}

// `k` processes of three places each, one token each; with `cycle` each goes round
// a -> b -> c -> a (3^k markings, live), without it stops at c (one deadlock, 2k steps away).
inline PtNet processes(int k, bool cycle) {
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

}  // namespace mrs::deduction::test_support
