// The case study with a vendor's arm: robot_2 is the unchanged KUKA KR16-2 URDF of the corpus,
// which ends at the flange (tool0, z out of the flange), with its gripper's tool centre point
// declared in the scenario. The planner checks the arms' links along every motion; the same cell
// planned without that check collides in the simulation.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "mrs/config/scenario.hpp"
#include "mrs/planner/plan_json.hpp"
#include "mrs/session/session.hpp"
#include "test_data.hpp"

namespace mrs::session {
namespace {

/// The shipped case study with robot_2 replaced by the KR16-2: its base where robot_2's is, its
/// home the vendor's usual one (upper arm up, forearm forward, hand down), a gripper 15 cm long
/// whose x axis (MRS's tool direction) is the flange's z axis.
std::string kr16_case_study() {
  std::ifstream in(config::shipped_scenario(MRS_SOURCE_DIR));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  const auto from = s.find("  - id: robot_2");
  const auto to = s.find("  - id: robot_3");
  EXPECT_NE(from, std::string::npos);
  EXPECT_NE(to, std::string::npos);
  s.replace(from, to - from,
            "  - id: robot_2\n"
            "    urdf: " +
                mrs::testing::shared_data() +
                "/urdf/kuka_kr16_2.urdf\n"
                "    base: {xyz: [1.5, 0.35, 0.0]}\n"
                "    home: [0.0, -1.5708, 1.5708, 0.0, 1.5708, 0.0]\n"
                "    tools:\n"
                "      - {name: gripper_2, kind: gripper, max_object_m: 0.5,\n"
                "         tcp: {xyz: [0, 0, 0.15], rpy: [0, -1.5707963, 0]}}\n"
                "    payload_kg: 10\n"
                "    capabilities: [grasp]\n");
  return s;
}

config::Scenario load() {
  const std::string dir = std::string(MRS_SOURCE_DIR) + "/config/scenarios";
  auto r = config::parse_scenario(kr16_case_study(), dir + "/weld_cell_kr16.yaml", dir);
  EXPECT_TRUE(r) << r.error().to_string();
  return std::move(*r);
}

RunResult run_it(bool check_arms) {
  RunOptions o;
  o.deterministic = true;
  o.solver.check_arms = check_arms;
  auto r = run(load(), o);
  EXPECT_TRUE(r) << r.error().message;
  return std::move(*r);
}

std::string collisions(const RunResult& r) {
  std::string out;
  for (const auto& t : r.tasks) {
    if (!t.execution) continue;
    for (const auto& s : t.execution->steps)
      if (s.outcome.reason.find("collision") != std::string::npos) out += s.outcome.reason + "\n";
  }
  return out;
}

TEST(IndustrialCaseStudyTest, AKukaKr16AsRobotTwoPlansAndExecutesWithoutCollision) {
  MRS_REQUIRE_CORPUS();
  const auto r = run_it(true);
  ASSERT_GE(r.tasks.size(), 2u);
  const auto& weld = r.tasks[0];
  ASSERT_EQ(weld.plan.status, planner::Plan::Status::kPlanned)
      << (weld.plan.user_request ? weld.plan.user_request->message : weld.plan.failure);
  // The thesis's assignments (figure 5-6): the KUKA fetches metal_part_1, robot_1 clears the
  // obstacle and brings metal_part_2, robot_3 welds.
  EXPECT_EQ(
      planner::tree_text(weld.plan.tree),
      "1. weld_objects (level 1)  ?object_1=metal_part_1  ?object_2=metal_part_2  ?agent=robot_3\n"
      "  2. move_object (level 2) <- IsObj_1_InPosition  ?object=metal_part_1  ?agent=robot_2\n"
      "    3. move_object (level 3) <- IsGoalPositionFree  ?object=obstacle  ?agent=robot_1\n"
      "  4. move_object (level 2) <- IsObj_2_InPosition  ?object=metal_part_2  ?agent=robot_1\n");
  EXPECT_GT(weld.plan.search.arm_checks, 0);
  for (const auto& t : r.tasks) {
    ASSERT_TRUE(t.execution) << t.task.action;
    EXPECT_TRUE(t.execution->ok) << t.task.action << ": " << t.execution->failure;
  }
  EXPECT_EQ(collisions(r), "");
  bool on_pallet = false;
  for (const auto& o : r.objects) {
    if (o.id != "metal_part_1+metal_part_2") continue;
    on_pallet = o.solid.x() > 0.0 && o.solid.x() < 0.4 && o.solid.y() > 0.6 && o.solid.y() < 1.0;
  }
  EXPECT_TRUE(on_pallet);
}

TEST(IndustrialCaseStudyTest, PlannedWithoutTheArmCheckTheSameCellCollides) {
  MRS_REQUIRE_CORPUS();
  const auto r = run_it(false);
  EXPECT_NE(collisions(r), "");
}

}  // namespace
}  // namespace mrs::session
