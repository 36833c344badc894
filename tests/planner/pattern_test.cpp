// The pattern language and the solver on small worlds: loader diagnostics, termination,
// extension by a file plus one predicate, bypassing, alternatives.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

#include "mrs/core/diagnostics.hpp"
#include "mrs/planner/plan_json.hpp"
#include "mrs/planner/solver.hpp"

namespace mrs::planner {
namespace {

/// Reach: within 1 m of the robot's base; travel: 1 s per metre.
class DiscKinematics final : public core::Kinematics {
 public:
  explicit DiscKinematics(const core::WorkcellModel& m) : m_(m) {}
  bool reachable(const std::string& robot, const Eigen::Isometry3d& tool) const override {
    const auto* r = m_.robot(robot);
    return r && (tool.translation() - r->base.translation()).head<2>().norm() <= 1.0;
  }
  double travel_time_s(const std::string& robot, const Eigen::Isometry3d& a,
                       const Eigen::Isometry3d& b) const override {
    if (!reachable(robot, a) || !reachable(robot, b)) return INFINITY;
    return (a.translation() - b.translation()).norm();
  }

 private:
  const core::WorkcellModel& m_;
};

Eigen::Isometry3d at(double x, double y, double z = 0.05) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

core::ObjectSpec part(const std::string& id, double x, double y) {
  core::ObjectSpec o;
  o.id = id;
  o.kind = "metal_part";
  o.pose = at(x, y);
  o.wireframe = o.pose;
  core::GripPointSpec g;
  g.name = "top";
  g.pose.translation() = Eigen::Vector3d(0, 0, 0.05);
  g.pose.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  o.grip_points = {g};
  return o;
}

core::RobotSpec gripper_robot(const std::string& id, double x, double y) {
  core::RobotSpec r;
  r.id = id;
  r.base = at(x, y, 0);
  r.tool_pose = at(x, y, 0.8);
  r.tools = {core::ToolSpec{"gripper", "gripper", {}, 1.0}};
  r.payload_kg = 5;
  r.capabilities = {"grasp"};
  return r;
}

std::string shipped(const char* file) {
  return std::string(MRS_SOURCE_DIR) + "/config/patterns/" + file;
}

core::Result<PatternSet, core::Diagnostics> parse_one(const std::string& text,
                                                      const std::string& dispatch,
                                                      const Library& lib = Library::standard()) {
  return PatternSet::parse({{"test.yaml", text}}, {"dispatch.yaml", dispatch}, lib);
}

TEST(PatternLoaderTest, TheShippedPatternsLoad) {
  auto set = PatternSet::load_dir(std::string(MRS_SOURCE_DIR) + "/config/patterns");
  ASSERT_TRUE(set) << set.error().to_string();
  EXPECT_EQ(set->names(),
            (std::vector<std::string>{"move_object", "place_on_pallet", "weld_objects"}));
  ASSERT_EQ(set->dispatch().size(), 4u);
  EXPECT_EQ(set->dispatch().back().task, "Put_Down");  // the cell's own: docs/patterns.md
}

TEST(PatternLoaderTest, TheThesisNamesOfTheFreePositionConstraintsStillLoad) {
  // The shipped patterns written with the thesis's names read as the shipped patterns.
  const auto text = [](const char* file) {
    std::ifstream in(shipped(file));
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  const auto thesis = [](std::string t) {
    for (const auto& [mine, theirs] : {std::pair{"IsActualPositionFree", "IsActualPositionBlocked"},
                                       {"IsGoalPositionFree", "IsGoalPositionBlocked"},
                                       {"IsPalletFree", "IsPalletBlocked"}}) {
      for (auto at = t.find(mine); at != std::string::npos; at = t.find(mine, at))
        t.replace(at, std::string_view(mine).size(), theirs);
    }
    return t;
  };
  std::vector<std::pair<std::string, std::string>> as_shipped, as_thesis;
  for (const char* f : {"move_object.yaml", "place_on_pallet.yaml", "weld_objects.yaml"}) {
    as_shipped.emplace_back(f, text(f));
    as_thesis.emplace_back(f, thesis(text(f)));
  }
  EXPECT_NE(as_shipped[0].second, as_thesis[0].second);  // move_object names two of them
  EXPECT_NE(as_shipped[1].second, as_thesis[1].second);  // place_on_pallet the other
  const std::pair<std::string, std::string> dispatch{"dispatch.yaml", text("dispatch.yaml")};
  auto mine = PatternSet::parse(as_shipped, dispatch);
  auto theirs = PatternSet::parse(as_thesis, dispatch);
  ASSERT_TRUE(mine) << mine.error().to_string();
  ASSERT_TRUE(theirs) << theirs.error().to_string();
  for (const auto& name : mine->names()) {
    const auto& a = *mine->find(name);
    const auto& b = *theirs->find(name);
    ASSERT_EQ(a.constraints.size(), b.constraints.size()) << name;
    for (std::size_t i = 0; i < a.constraints.size(); ++i) {
      EXPECT_EQ(a.constraints[i].name, b.constraints[i].name) << name;
      EXPECT_EQ(a.constraints[i].def, b.constraints[i].def) << name;
    }
    ASSERT_EQ(a.steps.size(), b.steps.size()) << name;
    for (std::size_t i = 0; i < a.steps.size(); ++i)
      EXPECT_EQ(a.steps[i].after, b.steps[i].after) << name << " step " << i;
  }
}

TEST(PatternLoaderTest, EveryMistakeIsReportedWithItsPlace) {
  const std::string text =
      "pattern: broken\n"
      "variables:\n"
      "  - name: ?object\n"
      "    input: true\n"
      "  - name: ?agent\n"
      "    candidates: robots_wiht(grasp)\n"
      "unary:\n"
      "  - constraint: IsAgentAvailabel\n"
      "    args: ?agent\n"
      "    rule:\n"
      "      reassign: ?agent\n"
      "  - constraint: IsObjectMovable\n"
      "    args: ?object, ?nobody\n"
      "    rule:\n"
      "      invoke: move_objekt\n"
      "steps:\n"
      "  - robot: ?agent\n"
      "    do: grab\n"
      "    colour: red\n";
  auto set = parse_one(text, "dispatch: []\n");
  ASSERT_FALSE(set);
  const std::string all = set.error().to_string();
  EXPECT_NE(all.find("test.yaml:6:17: variable ?agent: unknown function 'robots_wiht'; did you "
                     "mean 'robots_with'?"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("test.yaml:8:17: unknown constraint 'IsAgentAvailabel'; did you mean "
                     "'IsAgentAvailable'?"),
            std::string::npos)
      << all;
  EXPECT_NE(
      all.find(
          "test.yaml:13:11: an argument of IsObjectMovable: variable '?nobody' is not declared"),
      std::string::npos)
      << all;
  EXPECT_NE(all.find("test.yaml:18:9: unknown step 'grab'"), std::string::npos) << all;
  EXPECT_NE(all.find("test.yaml:19:5: unknown key 'colour' in a step"), std::string::npos) << all;
}

TEST(PatternLoaderTest, InvocationsAreCheckedAgainstTheInvokedPattern) {
  auto text = *core::read_text_file(shipped("move_object.yaml"));
  const auto pos = text.find("invoke: move_object");
  text.replace(pos, 19, "invoke: move_objekt");
  auto set = parse_one(text, "dispatch: []\n");
  ASSERT_FALSE(set);
  EXPECT_NE(set.error().to_string().find(
                "no pattern 'move_objekt' is loaded; did you mean 'move_object'?"),
            std::string::npos)
      << set.error().to_string();

  auto bad_input =
      parse_one(*core::read_text_file(shipped("move_object.yaml")),
                "dispatch:\n  - task: Move_Metal_Part\n    pattern: move_object\n    bind:\n"
                "      ?thing: task_object(0)\n");
  ASSERT_FALSE(bad_input);
  const auto all = bad_input.error().to_string();
  EXPECT_NE(all.find("pattern move_object has no input '?thing'"), std::string::npos) << all;
  EXPECT_NE(all.find("pattern move_object needs input '?object'"), std::string::npos) << all;

  // A dispatch rule naming a pattern that is not loaded (a reload that broke a pattern file):
  // the diagnostic has the rule's line and column.
  auto missing = parse_one(*core::read_text_file(shipped("move_object.yaml")),
                           "dispatch:\n  - task: Weld_Metal_Part\n    pattern: weld_objects\n");
  ASSERT_FALSE(missing);
  const auto text2 = missing.error().to_string();
  EXPECT_NE(text2.find(":3:14: no pattern 'weld_objects' is loaded"), std::string::npos) << text2;
}

TEST(PatternLoaderTest, AFlowListOfVariablesGetsAHint) {
  auto set =
      parse_one("pattern: p\nvariables: [{name: ?x, input: true}]\nsteps: []\n", "dispatch: []\n");
  ASSERT_FALSE(set);
  EXPECT_NE(set.error().to_string().find("cannot stand inside [...] or {...}"), std::string::npos)
      << set.error().to_string();
}

// A pattern whose repair invokes itself with the same bindings: a rule cycle.
const char* kSelfRepair =
    "pattern: stubborn\n"
    "variables:\n"
    "  - name: ?object\n"
    "    input: true\n"
    "unary:\n"
    "  - constraint: IsObjInPosition\n"
    "    args: ?object\n"
    "    rule:\n"
    "      invoke: stubborn\n"
    "      bind:\n"
    "        ?object: ?object\n"
    "steps: []\n";

TEST(SolverTerminationTest, ARuleCycleEndsInNeedsUser) {
  auto set = parse_one(kSelfRepair, "dispatch: []\n");
  ASSERT_TRUE(set) << set.error().to_string();
  auto model = std::make_shared<core::WorkcellModel>();
  model->objects.push_back(part("p", 0.5, 0));
  model->objects.back().wireframe = at(0.9, 0);  // never reached: nothing moves it
  DiscKinematics kin(*model);
  Solver solver(*set, kin);
  const Plan plan = solver.plan(Invocation{"stubborn", {{"?object", {Value("p")}}}}, TaskView{},
                                Projection(model));
  ASSERT_EQ(plan.status, Plan::Status::kNeedsUser);
  EXPECT_NE(plan.user_request->message.find("rule cycle"), std::string::npos)
      << plan.user_request->message;
  EXPECT_EQ(plan.user_request->constraint, "IsObjInPosition");
  EXPECT_EQ(plan.user_request->chain, (std::vector<std::string>{"stubborn.IsObjInPosition"}));
}

TEST(SolverTerminationTest, ARepairChainWithoutEndStopsAtTheDepthLimit) {
  // p1 repairs by invoking p2, p2 by p3, ... p9 by p1: no bindings repeat before the limit.
  std::vector<std::pair<std::string, std::string>> files;
  for (int i = 1; i <= 9; ++i) {
    const std::string next = "p" + std::to_string(i % 9 + 1);
    files.emplace_back(
        "p" + std::to_string(i) + ".yaml",
        "pattern: p" + std::to_string(i) +
            "\nvariables:\n  - name: ?object\n    input: true\nunary:\n"
            "  - constraint: IsObjInPosition\n    args: ?object\n    rule:\n      invoke: " +
            next + "\n      bind:\n        ?object: ?object\nsteps: []\n");
  }
  auto set = PatternSet::parse(files, {"dispatch.yaml", "dispatch: []\n"});
  ASSERT_TRUE(set) << set.error().to_string();
  auto model = std::make_shared<core::WorkcellModel>();
  model->objects.push_back(part("p", 0.5, 0));
  model->objects.back().wireframe = at(0.9, 0);
  DiscKinematics kin(*model);
  SolverOptions options;
  options.max_depth = 6;
  Solver solver(*set, kin, options);
  const Plan plan =
      solver.plan(Invocation{"p1", {{"?object", {Value("p")}}}}, TaskView{}, Projection(model));
  ASSERT_EQ(plan.status, Plan::Status::kNeedsUser);
  EXPECT_NE(plan.user_request->message.find("depth limit (6 levels)"), std::string::npos)
      << plan.user_request->message;
  EXPECT_EQ(plan.user_request->level, 6);
  EXPECT_EQ(plan.user_request->chain.size(), 6u);
  EXPECT_EQ(plan.invocations, 6);
}

// Handing an object over between two robots: a new pattern file and one new predicate.
const char* kHandover =
    "pattern: hand_over\n"
    "variables:\n"
    "  - name: ?object\n"
    "    input: true\n"
    "  - name: ?giver\n"
    "    value: holder(?object)\n"
    "  - name: ?taker\n"
    "    candidates: robots_with(grasp)\n"
    "  - name: ?grip_point\n"
    "    candidates: grip_points(?object)\n"
    "unary:\n"
    "  - constraint: IsAgentAvailable\n"
    "    args: ?taker\n"
    "    rule:\n"
    "      reassign: ?taker\n"
    "binary:\n"
    "  - group: ?taker\n"
    "    constraints:\n"
    "      - constraint: AgentsDiffer\n"
    "        args: ?giver, ?taker\n"
    "        rule:\n"
    "          reassign: ?taker\n"
    "      - constraint: AgentActualPos_WithinReach\n"
    "        args: ?taker, ?object, ?grip_point\n"
    "        rule:\n"
    "          reassign: ?taker\n"
    "steps:\n"
    "  - robot: ?taker\n"
    "    do: move_to\n"
    "    object: ?object\n"
    "    at: solid_pose(?object)\n"
    "    grip: ?grip_point\n"
    "  - robot: ?taker\n"
    "    do: grasp\n"
    "    object: ?object\n"
    "  - robot: ?giver\n"
    "    do: release\n";

TEST(SolverExtensionTest, ANewPatternNeedsAFileAndOnePredicate) {
  Library lib = Library::standard();
  lib.add(ConstraintDef{
      "AgentsDiffer",
      {"robot", "robot"},
      "two different robots",
      [](const Args& a, const EvalContext&) {
        const bool differ = a[0].is_id() && a[1].is_id() && a[0].id() != a[1].id();
        return Check{differ, a[0].to_string() + (differ ? " != " : " == ") + a[1].to_string(), {}};
      }});
  auto set = parse_one(kHandover,
                       "dispatch:\n  - task: Hand_Over\n    pattern: hand_over\n    bind:\n      "
                       "?object: task_object(0)\n",
                       lib);
  ASSERT_TRUE(set) << set.error().to_string();
  auto model = std::make_shared<core::WorkcellModel>();
  model->robots = {gripper_robot("left", 0, 0), gripper_robot("right", 1.2, 0)};
  model->objects.push_back(part("p", 0.6, 0));
  model->robots[0].holding = "p";
  model->robots[0].tool_pose = at(0.6, 0, 0.1);
  DiscKinematics kin(*model);
  Solver solver(*set, kin);
  const Plan plan = solver.plan(TaskView{"Hand_Over", {"p"}}, Projection(model));
  ASSERT_EQ(plan.status, Plan::Status::kPlanned) << to_json(plan).dump(1);
  ASSERT_EQ(plan.steps.size(), 3u);
  EXPECT_EQ(plan.steps[1].robot, "right");
  EXPECT_EQ(plan.steps[1].primitive.kind, StepKind::kGrasp);
  EXPECT_EQ(plan.steps[2].robot, "left");
  EXPECT_EQ(plan.steps[2].primitive.kind, StepKind::kRelease);
  // "left" was considered first and refused by the new predicate.
  EXPECT_EQ(plan.explanation[1].constraint, "AgentsDiffer(left, left)");
  EXPECT_FALSE(plan.explanation[1].holds);
}

TEST(SolverBypassTest, TheOperatorMayBypassABypassableConstraint) {
  const std::string text =
      "pattern: strict\n"
      "variables:\n"
      "  - name: ?object\n"
      "    input: true\n"
      "  - name: ?agent\n"
      "    candidates: robots_with(grasp)\n"
      "unary:\n"
      "  - constraint: IsObjInPosition\n"
      "    args: ?object\n"
      "    bypass: true\n"
      "    rule:\n"
      "      ask_user: \"{?object} is not where it should be\"\n"
      "steps:\n"
      "  - robot: ?agent\n"
      "    do: hold\n"
      "    duration_s: 1.0\n";
  auto set = parse_one(text, "dispatch: []\n");
  ASSERT_TRUE(set) << set.error().to_string();
  auto model = std::make_shared<core::WorkcellModel>();
  model->robots = {gripper_robot("r", 0, 0)};
  model->objects.push_back(part("p", 0.5, 0));
  model->objects.back().wireframe = at(0.7, 0);
  DiscKinematics kin(*model);
  const Invocation call{"strict", {{"?object", {Value("p")}}}};
  const Plan asked = Solver(*set, kin).plan(call, TaskView{}, Projection(model));
  ASSERT_EQ(asked.status, Plan::Status::kNeedsUser);
  EXPECT_TRUE(asked.user_request->bypassable);
  EXPECT_NE(asked.user_request->message.find("p is not where it should be"), std::string::npos);
  SolverOptions bypass;
  bypass.bypass = {"IsObjInPosition"};
  const Plan planned = Solver(*set, kin, bypass).plan(call, TaskView{}, Projection(model));
  ASSERT_EQ(planned.status, Plan::Status::kPlanned);
  EXPECT_EQ(planned.explanation[0].solution, "bypassed by the operator");
}

TEST(SolverAlternativesTest, OtherValidBindingsAreRankedByEstimatedMakespan) {
  auto set = PatternSet::load_dir(std::string(MRS_SOURCE_DIR) + "/config/patterns");
  ASSERT_TRUE(set);
  auto model = std::make_shared<core::WorkcellModel>();
  // Both robots reach the part and its goal; "far" is first in order but further away.
  model->robots = {gripper_robot("far", -0.2, 0.4), gripper_robot("near", 0.5, 0.3)};
  model->objects.push_back(part("p", 0.4, 0));
  model->objects.back().wireframe = at(0.5, -0.2);
  DiscKinematics kin(*model);
  const Plan plan = Solver(*set, kin).plan(TaskView{"Move_Metal_Part", {"p"}}, Projection(model));
  ASSERT_EQ(plan.status, Plan::Status::kPlanned);
  for (const auto& [k, v] : plan.tree.bindings) {
    if (k == "?agent") {
      EXPECT_EQ(v, "near");
    }
  }
  ASSERT_FALSE(plan.alternatives.empty());
  EXPECT_GT(plan.alternatives[0].makespan_s, plan.makespan_s);
  EXPECT_EQ(plan.alternatives[0].steps.front().robot, "far");
  // The thesis's first answer was "far": the best plan says it is not that one, and why.
  EXPECT_FALSE(plan.search.first_answer);
  ASSERT_FALSE(plan.explanation.empty());
  EXPECT_EQ(plan.explanation.front().constraint, "search");
  SolverOptions none;
  none.alternatives = 0;
  const Plan best =
      Solver(*set, kin, none).plan(TaskView{"Move_Metal_Part", {"p"}}, Projection(model));
  EXPECT_EQ(best.steps.front().robot, "near");  // the best plan, no others
  EXPECT_TRUE(best.alternatives.empty());
  SolverOptions thesis;
  thesis.backtrack = false;
  const Plan first =
      Solver(*set, kin, thesis).plan(TaskView{"Move_Metal_Part", {"p"}}, Projection(model));
  EXPECT_EQ(first.steps.front().robot, "far");  // the first valid binding, unranked
  EXPECT_TRUE(first.alternatives.empty());
  EXPECT_TRUE(first.search.first_answer);
}

TEST(DispatcherTest, TaskKindAndDestinationChooseThePattern) {
  auto set = PatternSet::load_dir(std::string(MRS_SOURCE_DIR) + "/config/patterns");
  ASSERT_TRUE(set);
  auto model = std::make_shared<core::WorkcellModel>();
  model->objects.push_back(part("p", 0.4, 0));
  auto c = part("c", 0.4, 0.5);
  c.kind = "composite";
  c.wireframe = at(1.0, 1.0);
  model->objects.push_back(c);
  core::LocationSpec pallet{"pallet_top", "pallet", at(1.0, 1.0, 0.1),
                            Eigen::Vector3d(0.4, 0.4, 0.2)};
  model->locations.push_back(pallet);
  DiscKinematics kin(*model);
  const Projection w(model);
  EXPECT_EQ(dispatch(*set, {"Move_Metal_Part", {"p"}}, w, kin)->pattern, "move_object");
  EXPECT_EQ(dispatch(*set, {"Move_Metal_Part", {"c"}}, w, kin)->pattern, "place_on_pallet");
  EXPECT_EQ(dispatch(*set, {"Weld_Metal_Part", {"p", "c"}}, w, kin)->pattern, "weld_objects");
  auto none = dispatch(*set, {"Paint_Part", {"p"}}, w, kin);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().message, "no dispatch rule for Paint_Part of p");
}

}  // namespace
}  // namespace mrs::planner
