#pragma once

// Two runs of the case study made the same plans, executed the same steps at the same simulated
// times and left every object where the other left it: the check that robots driven from
// elsewhere change nothing (tests/dds).

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <tuple>
#include <vector>

#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"

namespace mrs::testing {

inline void expect_same_run(const session::RunResult& a, const session::RunResult& b,
                            const std::string& where) {
  ASSERT_EQ(a.tasks.size(), b.tasks.size()) << where;
  for (std::size_t i = 0; i < a.tasks.size(); ++i) {
    const auto& x = a.tasks[i];
    const auto& y = b.tasks[i];
    EXPECT_EQ(x.task.seq, y.task.seq) << where;
    ASSERT_EQ(x.plan.steps.size(), y.plan.steps.size()) << where << " task " << x.task.seq;
    for (std::size_t k = 0; k < x.plan.steps.size(); ++k) {
      EXPECT_EQ(x.plan.steps[k].id, y.plan.steps[k].id) << where;
      EXPECT_EQ(x.plan.steps[k].robot, y.plan.steps[k].robot) << where;
    }
    ASSERT_EQ(x.execution.has_value(), y.execution.has_value()) << where;
    if (!x.execution) continue;
    // In completion order; steps that end at the same instant in either order.
    auto by_end = [](std::vector<sim::ExecutionReport::Step> v) {
      std::stable_sort(v.begin(), v.end(), [](const auto& p, const auto& q) {
        return std::tie(p.outcome.end_s, p.id) < std::tie(q.outcome.end_s, q.id);
      });
      return v;
    };
    const auto xs = by_end(x.execution->steps);
    const auto ys = by_end(y.execution->steps);
    ASSERT_EQ(xs.size(), ys.size()) << where;
    for (std::size_t k = 0; k < xs.size(); ++k) {
      EXPECT_EQ(xs[k].id, ys[k].id) << where;
      EXPECT_EQ(xs[k].outcome.ok, ys[k].outcome.ok)
          << where << " " << xs[k].id << ": " << ys[k].outcome.reason;
      EXPECT_NEAR(xs[k].outcome.start_s, ys[k].outcome.start_s, 1e-9) << where << " " << xs[k].id;
      EXPECT_NEAR(xs[k].outcome.end_s, ys[k].outcome.end_s, 1e-9) << where << " " << xs[k].id;
    }
    EXPECT_NEAR(x.execution->makespan_s, y.execution->makespan_s, 1e-9) << where;
  }
  ASSERT_EQ(a.objects.size(), b.objects.size()) << where;
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].id, b.objects[i].id) << where;
    EXPECT_EQ(a.objects[i].state, b.objects[i].state) << where << " " << a.objects[i].id;
    EXPECT_LT((a.objects[i].solid - b.objects[i].solid).norm(), 1e-4)
        << where << " " << a.objects[i].id;
  }
  EXPECT_EQ(a.composites, b.composites) << where;
  EXPECT_EQ(session::exit_code(a), session::exit_code(b)) << where;
}

}  // namespace mrs::testing
