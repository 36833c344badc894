#pragma once

#include <gtest/gtest.h>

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

}  // namespace mrs::deduction::test_support
