// Issue "one owner for each concept": the planner's two strategies over one constraint-net engine
// make the same plan from the same choices.
//
// What "the same pins" can honestly mean. The first-answer strategy (the thesis's search) keeps a
// repair's sub-plan when a later constraint then reassigns a variable: the steps of a sub-plan
// made for a rejected candidate stay in the plan. Branch and bound undoes them (each branch has
// its own projection), so the first answer itself need not be any plan branch and bound finds.
// The choices a search made are its pins (the values of the input and candidate variables of
// every frame that finished); a plan is the same plan when its tree (patterns, levels, orders,
// causes, every variable's value, the steps each frame emitted) and its steps (ids, robots, kinds,
// targets, what each waits for, the estimated times) are. So, on every task:
// - the first answer's own choices, pinned, planned by both strategies give the same plan (and
//   the pinned branch and bound finds exactly that one);
// - every plan branch and bound keeps, its choices pinned, is the plan the first-answer strategy
//   makes (which is how Solver rebuilds the best one with its explanation).
// The arm check is off: it orders a plan's motions after either strategy, the same way for both
// (it is Solver's, not a strategy's).

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <memory>
#include <string>

#include "../../planner/src/branch_and_bound.hpp"
#include "../../planner/src/engine.hpp"
#include "../../planner/src/first_answer.hpp"
#include "mrs/planner/plan_json.hpp"
#include "mrs/planner/solver.hpp"
#include "planner/generated_cells.hpp"
#include "support/case_study.hpp"

