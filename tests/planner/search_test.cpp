// Issue "a plan whenever one exists, the best one": the branch-and-bound search against a brute
// force written here. On small generated cells, every joint binding of a weld task (torch robot
// and tool; each part's gripper robot, tool and grip point; the robot, grip and parking place of
// an obstacle in the way) is fixed in turn and planned with the thesis's search alone; a plan
// exists when one of them plans, and the best makespan is the least of theirs. MRS must find a
// plan exactly then, with exactly that makespan.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <set>

#include "mrs/config/generate.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/planner/plan_json.hpp"
#include "mrs/planner/solver.hpp"
#include "mrs/sim/kinematics_cache.hpp"
#include "planner/generated_cells.hpp"
#include "support/case_study.hpp"

namespace mrs::planner {
namespace {

using testing::Assembly;
using testing::Cell;
using testing::first_assemblies;
using testing::generated;

const std::string kRoot = "weld_objects";
const std::string kPart1 = kRoot + "/IsObj_1_InPosition>move_object";
const std::string kPart2 = kRoot + "/IsObj_2_InPosition>move_object";
const std::string kBlocked = "/IsGoalPositionFree>move_object";

/// Every frame key of a plan tree.
void keys(const PlanNode& n, const std::string& key, std::set<std::string>& out) {
  out.insert(key);
  for (const auto& c : n.children) keys(c, key + "/" + c.cause + ">" + c.pattern, out);
}

struct BruteForce {
  bool exists = false;
  double best_s = std::numeric_limits<double>::infinity();
  long tried = 0;
  std::set<std::string> uncovered;  // frame keys a plan had that the enumeration did not pin
};

struct Pick {
  std::string robot, tool;
};

/// Every robot with every tool it has.
std::vector<Pick> picks_of(const core::WorkcellModel& model) {
  std::vector<Pick> picks;
  for (const auto& r : model.robots) {
    for (const auto& t : r.tools) picks.push_back({r.id, t.name});
  }
  return picks;
}

/// The grip points of `object`.
std::vector<std::string> grips(const core::WorkcellModel& model, const std::string& object) {
  std::vector<std::string> out;
  for (const auto& o : model.objects) {
    if (o.id != object) continue;
    for (const auto& g : o.grip_points) out.push_back(g.name);
  }
  return out;
}

/// How an obstacle in the way is cleared: by whom, gripped where, parked where.
struct Clear {
  Pick pick;
  std::string grip, place;
};

/// An obstacle in the way of either part at its wireframe: where it could go (each parking
/// place, resting on its floor) and how it is gripped. One empty clear when nothing is in the way.
std::vector<Clear> clears_of(const Assembly& as, const Projection& world,
                             const std::vector<Pick>& picks) {
  const auto& model = world.model();
  std::vector<int> blockers;
  for (const auto& part : {as.a, as.b}) {
    const int o = world.object_index(part);
    for (int x : world.blockers(o, world.object(o).wireframe, false)) {
      if (std::find(blockers.begin(), blockers.end(), x) == blockers.end()) blockers.push_back(x);
    }
  }
  std::vector<Clear> clears;
  if (blockers.empty()) {
    clears.push_back({});  // nothing to clear: no pins for it
    return clears;
  }
  EXPECT_EQ(blockers.size(), 1U) << "the brute force clears one obstacle";
  const auto& ob = world.object(blockers.front());
  const double half = (ob.pose.linear().cwiseAbs() * ob.spec->size_m).z() / 2;
  for (const auto& loc : model.locations) {
    if (loc.kind != "parking") continue;
    Pose p = ob.pose;
    p.translation() = loc.center.translation();
    p.translation().z() = loc.center.translation().z() - loc.size_m.z() / 2 + half;
    for (const auto& pick : picks) {
      for (const auto& g : grips(model, ob.spec->id))
        clears.push_back({pick, g, Value(p).to_string()});
    }
  }
  return clears;
}

/// Fixes every choice of the weld of `a` and `b` in turn.
BruteForce brute_force(const Cell& cell, const Assembly& as, const Projection& world,
                       const TaskView& task) {
  const auto& model = world.model();
  const std::vector<Pick> picks = picks_of(model);
  const std::vector<Clear> clears = clears_of(as, world, picks);
  BruteForce out;
  SolverOptions options;
  options.backtrack = false;  // the thesis's search, every choice fixed
  options.alternatives = 0;
  for (const auto& torch : picks) {
    for (const auto& p1 : picks) {
      for (const auto& g1 : grips(model, as.a)) {
        for (const auto& p2 : picks) {
          for (const auto& g2 : grips(model, as.b)) {
            for (const auto& clear : clears) {
              Pins pins;
              pins[kRoot] = {{"?agent", torch.robot}, {"?end_effector", torch.tool}};
              pins[kPart1] = {
                  {"?agent", p1.robot}, {"?end_effector", p1.tool}, {"?grip_point", g1}};
              pins[kPart2] = {
                  {"?agent", p2.robot}, {"?end_effector", p2.tool}, {"?grip_point", g2}};
              if (!clear.place.empty()) {
                for (const auto& k : {kPart1 + kBlocked, kPart2 + kBlocked}) {
                  pins[k] = {{"?agent", clear.pick.robot},
                             {"?end_effector", clear.pick.tool},
                             {"?grip_point", clear.grip},
                             {"?goal_position", clear.place}};
                }
              }
              options.pins = std::move(pins);
              const Solver solver(*cell.scenario.patterns, *cell.kinematics, options);
              const Plan p = solver.plan(task, world);
              ++out.tried;
              if (p.status != Plan::Status::kPlanned) continue;
              std::set<std::string> ks;
              keys(p.tree, kRoot, ks);
              for (const auto& k : ks) {
                if (!options.pins.count(k)) out.uncovered.insert(k);
              }
              out.exists = true;
              out.best_s = std::min(out.best_s, p.makespan_s);
            }
          }
        }
      }
    }
  }
  return out;
}

struct Tally {
  int tasks = 0, planned = 0, first_answer_failed = 0, better_than_first = 0;
};

/// MRS against the brute force on the first weld of each station of `cell`.
void oracle(const Cell& cell, const std::string& what, Tally& tally) {
  for (const auto& as : first_assemblies(cell.scenario)) {
    SCOPED_TRACE(fmt::format("{}: weld of {} and {}", what, as.a, as.b));
    const Projection world(config::model_after_drags(cell.scenario, as.until_s));
    const TaskView task{"Weld_Metal_Part", {as.a, as.b}};
    SolverOptions options;
    options.alternatives = 0;
    options.max_nodes = 1'000'000;
    const Solver solver(*cell.scenario.patterns, *cell.kinematics, options);
    const Plan plan = solver.plan(task, world);
    const BruteForce truth = brute_force(cell, as, world, task);
    ++tally.tasks;
    EXPECT_TRUE(truth.uncovered.empty()) << *truth.uncovered.begin();
    EXPECT_TRUE(plan.search.exhausted) << plan.search.stopped_by;
    ASSERT_EQ(plan.status == Plan::Status::kPlanned, truth.exists)
        << "brute force: " << (truth.exists ? "a plan exists" : "no plan") << " (" << truth.tried
        << " bindings); MRS: " << to_string(plan.status) << " "
        << (plan.user_request ? plan.user_request->message : plan.failure);
    if (!truth.exists) continue;
    ++tally.planned;
    EXPECT_NEAR(plan.makespan_s, truth.best_s, 1e-9) << to_json(plan).dump(1);
    SolverOptions thesis = options;
    thesis.backtrack = false;
    const Plan first = Solver(*cell.scenario.patterns, *cell.kinematics, thesis).plan(task, world);
    if (first.status != Plan::Status::kPlanned) {
      ++tally.first_answer_failed;
      EXPECT_FALSE(plan.search.first_answer);
    } else if (first.makespan_s > plan.makespan_s + 1e-9) {
      ++tally.better_than_first;
      EXPECT_FALSE(plan.search.first_answer);
    } else {
      EXPECT_TRUE(plan.search.first_answer);
    }
  }
}

TEST(PlanSearchTest, FindsAPlanExactlyWhenOneExistsAndTheBestMakespan) {
  Tally tally;
  for (const int robots : {3, 6}) {
    for (std::uint64_t seed = 1; seed <= (robots == 3 ? 3U : 2U); ++seed) {
      const Cell cell = generated(robots, 8, seed);
      ASSERT_TRUE(cell.kinematics);
      oracle(cell, fmt::format("{} robots, seed {}", robots, seed), tally);
    }
  }
  // The case study with each part's grip points in the other order: the thesis's search grips
  // metal_part_1 at its inner end first, and metal_part_2's gripper then has no room at either
  // of its grip points (AgentGoalPos_Clear): the first answer needs the operator, although
  // gripping part 1 at its outer end would do.
  auto cs = testing::CaseStudy::load([](config::Scenario& s) {
    for (const char* part : {"metal_part_1", "metal_part_2"}) {
      auto& g = s.model.object(part)->grip_points;
      std::reverse(g.begin(), g.end());
    }
  });
  ASSERT_TRUE(cs.kinematics);
  oracle(Cell{std::move(cs.scenario), std::move(cs.kinematics)}, "case study, grips reversed",
         tally);
  // The case study with the welder moved 1 m further from the welding location than its arm
  // reaches: no plan, and the brute force agrees (the planner's side of it is a proof: every
  // reach answer of the shipped arms is the closed form's).
  auto far = testing::CaseStudy::load([](config::Scenario& s) {
    auto* welder = s.model.robot("robot_3");
    welder->base.translation() +=
        (welder->base.translation() - Eigen::Vector3d(0.8, 0.0, 0)).normalized() * 1.0;
  });
  ASSERT_TRUE(far.kinematics);
  const int planned_before = tally.planned;
  oracle(Cell{std::move(far.scenario), std::move(far.kinematics)}, "case study, welder too far",
         tally);
  EXPECT_EQ(tally.planned, planned_before);
  std::printf(
      "%d welds, %d can be planned; the first answer needed the operator in %d, was "
      "slower than the best in %d\n",
      tally.tasks, tally.planned, tally.first_answer_failed, tally.better_than_first);
  EXPECT_GT(tally.planned, 0);
  EXPECT_GT(tally.tasks, tally.planned);  // and some cannot be planned
  EXPECT_GT(tally.first_answer_failed, 0);
}

// The search says how it ended: every choice tried (the cell cannot do it), or the budget.
TEST(PlanSearchTest, TheRequestSaysWhetherEveryChoiceWasTriedOrTheBudgetRanOut) {
  const TaskView weld{"Weld_Metal_Part", {"metal_part_1", "metal_part_2"}};
  {
    const auto cs = testing::CaseStudy::load();
    SolverOptions o;
    o.max_nodes = 3;
    const Plan plan = Solver(*cs.scenario.patterns, *cs.kinematics, o).plan(weld, cs.world_at(4.0));
    ASSERT_EQ(plan.status, Plan::Status::kPlanned);  // the first answer, found before the search
    EXPECT_TRUE(plan.search.first_answer);
    EXPECT_FALSE(plan.search.exhausted);
    EXPECT_EQ(plan.search.stopped_by, "the node budget (3 nodes)");
    const Plan full = Solver(*cs.scenario.patterns, *cs.kinematics).plan(weld, cs.world_at(4.0));
    EXPECT_TRUE(full.search.exhausted);
    EXPECT_GT(full.search.nodes, 3);
    EXPECT_EQ(tree_text(full.tree), tree_text(plan.tree));
  }
  const auto cs = testing::CaseStudy::load(
      [](config::Scenario& s) { s.model.object("metal_part_1")->mass_kg = 50; });
  const Plan plan = Solver(*cs.scenario.patterns, *cs.kinematics).plan(weld, cs.world_at(4.0));
  ASSERT_EQ(plan.status, Plan::Status::kNeedsUser);
  EXPECT_TRUE(plan.search.exhausted);
  EXPECT_EQ(plan.search.plans, 0);
  EXPECT_EQ(plan.search.decided, "move_object.AgentObject_Suitable");
  ASSERT_TRUE(plan.user_request);
  EXPECT_NE(plan.user_request->message.find("every choice was tried"), std::string::npos)
      << plan.user_request->message;
  SolverOptions o;
  o.max_nodes = 3;
  const Plan cut = Solver(*cs.scenario.patterns, *cs.kinematics, o).plan(weld, cs.world_at(4.0));
  ASSERT_TRUE(cut.user_request);
  EXPECT_FALSE(cut.search.exhausted);
  EXPECT_NE(cut.user_request->message.find(
                "the search stopped at the node budget (3 nodes) without a plan"),
            std::string::npos)
      << cut.user_request->message;
}

// A reach check that fails on a pose the numerical inverse kinematics found nothing for is no
// proof: the search that tried every choice says that no plan was found within the budget,
// never "every choice was tried" alone (docs/patterns.md, "When no plan is a proof").
TEST(PlanSearchTest, NoPlanIsAProofOnlyIfEveryReachAnswerIs) {
  // The case study's kinematics, except that the welder's answers are "not found".
  struct Unsure final : core::Kinematics {
    const core::Kinematics& real;
    explicit Unsure(const core::Kinematics& k) : real(k) {}
    bool reachable(const std::string& r, const Eigen::Isometry3d& t) const override {
      return r != "robot_3" && real.reachable(r, t);
    }
    Reach reach(const std::string& r, const Eigen::Isometry3d& t) const override {
      return r == "robot_3" ? Reach::kNotFound : real.reach(r, t);
    }
    double travel_time_s(const std::string& r, const Eigen::Isometry3d& a,
                         const Eigen::Isometry3d& b) const override {
      return real.travel_time_s(r, a, b);
    }
  };
  const TaskView weld{"Weld_Metal_Part", {"metal_part_1", "metal_part_2"}};
  const auto cs = testing::CaseStudy::load();
  const Unsure kin(*cs.kinematics);
  const Plan plan = Solver(*cs.scenario.patterns, kin).plan(weld, cs.world_at(4.0));
  ASSERT_EQ(plan.status, Plan::Status::kNeedsUser);
  EXPECT_TRUE(plan.search.exhausted);
  EXPECT_GT(plan.search.unproven, 0);
  EXPECT_FALSE(plan.search.proof());
  ASSERT_TRUE(plan.user_request);
  const auto& m = plan.user_request->message;
  EXPECT_NE(m.find("no plan found within the inverse kinematics' budget"), std::string::npos) << m;
  EXPECT_NE(m.find("not a proof"), std::string::npos) << m;
  EXPECT_NE(m.find("found no arm configuration for"), std::string::npos) << m;
  EXPECT_EQ(m.find("cannot reach"), std::string::npos) << m;
  // The same cell with the real kinematics and the welder out of reach is a proof, and says
  // which fact proves it.
  const auto far = testing::CaseStudy::load([](config::Scenario& s) {
    auto* welder = s.model.robot("robot_3");
    welder->base.translation() +=
        (welder->base.translation() - Eigen::Vector3d(0.8, 0.0, 0)).normalized() * 1.0;
  });
  const Plan none = Solver(*far.scenario.patterns, *far.kinematics).plan(weld, far.world_at(4.0));
  ASSERT_TRUE(none.user_request);
  EXPECT_TRUE(none.search.proof());
  EXPECT_NE(none.user_request->message.find("every choice was tried"), std::string::npos)
      << none.user_request->message;
  EXPECT_NE(none.user_request->message.find("cannot reach"), std::string::npos)
      << none.user_request->message;
}

// IsCompound_Safe holds on the simulation's record of the weld (its parts' welding spots within
// 1 cm when the torch joined them), not on a composite merely existing.
TEST(PlanSearchTest, IsCompoundSafeReadsTheRecordOfTheWeld) {
  struct NoArm final : core::Kinematics {
    bool reachable(const std::string&, const Eigen::Isometry3d&) const override { return false; }
    double travel_time_s(const std::string&, const Eigen::Isometry3d&,
                         const Eigen::Isometry3d&) const override {
      return std::numeric_limits<double>::infinity();
    }
  } kin;
  const auto* c = Library::standard().constraint("IsCompound_Safe");
  ASSERT_NE(c, nullptr);
  const TaskView task{"Move_Metal_Part", {"c"}};
  const auto check = [&](std::vector<std::string> parts, std::optional<double> gap) {
    auto model = std::make_shared<core::WorkcellModel>();
    core::ObjectSpec o;
    o.id = "c";
    o.kind = "composite";
    o.parts = std::move(parts);
    o.weld_gap_m = gap;
    model->objects.push_back(o);
    const Projection world(model);
    return c->check({Value("c")}, EvalContext{world, kin, task}).holds;
  };
  EXPECT_TRUE(check({"a", "b"}, 0.0004));
  EXPECT_TRUE(check({"a", "b"}, 0.01));
  EXPECT_FALSE(check({"a", "b"}, 0.02));          // the spots did not meet
  EXPECT_FALSE(check({"a", "b"}, std::nullopt));  // no weld made it
  EXPECT_FALSE(check({}, 0.0));                   // not a composite
}

/// The choices of a plan tree, as pins.
void pins_of(const PlanNode& n, const std::string& key, Pins& out) {
  for (const auto& [var, value] : n.bindings) out[key][var] = value;
  for (const auto& c : n.children) pins_of(c, key + "/" + c.cause + ">" + c.pattern, out);
}

// The alternatives come from the branch and bound search as it found them; the thesis's search
// with their choices pinned makes the same plan (the same tree, the same steps and orderings).
TEST(PlanSearchTest, AnAlternativeIsThePlanItsChoicesMake) {
  int compared = 0;
  const auto compare = [&](const Cell& cell, const std::string& what) {
    for (const auto& as : first_assemblies(cell.scenario)) {
      const TaskView task{"Weld_Metal_Part", {as.a, as.b}};
      const Projection world(config::model_after_drags(cell.scenario, as.until_s));
      SolverOptions options;
      options.alternatives = 3;
      const auto plan =
          Solver(*cell.scenario.patterns, *cell.kinematics, options).plan(task, world);
      for (const auto& alt : plan.alternatives) {
        SolverOptions pinned;
        pinned.alternatives = 0;
        pins_of(alt.tree, alt.tree.pattern, pinned.pins);
        const auto again =
            Solver(*cell.scenario.patterns, *cell.kinematics, pinned).plan(task, world);
        ASSERT_EQ(again.status, Plan::Status::kPlanned) << what;
        EXPECT_EQ(to_json(again.tree).dump(), to_json(alt.tree).dump()) << what;
        EXPECT_EQ(to_json(again)["steps"].dump(), to_json(alt)["steps"].dump()) << what;
        EXPECT_DOUBLE_EQ(again.makespan_s, alt.makespan_s) << what;
        EXPECT_EQ(again.invocations, alt.invocations) << what;
        ++compared;
      }
    }
  };
  for (const int robots : {3, 6, 10}) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const Cell cell = generated(robots, 2 * robots, seed);
      ASSERT_TRUE(cell.kinematics);
      compare(cell, fmt::format("{} robots, seed {}", robots, seed));
    }
  }
  auto cs = testing::CaseStudy::load();
  ASSERT_TRUE(cs.kinematics);
  compare(Cell{std::move(cs.scenario), std::move(cs.kinematics)}, "case study");
  std::printf("%d alternatives compared\n", compared);
  EXPECT_GE(compared, 5);  // not vacuous (8 when written)
}

}  // namespace
}  // namespace mrs::planner
