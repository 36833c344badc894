// The planning actors on the deterministic runtime: the same plans as the solver alone under
// every seed, the controller's rejections, and its log of who used which pattern.

#include "mrs/planner/planner_actors.hpp"

#include <gtest/gtest.h>

#include "mrs/actors/deterministic_runtime.hpp"
#include "mrs/planner/plan_json.hpp"
#include "support/case_study.hpp"
#include "support/collector.hpp"

namespace mrs::planner {
namespace {

using namespace std::chrono_literals;
using testing::CaseStudy;

core::TaskDescription task(std::uint64_t seq, std::string action,
                           std::vector<std::string> objects) {
  core::TaskDescription t;
  t.seq = seq;
  t.action = std::move(action);
  t.objects = std::move(objects);
  t.time_s = 4.0;
  t.operator_id = "operator_1";
  return t;
}

TEST(PlannerActorsTest, TheWeldPlanIsTheSameUnderEverySeed) {
  const auto cs = CaseStudy::load();
  const auto world = cs.model_at(4.0);
  const std::string expected =
      to_json(Solver(*cs.scenario.patterns, *cs.kinematics)
                  .plan(TaskView{"Weld_Metal_Part", {"metal_part_1", "metal_part_2"}},
                        Projection(world)))
          .dump();
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    actors::DeterministicRuntime rt(seed);
    auto [probe, out] = testing::collect<PlanReady>(rt, "probe");
    auto p = spawn_planner(rt, cs.scenario.patterns, *cs.kinematics, {}, probe);
    p.controller.send(
        PlanTask{task(1, "Weld_Metal_Part", {"metal_part_1", "metal_part_2"}), world});
    rt.run_until_idle();
    ASSERT_EQ(out->of<PlanReady>().size(), 1u);
    auto plan = out->of<PlanReady>()[0].plan;
    EXPECT_EQ(plan.task_seq, 1u);
    plan.task_seq = 0;
    EXPECT_EQ(to_json(plan).dump(), expected) << "seed " << seed;

    const auto asked = testing::ask(rt, p.controller, GetUsageLog{}, actors::Duration{1s});
    rt.run_until_idle();
    ASSERT_TRUE(asked->has_value());
    const auto& log = **asked;
    ASSERT_EQ(log.size(), 4u);
    EXPECT_EQ(log[0].pattern, "weld_objects");
    EXPECT_EQ(log[0].operator_id, "operator_1");
    EXPECT_EQ(log[2].pattern, "move_object");
    EXPECT_EQ(log[2].level, 3);
  }
}

TEST(PlannerActorsTest, TheControllerRejectsWhatCannotBePlannedWithAReason) {
  const auto cs = CaseStudy::load();
  const auto world = cs.model_at(4.0);
  actors::DeterministicRuntime rt(3);
  auto [probe, out] = testing::collect<PlanReady>(rt, "probe");
  auto p = spawn_planner(rt, cs.scenario.patterns, *cs.kinematics, {}, probe);
  p.controller.send(PlanTask{task(1, "Paint_Part", {"metal_part_1"}), world});
  p.controller.send(PlanTask{task(2, "Move_Metal_Part", {"metal_part_9"}), world});
  p.controller.send(PlanTask{task(3, "Weld_Metal_Part", {"metal_part_1", "metal_part_2"}), world});
  rt.run_until_idle();
  // Which objects a plan may be made for is the session's policy's to say (PolicyTest), not
  // the controller's.
  ASSERT_EQ(out->of<PlanReady>().size(), 3u);
  std::map<std::uint64_t, Plan> by_seq;
  for (auto& r : out->of<PlanReady>()) by_seq[r.task.seq] = r.plan;
  EXPECT_EQ(by_seq[1].status, Plan::Status::kFailed);
  EXPECT_EQ(by_seq[1].failure, "no action pattern plans Paint_Part");
  EXPECT_EQ(by_seq[2].failure, "the workcell has no object 'metal_part_9'");
  EXPECT_EQ(by_seq[3].status, Plan::Status::kPlanned);
}

}  // namespace
}  // namespace mrs::planner
