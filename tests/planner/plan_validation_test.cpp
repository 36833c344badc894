// Issue "every plan offered can be executed": the plan validator (planner/validate.hpp) passes
// every plan and alternative the planner makes, on the case study and its variants and on
// generated cells; and removing any ordering edge that a causal link needs is caught, checked
// against an independent method: the removal's witness order (and a sample of random orders)
// replayed step by step on the projection.

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <random>
#include <set>

#include "mrs/config/generate.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/planner/plan_json.hpp"
#include "mrs/planner/solver.hpp"
#include "mrs/planner/validate.hpp"
#include "mrs/sim/kinematics_cache.hpp"
#include "support/case_study.hpp"

namespace mrs::planner {
namespace {

using testing::CaseStudy;

const TaskView kWeld{"Weld_Metal_Part", {"metal_part_1", "metal_part_2"}};

/// A plan and the projection it was made on.
struct Made {
  std::string what;
  Plan plan;
  std::shared_ptr<const core::WorkcellModel> model;
};

/// Every plan of `best`: itself and its alternatives.
std::vector<const Plan*> all_of(const Plan& best) {
  std::vector<const Plan*> out{&best};
  for (const auto& a : best.alternatives) out.push_back(&a);
  return out;
}

SolverOptions five_alternatives() {
  SolverOptions o;
  o.alternatives = 5;
  return o;
}

std::vector<Made> case_study_plans(const std::string& what,
                                   const std::function<void(config::Scenario&)>& edit = {}) {
  const auto cs = CaseStudy::load(edit);
  EXPECT_TRUE(cs.kinematics);
  if (!cs.kinematics) return {};
  Solver solver(*cs.scenario.patterns, *cs.kinematics, five_alternatives());
  auto model = cs.model_at(4.0);
  Plan weld = solver.plan(kWeld, Projection(model));
  EXPECT_EQ(weld.status, Plan::Status::kPlanned) << what;
  std::vector<Made> out;
  out.push_back({what + " weld", weld, model});
  // The pallet task, on the cell as the weld leaves it.
  if (weld.status == Plan::Status::kPlanned) {
    const Projection after = solver.apply(weld, Projection(cs.model_at(61.0)));
    // The projection after the weld knows the composite; plan from it directly.
    const TaskView move{"Move_Metal_Part", {"metal_part_1+metal_part_2"}};
    Plan place = solver.plan(move, after);
    if (place.status == Plan::Status::kPlanned) {
      const auto v = validate(place, after);
      EXPECT_TRUE(v.ok()) << what << " pallet: " << (v.ok() ? "" : v.faults.front().message);
    }
  }
  return out;
}

std::vector<Made> generated_plans(int robots, std::uint64_t seed) {
  config::GenerateOptions g;
  g.robots = robots;
  g.parts = robots * 2;
  g.seed = seed;
  g.config_dir = std::string(MRS_SOURCE_DIR) + "/config";
  auto s = config::parse_scenario(config::generate_scenario(g), "generated.yaml",
                                  std::string(MRS_SOURCE_DIR) + "/config/scenarios");
  EXPECT_TRUE(s) << s.error().to_string();
  if (!s) return {};
  auto kin = config::make_kinematics(*s);
  Solver solver(*s->patterns, *kin, five_alternatives());
  // Each station's first weld, on the cell as the script leaves it when the second part's
  // wireframe is in place.
  std::vector<Made> out;
  std::set<std::string> stations;
  std::string pending;
  for (const auto& e : s->script) {
    if (e.kind != core::PhysicalEvent::Kind::kDrag || e.object.find('+') != std::string::npos)
      continue;
    if (pending.empty()) {
      pending = e.object;
      continue;
    }
    if (stations.insert(e.location).second) {
      auto model = config::model_after_drags(*s, e.time_s + 0.5);
      Plan p = solver.plan(TaskView{"Weld_Metal_Part", {pending, e.object}}, Projection(model));
      if (p.status == Plan::Status::kPlanned)
        out.push_back(
            {fmt::format("{} robots seed {} weld of {} and {}", robots, seed, pending, e.object),
             std::move(p), model});
    }
    pending.clear();
  }
  EXPECT_FALSE(out.empty()) << robots << " robots seed " << seed;
  return out;
}

/// A random order the plan's `after` lists allow (Kahn's algorithm, a random ready step first).
std::vector<core::StepId> random_order(const Plan& p, std::mt19937_64& rng) {
  std::map<core::StepId, std::size_t> index;
  for (std::size_t i = 0; i < p.steps.size(); ++i) index.emplace(p.steps[i].id, i);
  std::vector<std::size_t> missing(p.steps.size());
  std::vector<std::vector<std::size_t>> succs(p.steps.size());
  for (std::size_t i = 0; i < p.steps.size(); ++i) {
    for (const auto& a : p.steps[i].after) {
      ++missing[i];
      succs[index.at(a)].push_back(i);
    }
  }
  std::vector<std::size_t> ready;
  for (std::size_t i = 0; i < p.steps.size(); ++i) {
    if (missing[i] == 0) ready.push_back(i);
  }
  std::vector<core::StepId> out;
  while (!ready.empty()) {
    std::uniform_int_distribution<std::size_t> pick(0, ready.size() - 1);
    const std::size_t k = pick(rng);
    const std::size_t i = ready[k];
    ready.erase(ready.begin() + static_cast<std::ptrdiff_t>(k));
    out.push_back(p.steps[i].id);
    for (std::size_t j : succs[i]) {
      if (--missing[j] == 0) ready.push_back(j);
    }
  }
  return out;
}

std::vector<Made> every_plan() {
  std::vector<Made> out;
  auto add = [&](std::vector<Made> v) {
    for (auto& m : v) out.push_back(std::move(m));
  };
  add(case_study_plans("case study"));
  add(case_study_plans("case study without parking_2", [](config::Scenario& s) {
    std::erase_if(s.model.locations,
                  [](const core::LocationSpec& l) { return l.name == "parking_2"; });
  }));
  add(case_study_plans("case study, robots in the order 2 3 1", [](config::Scenario& s) {
    std::rotate(s.model.robots.begin(), s.model.robots.begin() + 1, s.model.robots.end());
  }));
  add(case_study_plans("case study, robots in the order 3 1 2", [](config::Scenario& s) {
    std::rotate(s.model.robots.begin(), s.model.robots.begin() + 2, s.model.robots.end());
  }));
  for (std::uint64_t seed = 1; seed <= 5; ++seed) add(generated_plans(10, seed));
  for (std::uint64_t seed = 1; seed <= 5; ++seed) add(generated_plans(30, seed));
  return out;
}

const std::vector<Made>& plans() {
  static const std::vector<Made> all = every_plan();
  return all;
}

TEST(PlanValidationTest, EveryPlanAndAlternativeIsValid) {
  long checked = 0, alternatives = 0;
  for (const auto& m : plans()) {
    const Projection world(m.model);
    for (const Plan* p : all_of(m.plan)) {
      EXPECT_TRUE(p->validated) << m.what;
      const auto v = validate(*p, world);
      EXPECT_TRUE(v.ok()) << m.what << ": " << (v.ok() ? "" : v.faults.front().message);
      EXPECT_GT(v.preconditions, 0);
      // The plan's own order, and a sample of the others, replayed.
      EXPECT_EQ(replay_fault(*p, world,
                             [&] {
                               std::vector<core::StepId> ids;
                               for (const auto& s : p->steps) ids.push_back(s.id);
                               return ids;
                             }()),
                "")
          << m.what;
      std::mt19937_64 rng(static_cast<std::uint64_t>(checked) + 1);
      for (int k = 0; k < 5; ++k)
        EXPECT_EQ(replay_fault(*p, world, random_order(*p, rng)), "") << m.what;
      ++checked;
      if (p != &m.plan) ++alternatives;
    }
    EXPECT_EQ(m.plan.search.invalid, 0) << m.what << ": " << m.plan.search.invalid_fault;
  }
  EXPECT_GT(checked, 40);
  EXPECT_GT(alternatives, 20);
}

TEST(PlanValidationTest, RemovingAnEdgeACausalLinkNeedsIsCaughtAndNamed) {
  long removals = 0, caught = 0;
  for (const auto& m : plans()) {
    const Projection world(m.model);
    for (const Plan* p : all_of(m.plan)) {
      for (std::size_t i = 0; i < p->steps.size(); ++i) {
        for (std::size_t k = 0; k < p->steps[i].after.size(); ++k) {
          Plan cut = *p;
          const std::string edge = cut.steps[i].id.str() + " after " + cut.steps[i].after[k].str();
          cut.steps[i].after.erase(cut.steps[i].after.begin() + static_cast<std::ptrdiff_t>(k));
          ++removals;
          const auto v = validate(cut, world);
          if (!v.ok()) {
            ++caught;
            // Named, and shown: the fault's witness order fails when played.
            for (const auto& f : v.faults) {
              EXPECT_FALSE(f.step.empty()) << f.message;
              EXPECT_FALSE(f.precondition.empty()) << f.message;
              EXPECT_NE(f.message.find(f.step.str()), std::string::npos) << f.message;
              if (!f.witness.empty()) {
                EXPECT_NE(replay_fault(cut, world, f.witness), "")
                    << m.what << ", without " << edge << ": " << f.message;
              }
            }
            continue;
          }
          // Not caught: then no order the cut plan allows may fail (a sample of them).
          std::mt19937_64 rng(static_cast<std::uint64_t>(removals));
          for (int n = 0; n < 3; ++n) {
            EXPECT_EQ(replay_fault(cut, world, random_order(cut, rng)), "")
                << m.what << ", without " << edge << ": the validator passed it";
          }
        }
      }
    }
  }
  EXPECT_GT(removals, 1000);
  EXPECT_GT(caught, 100);
  std::cout << removals << " edges removed one at a time, " << caught
            << " removals broke a causal link and were caught\n";
}

TEST(PlanValidationTest, APlacedPartWaitsForTheObstacleAnotherPatternClears) {
  // Without parking_2 robot_2 clears the obstacle for metal_part_1 while robot_1 brings
  // metal_part_2 beside it: robot_1's part must not come down before the obstacle is gone,
  // although no pattern of robot_1's invoked the clearing.
  for (const auto& m : plans()) {
    if (m.what != "case study without parking_2 weld") continue;
    const Plan& p = m.plan;
    std::map<core::StepId, const PlanStep*> by_id;
    for (const auto& s : p.steps) by_id[s.id] = &s;
    const auto v = validate(p, Projection(m.model));
    EXPECT_TRUE(v.ok());
    bool waits = false;
    for (const auto& s : p.steps) {
      if (s.robot != "robot_1" || s.primitive.object != "metal_part_2" ||
          s.primitive.kind != StepKind::kMoveTo)
        continue;
      for (const auto& a : s.after) {
        const auto* w = by_id.at(a);
        if (w->robot != s.robot && w->primitive.object == "obstacle") waits = true;
      }
    }
    EXPECT_TRUE(waits) << to_json(p).dump(1);
    return;
  }
  ADD_FAILURE() << "no plan of the case study without parking_2";
}

}  // namespace
}  // namespace mrs::planner
