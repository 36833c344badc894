// Issue "Task Planning Component", must-shows: the case study plans as in thesis chapter 5, and
// the assignments follow the scenario when a test edits it.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "mrs/planner/plan_json.hpp"
#include "support/case_study.hpp"

namespace mrs::planner {
namespace {

using testing::CaseStudy;

const TaskView kWeld{"Weld_Metal_Part", {"metal_part_1", "metal_part_2"}};

std::string binding(const PlanNode& n, const std::string& var) {
  for (const auto& [k, v] : n.bindings) {
    if (k == var) return v;
  }
  return "<unbound " + var + ">";
}

Plan plan_weld(const CaseStudy& cs, SolverOptions options = {}) {
  Solver solver(*cs.scenario.patterns, *cs.kinematics, options);
  return solver.plan(kWeld, cs.world_at(4.0));
}

const PlanStep* step_of(const Plan& p, const std::string& robot, StepKind kind) {
  for (const auto& s : p.steps) {
    if (s.robot == robot && s.primitive.kind == kind) return &s;
  }
  return nullptr;
}

TEST(CaseStudyPlanTest, WeldPlansAsInTheThesis) {
  const auto cs = CaseStudy::load();
  ASSERT_TRUE(cs.kinematics);
  const Plan plan = plan_weld(cs);
  ASSERT_EQ(plan.status, Plan::Status::kPlanned) << to_json(plan).dump(1);
  EXPECT_EQ(plan.pattern, "weld_objects");

  // Figure 5-6: weld (1) -> move part 1 (2) -> move the obstacle (3) -> move part 2 (4).
  const PlanNode& weld = plan.tree;
  EXPECT_EQ(weld.pattern, "weld_objects");
  EXPECT_EQ(weld.level, 1);
  EXPECT_EQ(weld.order, 1);
  EXPECT_EQ(binding(weld, "?agent"), "robot_3");
  ASSERT_EQ(weld.children.size(), 2u) << tree_text(weld);

  const PlanNode& move_1 = weld.children[0];
  EXPECT_EQ(move_1.pattern, "move_object");
  EXPECT_EQ(move_1.level, 2);
  EXPECT_EQ(move_1.order, 2);
  EXPECT_EQ(move_1.cause, "IsObj_1_InPosition");
  EXPECT_EQ(binding(move_1, "?object"), "metal_part_1");
  EXPECT_EQ(binding(move_1, "?agent"), "robot_2");
  ASSERT_EQ(move_1.children.size(), 1u);

  const PlanNode& obstacle = move_1.children[0];
  EXPECT_EQ(obstacle.level, 3);
  EXPECT_EQ(obstacle.order, 3);
  EXPECT_EQ(obstacle.cause, "IsGoalPositionFree");
  EXPECT_EQ(binding(obstacle, "?object"), "obstacle");
  EXPECT_EQ(binding(obstacle, "?agent"), "robot_1");
  EXPECT_TRUE(obstacle.children.empty());

  const PlanNode& move_2 = weld.children[1];
  EXPECT_EQ(move_2.level, 2);
  EXPECT_EQ(move_2.order, 4);
  EXPECT_EQ(move_2.cause, "IsObj_2_InPosition");
  EXPECT_EQ(binding(move_2, "?object"), "metal_part_2");
  EXPECT_EQ(binding(move_2, "?agent"), "robot_1");

  // robot_1 was tried for metal_part_1 first and rejected for reach at both grip points
  // (docs/architecture.md section 2.3).
  const auto rejected =
      std::find_if(plan.explanation.begin(), plan.explanation.end(), [](const auto& e) {
        return e.constraint == "AgentActualPos_WithinReach(robot_1, metal_part_1, west_top)";
      });
  ASSERT_NE(rejected, plan.explanation.end());
  EXPECT_FALSE(rejected->holds);
  EXPECT_EQ(rejected->solution, "?agent := robot_2");

  // robot_2 and robot_1 hold the parts while robot_3 welds.
  const auto* weld_step = step_of(plan, "robot_3", StepKind::kWeld);
  const auto* hold_2 = step_of(plan, "robot_2", StepKind::kHold);
  const auto* hold_1 = step_of(plan, "robot_1", StepKind::kHold);
  ASSERT_TRUE(weld_step && hold_1 && hold_2);
  EXPECT_EQ(weld_step->primitive.composite, "metal_part_1+metal_part_2");
  for (const auto* h : {hold_1, hold_2}) {
    EXPECT_LT(h->start_s, weld_step->end_s);
    EXPECT_GT(h->end_s, weld_step->start_s);
    EXPECT_EQ(std::count(weld_step->after.begin(), weld_step->after.end(), h->id), 0);
  }
  // The parts are let go only after the weld.
  for (const auto& s : plan.steps) {
    if (s.primitive.kind == StepKind::kRelease &&
        s.primitive.object == "metal_part_1+metal_part_2") {
      EXPECT_NE(std::find(s.after.begin(), s.after.end(), weld_step->id), s.after.end());
    }
  }
  // A partial order: independent steps of different robots overlap.
  EXPECT_LT(plan.makespan_s, plan.sequential_s);
  // The thesis's plan is also the cheapest; the others are kept for the operator.
  for (const auto& alt : plan.alternatives) EXPECT_GE(alt.makespan_s, plan.makespan_s);
}

/// Whether step `a` ends before step `b` starts, through the after lists.
bool before(const Plan& p, const core::StepId& a, const core::StepId& b) {
  std::map<core::StepId, const PlanStep*> by_id;
  for (const auto& s : p.steps) by_id[s.id] = &s;
  std::vector<core::StepId> todo{b};
  std::set<core::StepId> seen;
  while (!todo.empty()) {
    const auto id = todo.back();
    todo.pop_back();
    for (const auto& w : by_id.at(id)->after) {
      if (w == a) return true;
      if (seen.insert(w).second) todo.push_back(w);
    }
  }
  return false;
}

std::vector<const ExplanationEntry*> arm_entries(const Plan& p) {
  std::vector<const ExplanationEntry*> out;
  for (const auto& e : p.explanation)
    if (e.constraint == "ArmsClear") out.push_back(&e);
  return out;
}

// docs/patterns.md, "Arms that do not collide": the case study's arms never come within the
// clearance of each other, so the check changes nothing in the thesis's plan; it looked at them,
// and each move carries the joint values it was checked in.
TEST(CaseStudyPlanTest, TheArmCheckLeavesTheThesissPlanAsItIs) {
  const auto cs = CaseStudy::load();
  const Plan checked = plan_weld(cs);
  SolverOptions off;
  off.check_arms = false;
  const Plan unchecked = plan_weld(cs, off);
  ASSERT_EQ(checked.status, Plan::Status::kPlanned);
  ASSERT_EQ(unchecked.status, Plan::Status::kPlanned);
  EXPECT_EQ(tree_text(checked.tree), tree_text(unchecked.tree));
  EXPECT_GT(checked.search.arm_checks, 0);
  EXPECT_EQ(unchecked.search.arm_checks, 0);
  EXPECT_TRUE(arm_entries(checked).empty());
  EXPECT_DOUBLE_EQ(checked.makespan_s, unchecked.makespan_s);
  ASSERT_EQ(checked.steps.size(), unchecked.steps.size());
  for (std::size_t i = 0; i < checked.steps.size(); ++i)
    EXPECT_EQ(checked.steps[i].after, unchecked.steps[i].after) << checked.steps[i].id;
  for (const auto& s : checked.steps) {
    if (s.primitive.kind == StepKind::kMoveTo) {
      EXPECT_EQ(s.primitive.joints.size(), 6) << s.id;
    }
  }
}

// A collision seen in execution (the session's keep_apart): the next plan lets no motion of the
// two robots overlap in time with the other's, whatever the geometry says.
TEST(CaseStudyPlanTest, RobotsThatTouchedInExecutionArePlannedApart) {
  const auto cs = CaseStudy::load();
  Solver solver(*cs.scenario.patterns, *cs.kinematics);
  TaskView touched = kWeld;
  touched.keep_apart = {{"robot_1", "robot_2"}};
  const Plan before_touch = solver.plan(kWeld, cs.world_at(4.0));
  const Plan plan = solver.plan(touched, cs.world_at(4.0));
  ASSERT_EQ(plan.status, Plan::Status::kPlanned)
      << (plan.user_request ? plan.user_request->message : "");
  EXPECT_GT(plan.makespan_s, before_touch.makespan_s);
  bool said = false;
  for (const auto* e : arm_entries(plan)) {
    said = said || e->detail.find("robot_1 and robot_2 touched executing this task") == 0;
    EXPECT_TRUE(e->holds);
    EXPECT_EQ(e->rule, "order");
    // Each ordering is in the steps.
    const auto waits = e->solution.find(" waits for ");
    ASSERT_NE(waits, std::string::npos) << e->solution;
    EXPECT_TRUE(before(plan, core::StepId{e->solution.substr(waits + 11)},
                       core::StepId{e->solution.substr(0, waits)}))
        << e->solution;
  }
  EXPECT_TRUE(said);
  for (const auto& a : plan.steps) {
    if (a.robot != "robot_1" || a.primitive.kind != StepKind::kMoveTo) continue;
    for (const auto& b : plan.steps) {
      if (b.robot != "robot_2" || b.primitive.kind != StepKind::kMoveTo) continue;
      EXPECT_TRUE(before(plan, a.id, b.id) || before(plan, b.id, a.id)) << a.id << " " << b.id;
    }
  }
}

TEST(CaseStudyPlanTest, TheObstacleGoesToAFreePlaceTheRobotReaches) {
  const auto cs = CaseStudy::load();
  const Plan plan = plan_weld(cs);
  ASSERT_EQ(plan.status, Plan::Status::kPlanned);
  Solver solver(*cs.scenario.patterns, *cs.kinematics);
  const Projection after = solver.apply(plan, cs.world_at(4.0));
  const auto& obstacle = after.object(after.object_index("obstacle"));
  const auto* welding = cs.scenario.model.location("welding_location");
  EXPECT_FALSE(welding->contains(obstacle.pose.translation()));
  bool parked = false;
  for (const auto& l : cs.scenario.model.locations) {
    if (l.kind == "parking" && l.contains(obstacle.pose.translation())) parked = true;
  }
  EXPECT_TRUE(parked);
  // The composite exists where the parts met, and nobody holds it any more.
  const int c = after.object_index("metal_part_1+metal_part_2");
  ASSERT_GE(c, 0);
  EXPECT_TRUE(after.holders(c).empty());
  EXPECT_TRUE(welding->contains(after.object(c).pose.translation()));
  EXPECT_LT(after.object_index("metal_part_1"), 0);
}

TEST(CaseStudyPlanTest, TheCompositeGoesToThePalletWithThePlaceOnPalletPattern) {
  const auto cs = CaseStudy::load();
  Solver solver(*cs.scenario.patterns, *cs.kinematics);
  const Plan weld = solver.plan(kWeld, cs.world_at(4.0));
  ASSERT_EQ(weld.status, Plan::Status::kPlanned);
  Projection world = solver.apply(weld, cs.world_at(4.0));
  // The operator drags the composite's wireframe onto the pallet (the script at 60.5 s).
  auto model = std::make_shared<core::WorkcellModel>(world.model());
  const int c = world.object_index("metal_part_1+metal_part_2");
  ASSERT_GE(c, 0);
  core::ObjectSpec composite = *world.object(c).spec;
  composite.pose = world.object(c).pose;
  const auto drag =
      std::find_if(cs.scenario.script.begin(), cs.scenario.script.end(), [](const auto& e) {
        return e.kind == core::PhysicalEvent::Kind::kDrag &&
               e.object == "metal_part_1+metal_part_2";
      });
  ASSERT_NE(drag, cs.scenario.script.end());
  composite.wireframe = composite.pose;
  composite.wireframe.translation() = cs.scenario.drag_position(*drag, composite);
  for (int i = 0; i < world.object_count(); ++i) {
    const auto& o = world.object(i);
    if (!o.exists || i == c) continue;
    auto* m = model->object(o.spec->id);
    if (m) m->pose = o.pose;
  }
  std::erase_if(model->objects, [&](const auto& o) { return world.object_index(o.id) < 0; });
  model->objects.push_back(composite);
  for (std::size_t i = 0; i < model->robots.size(); ++i)
    model->robots[i].tool_pose = world.robots()[i].tool;

  const Plan place =
      solver.plan(TaskView{"Move_Metal_Part", {"metal_part_1+metal_part_2"}}, Projection(model));
  ASSERT_EQ(place.status, Plan::Status::kPlanned) << to_json(place).dump(1);
  EXPECT_EQ(place.pattern, "place_on_pallet");
  EXPECT_EQ(place.tree.level, 1);
  const std::string agent = binding(place.tree, "?agent");
  EXPECT_TRUE(agent == "robot_1" || agent == "robot_2") << agent;
  const Projection done = solver.apply(place, Projection(model));
  const auto* pallet = cs.scenario.model.location("pallet_top");
  EXPECT_TRUE(pallet->contains(
      done.object(done.object_index("metal_part_1+metal_part_2")).pose.translation()));
}

// The parts and their places at the welding location swapped: each robot brings the part near
// it to the side near it.
TEST(CaseStudyPlanTest, SwappedPartsSwapTheRobotsThatMoveThem) {
  const auto cs = CaseStudy::load([](config::Scenario& s) {
    std::swap(s.model.object("metal_part_1")->pose, s.model.object("metal_part_2")->pose);
    for (auto& e : s.script)
      if (e.object == "metal_part_1" || e.object == "metal_part_2") e.offset_m.x() *= -1;
  });
  const Plan plan = plan_weld(cs);
  ASSERT_EQ(plan.status, Plan::Status::kPlanned)
      << tree_text(plan.tree) << (plan.user_request ? plan.user_request->message : "");
  ASSERT_EQ(plan.tree.children.size(), 2u);
  EXPECT_EQ(binding(plan.tree.children[0], "?object"), "metal_part_1");
  EXPECT_EQ(binding(plan.tree.children[0], "?agent"), "robot_1");
  EXPECT_EQ(binding(plan.tree.children[1], "?object"), "metal_part_2");
  EXPECT_EQ(binding(plan.tree.children[1], "?agent"), "robot_2");
}

// The parts swapped but not their places: robot_1 would hold metal_part_1 on the far side while
// robot_2 holds metal_part_2 on the near one, their arms crossed at the weld. No ordering helps
// (both hold while the torch welds) and no other binding avoids it: the operator is asked, and
// told which links would meet.
TEST(CaseStudyPlanTest, ArmsThatWouldCrossAtTheWeldNeedTheOperator) {
  const auto cs = CaseStudy::load([](config::Scenario& s) {
    std::swap(s.model.object("metal_part_1")->pose, s.model.object("metal_part_2")->pose);
  });
  const Plan plan = plan_weld(cs);
  ASSERT_EQ(plan.status, Plan::Status::kNeedsUser);
  ASSERT_TRUE(plan.user_request);
  EXPECT_EQ(plan.user_request->constraint, "ArmsClear");
  EXPECT_NE(plan.user_request->message.find("the arms would collide: robot_1's "),
            std::string::npos)
      << plan.user_request->message;
  EXPECT_NE(plan.user_request->message.find("every choice was tried"), std::string::npos)
      << plan.user_request->message;
  EXPECT_EQ(plan.search.decided, "weld_objects.ArmsClear");
  // Without the arm check the same cell plans (and the simulation would stop it).
  SolverOptions off;
  off.check_arms = false;
  EXPECT_EQ(plan_weld(cs, off).status, Plan::Status::kPlanned);
}

TEST(CaseStudyPlanTest, WithoutTheObstacleThereIsNoLevelThree) {
  const auto cs = CaseStudy::load([](config::Scenario& s) {
    std::erase_if(s.model.objects, [](const auto& o) { return o.id == "obstacle"; });
  });
  const Plan plan = plan_weld(cs);
  ASSERT_EQ(plan.status, Plan::Status::kPlanned);
  ASSERT_EQ(plan.tree.children.size(), 2u);
  for (const auto& c : plan.tree.children) EXPECT_TRUE(c.children.empty()) << tree_text(plan.tree);
  EXPECT_EQ(binding(plan.tree.children[0], "?agent"), "robot_2");
  EXPECT_EQ(binding(plan.tree.children[1], "?agent"), "robot_1");
}

TEST(CaseStudyPlanTest, AnUnavailableWelderNeedsTheOperator) {
  const auto cs =
      CaseStudy::load([](config::Scenario& s) { s.model.robot("robot_3")->available = false; });
  const Plan plan = plan_weld(cs);
  ASSERT_EQ(plan.status, Plan::Status::kNeedsUser);
  ASSERT_TRUE(plan.user_request);
  EXPECT_EQ(plan.user_request->constraint, "IsAgentAvailable");
  EXPECT_EQ(plan.user_request->variable, "?agent");
  EXPECT_EQ(plan.user_request->pattern, "weld_objects");
  EXPECT_NE(
      std::find(plan.user_request->objects.begin(), plan.user_request->objects.end(), "robot_3"),
      plan.user_request->objects.end());
  EXPECT_NE(plan.user_request->message.find("robot_3"), std::string::npos)
      << plan.user_request->message;
  EXPECT_TRUE(plan.steps.empty());
}

TEST(CaseStudyPlanTest, APartTooHeavyForEveryGripperNeedsTheOperator) {
  const auto cs =
      CaseStudy::load([](config::Scenario& s) { s.model.object("metal_part_1")->mass_kg = 50; });
  const Plan plan = plan_weld(cs);
  ASSERT_EQ(plan.status, Plan::Status::kNeedsUser);
  ASSERT_TRUE(plan.user_request);
  EXPECT_EQ(plan.user_request->constraint, "AgentObject_Suitable");
  EXPECT_EQ(plan.user_request->level, 2);
  EXPECT_NE(std::find(plan.user_request->objects.begin(), plan.user_request->objects.end(),
                      "metal_part_1"),
            plan.user_request->objects.end());
  EXPECT_NE(plan.user_request->message.find("50.00 kg"), std::string::npos)
      << plan.user_request->message;
  ASSERT_EQ(plan.user_request->chain.size(), 2u);
  EXPECT_EQ(plan.user_request->chain[0], "weld_objects.IsObj_1_InPosition");
  EXPECT_EQ(plan.user_request->chain[1], "move_object.AgentObject_Suitable");
}

TEST(CaseStudyPlanTest, PlansDoNotDependOnTheOrderOfIkQueries) {
  // Two solvers over two caches, one warmed by a different task first: the same plan.
  const auto a = CaseStudy::load();
  const auto b = CaseStudy::load();
  Solver warm(*b.scenario.patterns, *b.kinematics);
  (void)warm.plan(TaskView{"Move_Metal_Part", {"metal_part_2"}}, b.world_at(4.0));
  const auto pa = to_json(plan_weld(a));
  const auto pb = to_json(plan_weld(b));
  EXPECT_EQ(pa.dump(), pb.dump());
}

}  // namespace
}  // namespace mrs::planner