namespace mrs::planner {
namespace {

struct StrategyTally {
  int tasks = 0;
  int first_planned = 0;
  int first_is_its_pinned_plan = 0;    // no sub-plan of a rejected candidate in the first answer
  int first_not_from_its_choices = 0;  // pinned, its choices do not plan
  int found = 0;                       // plans branch and bound kept, compared
};

/// `found` as a plan: its tree and steps.
Plan plan_of(const BranchAndBound::Found& found) {
  Plan p;
  p.status = Plan::Status::kPlanned;
  p.tree = found.tree();
  p.steps = found.steps;
  return p;
}

void expect_same(const Plan& first, const BranchAndBound::Found& found, const std::string& what) {
  ASSERT_EQ(first.status, Plan::Status::kPlanned) << what;
  const Plan other = plan_of(found);
  EXPECT_EQ(to_json(first.tree).dump(), to_json(other.tree).dump()) << what;
  EXPECT_EQ(to_json(first)["steps"].dump(), to_json(other)["steps"].dump()) << what;
  EXPECT_EQ(first.invocations, found.invocations) << what;
  EXPECT_DOUBLE_EQ(first.makespan_s, found.makespan_s) << what;
}

/// Both strategies on `task` in `world`, each from the other's choices.
void compare(const testing::Cell& cell, const TaskView& task, const Projection& world,
             const std::string& what, StrategyTally& tally) {
  SCOPED_TRACE(what);
  const auto& patterns = *cell.scenario.patterns;
  const auto call = dispatch(patterns, task, world, *cell.kinematics);
  ASSERT_TRUE(call) << call.error().message;
  const Pattern& root = *patterns.find(call->pattern);
  SolverOptions options;
  options.check_arms = false;
  options.max_nodes = 1'000'000;
  const engine::Net net(patterns, *cell.kinematics, task, options);
  ++tally.tasks;

  const FirstAnswer first = first_answer(net, root, *call, world, {}, true);
  if (first.plan.status == Plan::Status::kPlanned) {
    ++tally.first_planned;
    // The first answer's choices, pinned: a plan made only of them (no sub-plan of a rejected
    // candidate); its own choices pinned again give it to both strategies.
    const FirstAnswer pinned = first_answer(net, root, *call, world, first.chosen, true);
    if (pinned.plan.status != Plan::Status::kPlanned) {
      ++tally.first_not_from_its_choices;
    } else {
      const FirstAnswer again = first_answer(net, root, *call, world, pinned.chosen, true);
      SolverOptions pinned_options = options;
      pinned_options.pins = pinned.chosen;
      const engine::Net pinned_net(patterns, *cell.kinematics, task, pinned_options);
      BranchAndBound bb(pinned_net, 2);
      bb.search(root, call->inputs, world);
      ASSERT_EQ(bb.found().size(), 1U) << "the first answer's choices make one plan";
      expect_same(again.plan, bb.found().front(), "the first answer's choices");
      EXPECT_EQ(bb.found().front().pins, pinned.chosen);
      EXPECT_EQ(to_json(again.plan)["steps"], to_json(pinned.plan)["steps"]);
      if (to_json(first.plan)["steps"] == to_json(pinned.plan)["steps"])
        ++tally.first_is_its_pinned_plan;
    }
  }

  BranchAndBound bb(net, 4);
  bb.search(root, call->inputs, world);
  ASSERT_TRUE(bb.report().exhausted) << bb.report().stopped_by;
  if (first.plan.status == Plan::Status::kPlanned) {
    EXPECT_FALSE(bb.found().empty());
  }
  for (const auto& found : bb.found()) {
    const FirstAnswer again = first_answer(net, root, *call, world, found.pins, true);
    expect_same(again.plan, found, "a plan branch and bound found");
    ++tally.found;
  }
}

/// The case study's world after its weld: the composite's wireframe dragged onto the pallet, as
/// the script has it (what the place_on_pallet pattern plans).
Projection after_weld(const testing::CaseStudy& cs, const Plan& weld, const std::string& id) {
  const Projection world =
      Solver(*cs.scenario.patterns, *cs.kinematics).apply(weld, cs.world_at(4));
  auto model = std::make_shared<core::WorkcellModel>(world.model());
  std::erase_if(model->objects, [&](const auto& o) { return world.object_index(o.id) < 0; });
  for (auto& o : model->objects) o.pose = world.object(world.object_index(o.id)).pose;
  const int c = world.object_index(id);
  core::ObjectSpec composite = *world.object(c).spec;
  composite.pose = world.object(c).pose;
  composite.wireframe = composite.pose;
  for (const auto& e : cs.scenario.script) {
    if (e.kind == core::PhysicalEvent::Kind::kDrag && e.object == id)
      composite.wireframe.translation() = cs.scenario.drag_position(e, composite);
  }
  model->objects.push_back(composite);
  for (std::size_t i = 0; i < model->robots.size(); ++i)
    model->robots[i].tool_pose = world.robots()[i].tool;
  return Projection(model);
}

TEST(PlanStrategiesTest, BothStrategiesMakeTheSamePlanFromTheSameChoices) {
  StrategyTally tally;
  for (const int robots : {3, 6, 10}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const auto cell = testing::generated(robots, 2 * robots, seed);
      ASSERT_TRUE(cell.kinematics);
      for (const auto& as : testing::first_assemblies(cell.scenario)) {
        const Projection world(config::model_after_drags(cell.scenario, as.until_s));
        const std::string what = fmt::format("{} robots, seed {}, {}+{}", robots, seed, as.a, as.b);
        compare(cell, TaskView{"Weld_Metal_Part", {as.a, as.b}}, world, "weld " + what, tally);
        compare(cell, TaskView{"Move_Metal_Part", {as.b}}, world, "move " + what, tally);
      }
    }
  }
  auto cs = testing::CaseStudy::load();
  ASSERT_TRUE(cs.kinematics);
  const TaskView weld{"Weld_Metal_Part", {"metal_part_1", "metal_part_2"}};
  const Plan welded = Solver(*cs.scenario.patterns, *cs.kinematics).plan(weld, cs.world_at(4));
  ASSERT_EQ(welded.status, Plan::Status::kPlanned);
  const std::string composite = "metal_part_1+metal_part_2";
  const Projection placed = after_weld(cs, welded, composite);
  testing::Cell study{std::move(cs.scenario), std::move(cs.kinematics)};
  const Projection start(config::model_after_drags(study.scenario, 4));
  compare(study, weld, start, "case study weld", tally);
  compare(study, TaskView{"Move_Metal_Part", {"metal_part_2"}}, start, "case study move", tally);
  compare(study, TaskView{"Move_Metal_Part", {composite}}, placed, "case study place", tally);
  std::printf(
      "%d tasks, %d first answers (%d their pinned plan, %d not planned pinned), %d plans found\n",
      tally.tasks, tally.first_planned, tally.first_is_its_pinned_plan,
      tally.first_not_from_its_choices, tally.found);
  EXPECT_GE(tally.first_planned, 10);  // not vacuous
  EXPECT_GE(tally.found, 20);
}

}  // namespace
}  // namespace mrs::planner
