#include <gtest/gtest.h>

#include <iostream>

#include "mrs/planner/plan_json.hpp"
#include "planner/case_study.hpp"

namespace mrs::planner {
namespace {

using testing::CaseStudy;

TEST(CaseStudyPlanTest, WeldPlansAsInTheThesis) {
  auto cs = CaseStudy::load();
  ASSERT_TRUE(cs.kinematics);
  Solver solver(*cs.scenario.patterns, *cs.kinematics);
  const auto world = cs.world_at(4.0);
  const TaskView task{"Weld_Metal_Part", {"metal_part_1", "metal_part_2"}};
  const Plan plan = solver.plan(task, world);
  std::cout << to_json(plan).dump(1) << "\n" << tree_text(plan.tree);
  ASSERT_EQ(plan.status, Plan::Status::kPlanned);
}

}  // namespace
}  // namespace mrs::planner
