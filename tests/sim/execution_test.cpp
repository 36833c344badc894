// Robots executing a plan concurrently in simulated time, on the deterministic runtime.

#include "mrs/sim/execution.hpp"

#include <gtest/gtest.h>

#include "mrs/actors/deterministic_runtime.hpp"
#include "mrs/sim/world_snapshot.hpp"
#include "support/collector.hpp"
#include "test_data.hpp"

namespace mrs::sim {
namespace {

Eigen::Isometry3d placed_at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

struct TwoArmCell {
  explicit TwoArmCell(std::uint64_t seed) : rt(seed), world(std::make_shared<Workcell>(seed)) {
    auto m = RobotModel::load(mrs::testing::test_data() + "/urdf/six_axis_arm.urdf");
    EXPECT_TRUE(m) << m.error().to_string();
    model = std::make_shared<const RobotModel>(std::move(*m));
    EXPECT_TRUE(world->add_robot("robot_1", model, placed_at(0, 0, 0)));
    EXPECT_TRUE(world->add_robot("robot_2", model, placed_at(2, 0, 0)));
    // Upright, clear of the floor (at zero the six-axis arm lies along the floor).
    Eigen::VectorXd home(6);
    home << 0, -1.57, 0, -1.57, 0, 0;
    world->set_joints("robot_1", home);
    world->set_joints("robot_2", home);
    EXPECT_TRUE(
        world->add_object("part", Eigen::Vector3d(0.1, 0.1, 0.1), 1.0, placed_at(0.4, 0.2, 0.05)));
    auto probe = mrs::testing::collect<ExecutionReport>(rt, "probe");
    inbox = probe.inbox;
    reports = &inbox->of<ExecutionReport>();
    SimulationActor::Options o;
    o.reports = probe.address;
    sim = rt.spawn<SimulationActor>({.name = "simulation"}, world, o);
  }
  // A tool pose robot `r` can reach: the forward kinematics of some joint values.
  Eigen::Isometry3d reachable(const std::string& r, double j0) {
    Eigen::VectorXd q(6);
    q << j0, -1.2, 1.4, -0.6, 1.5, 0.2;
    return world->base(r) * model->forward(q);
  }

  actors::DeterministicRuntime rt;
  std::shared_ptr<Workcell> world;
  std::shared_ptr<const RobotModel> model;
  std::shared_ptr<mrs::testing::Inbox<ExecutionReport>> inbox;
  std::vector<ExecutionReport>* reports = nullptr;  ///< in arrival order
  actors::Address<SimulationProtocol> sim;
};

Primitive move_to(const Eigen::Isometry3d& target) {
  Primitive p;
  p.kind = StepKind::kMoveTo;
  p.target = target;
  return p;
}

TEST(ExecutionTest, IndependentStepsOfTwoRobotsRunAtTheSameSimulatedTime) {
  TwoArmCell cell(1);
  std::vector<PlanStep> plan{
      core::plan_step("s1", "robot_1", move_to(cell.reachable("robot_1", 0.5)), {}),
      core::plan_step("s2", "robot_2", move_to(cell.reachable("robot_2", -0.5)), {}),
      core::plan_step("s3", "robot_1", move_to(cell.reachable("robot_1", 1.0)), {"s1"}),
  };
  cell.sim.send(ExecutePlan{plan});
  cell.rt.run_until_idle();
  ASSERT_EQ(cell.reports->size(), 1U);
  const auto& r = cell.reports->front();
  ASSERT_TRUE(r.ok) << r.failure;
  ASSERT_EQ(r.steps.size(), 3U);
  EXPECT_LT(r.makespan_s, r.sequential_s);
  std::map<std::string, StepOutcome> by_id;
  for (const auto& s : r.steps) by_id[s.id] = s.outcome;
  EXPECT_DOUBLE_EQ(by_id["s1"].start_s, by_id["s2"].start_s);  // released together
  // Waited for s1, and started at the instant s1 ended (no message between them).
  EXPECT_DOUBLE_EQ(by_id["s3"].start_s, by_id["s1"].end_s);
  // The robot really is where it was sent, within 1 mm.
  const auto tool = cell.world->tool_pose("robot_1");
  EXPECT_LT((tool.translation() - cell.reachable("robot_1", 1.0).translation()).norm(), 1e-3);
}

TEST(ExecutionTest, AnUnreachableTargetFailsWithAReasonAndDependentsDoNotStart) {
  TwoArmCell cell(2);
  std::vector<PlanStep> plan{
      core::plan_step("far", "robot_1", move_to(placed_at(10, 0, 0)), {}),
      core::plan_step("then", "robot_1", move_to(cell.reachable("robot_1", 0.3)), {"far"}),
  };
  cell.sim.send(ExecutePlan{plan});
  cell.rt.run_until_idle();
  ASSERT_EQ(cell.reports->size(), 1U);
  const auto& r = cell.reports->front();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("unreachable"), std::string::npos) << r.failure;
  ASSERT_EQ(r.steps.size(), 1U);
}

TEST(ExecutionTest, ADriverThatComesBackLeavesARobotTakenOutUnavailable) {
  TwoArmCell cell(2);
  const auto grasp = [&](const char* id) {
    Primitive g;
    g.kind = StepKind::kGrasp;
    g.object = core::ObjectId{"part"};
    cell.sim.send(ExecutePlan{{core::plan_step(id, "robot_1", g)}, cell.reports->size()});
    cell.rt.run_until_idle();
    return cell.reports->back();
  };
  cell.sim.send(SetAvailable{"robot_1", false});        // the operator takes it out
  cell.sim.send(SetAvailable{"robot_1", false, true});  // its driver goes
  cell.sim.send(SetAvailable{"robot_1", true, true});   // and comes back
  auto r = grasp("g1");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("robot_1 is unavailable"), std::string::npos) << r.failure;
  cell.sim.send(SetAvailable{"robot_1", true});         // the operator puts it back
  cell.sim.send(SetAvailable{"robot_1", false, true});  // its driver goes
  r = grasp("g2");
  EXPECT_FALSE(r.ok) << "unavailable while its driver is gone";
  cell.sim.send(SetAvailable{"robot_1", true, true});
  r = grasp("g3");
  EXPECT_EQ(r.failure.find("unavailable"), std::string::npos) << r.failure;  // available again
}

TEST(ExecutionTest, ARobotCarriesAPart) {
  TwoArmCell cell(3);
  Primitive grasp;
  grasp.kind = StepKind::kGrasp;
  grasp.object = core::ObjectId{"part"};
  Primitive release;
  release.kind = StepKind::kRelease;
  {
    // The part where robot_1's gripper is (at home).
    Eigen::Isometry3d pose = cell.world->solid_pose("part");
    pose.translation() =
        cell.world->tool_pose("robot_1").translation() - Eigen::Vector3d(0, 0, 0.05);
    cell.world->place("part", pose);
  }
  const Eigen::Vector3d before = cell.world->solid_pose("part").translation();
  std::vector<PlanStep> plan{
      core::plan_step("g", "robot_1", grasp, {}),
      core::plan_step("m", "robot_1", move_to(cell.reachable("robot_1", 0.9)), {"g"}),
      core::plan_step("r", "robot_1", release, {"m"}),
  };
  cell.sim.send(ExecutePlan{plan});
  cell.rt.run_until_idle();
  ASSERT_EQ(cell.reports->size(), 1U);
  ASSERT_TRUE(cell.reports->front().ok) << cell.reports->front().failure;
  EXPECT_GT((cell.world->solid_pose("part").translation() - before).norm(), 0.1);
  EXPECT_FALSE(cell.world->held_by("robot_1"));
}

TEST(ExecutionTest, AMoveThatHitsAnObstacleFailsNamingIt) {
  TwoArmCell cell(4);
  // A box right where robot_1's forearm will sweep.
  const Eigen::Isometry3d target = cell.reachable("robot_1", 0.8);
  ASSERT_TRUE(cell.world->add_object("obstacle", Eigen::Vector3d(0.3, 0.3, 1.2), 5.0,
                                     placed_at(0.25, 0.25, 0.6)));
  std::vector<PlanStep> plan{core::plan_step("hit", "robot_1", move_to(target))};
  cell.sim.send(ExecutePlan{plan});
  cell.rt.run_until_idle();
  ASSERT_EQ(cell.reports->size(), 1U);
  const auto& r = cell.reports->front();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("collision of"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("with obstacle"), std::string::npos) << r.failure;
}

TEST(ExecutionTest, SameSeedSamePosesAndTrace) {
  auto run = [](std::uint64_t seed) {
    TwoArmCell cell(seed);
    std::vector<PlanStep> plan{
        core::plan_step("s1", "robot_1", move_to(cell.reachable("robot_1", 0.5)), {}),
        core::plan_step("s2", "robot_2", move_to(cell.reachable("robot_2", -0.5)), {}),
    };
    cell.sim.send(ExecutePlan{plan});
    cell.rt.run_until_idle();
    return std::tuple{cell.world->joints("robot_1"), cell.world->joints("robot_2"),
                      cell.rt.trace_digest()};
  };
  const auto a = run(7);
  const auto b = run(7);
  EXPECT_TRUE(std::get<0>(a) == std::get<0>(b));
  EXPECT_TRUE(std::get<1>(a) == std::get<1>(b));
  EXPECT_EQ(std::get<2>(a), std::get<2>(b));
}

}  // namespace
}  // namespace mrs::sim

namespace mrs::sim {
namespace {

TEST(ExecutionTest, StepsReleasedTogetherStartTogetherUnderEveryInterleaving) {
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    TwoArmCell cell(seed);
    std::vector<PlanStep> plan{
        core::plan_step("a1", "robot_1", move_to(cell.reachable("robot_1", 0.5)), {}),
        core::plan_step("b1", "robot_2", move_to(cell.reachable("robot_2", -0.5)), {}),
        core::plan_step("a2", "robot_1", move_to(cell.reachable("robot_1", 0.9)), {"a1"}),
        core::plan_step("b2", "robot_2", move_to(cell.reachable("robot_2", -0.1)), {"a1"}),
    };
    cell.sim.send(ExecutePlan{plan});
    cell.rt.run_until_idle();
    ASSERT_EQ(cell.reports->size(), 1U);
    const auto& r = cell.reports->front();
    ASSERT_TRUE(r.ok) << r.failure;
    std::map<std::string, StepOutcome> by_id;
    for (const auto& s : r.steps) by_id[s.id] = s.outcome;
    EXPECT_DOUBLE_EQ(by_id["a1"].start_s, 0.0) << "seed " << seed;
    EXPECT_DOUBLE_EQ(by_id["b1"].start_s, 0.0) << "seed " << seed;
    // Both released by a1's completion, at the step a1 completed in.
    EXPECT_DOUBLE_EQ(by_id["a2"].start_s, by_id["a1"].end_s) << "seed " << seed;
    EXPECT_DOUBLE_EQ(by_id["b2"].start_s, by_id["a1"].end_s) << "seed " << seed;
    EXPECT_LT(r.makespan_s, r.sequential_s);
  }
}

}  // namespace
}  // namespace mrs::sim

namespace mrs::sim {
namespace {

TEST(WorldSnapshotTest, AnswersTheWorldQueriesFromOneInstant) {
  TwoArmCell cell(5);
  ASSERT_TRUE(
      cell.world->add_location({"welding", "welding", placed_at(0.5, -0.3, 0.1), {0.3, 0.3, 0.2}}));
  ASSERT_TRUE(
      cell.world->add_location({"pallet", "pallet", placed_at(-0.5, 0.0, 0.1), {0.4, 0.4, 0.2}}));
  ASSERT_TRUE(cell.world->add_object("obstacle", Eigen::Vector3d(0.1, 0.1, 0.1), 1.0,
                                     placed_at(0.5, -0.3, 0.05)));
  cell.world->set_wireframe_pose("part", placed_at(0.55, -0.3, 0.05));  // the operator's intent
  const WorldSnapshot snap(*cell.world);
  EXPECT_EQ(snap.objects_at("welding"), std::vector<std::string>{"obstacle"});
  EXPECT_TRUE(snap.objects_at("pallet").empty());
  EXPECT_EQ(snap.welding_location_at(Eigen::Vector3d(0.55, -0.35, 0.1)), "welding");
  EXPECT_FALSE(snap.welding_location_at(Eigen::Vector3d(-0.5, 0, 0.1)));
  const auto wf = snap.wireframes_at("welding");
  EXPECT_NE(std::find(wf.begin(), wf.end(), "part"), wf.end());
  EXPECT_TRUE(snap.can_reach("robot_1", cell.reachable("robot_1", 0.4)));
  EXPECT_FALSE(snap.can_reach("robot_1", placed_at(5, 5, 0)));
  EXPECT_TRUE(snap.inside_workspace("robot_1", Eigen::Vector3d(0.4, 0.2, 0.3)));
  EXPECT_FALSE(snap.inside_workspace("robot_1", Eigen::Vector3d(3, 0, 0.3)));
  EXPECT_TRUE(snap.inside_any_workspace(Eigen::Vector3d(2.3, 0.2, 0.3)));  // robot_2's
  EXPECT_FALSE(snap.held_by("robot_1"));
  EXPECT_TRUE(snap.object_pose("part"));
  EXPECT_FALSE(snap.object_pose("nothing"));
}

TEST(WorldSnapshotTest, TheSimulationPublishesAsItRuns) {
  actors::DeterministicRuntime rt(1);
  auto world = std::make_shared<Workcell>(1);
  auto m = RobotModel::load(mrs::testing::test_data() + "/urdf/six_axis_arm.urdf");
  ASSERT_TRUE(m);
  auto model = std::make_shared<const RobotModel>(std::move(*m));
  ASSERT_TRUE(world->add_robot("robot_1", model, placed_at(0, 0, 0)));
  Eigen::VectorXd home(6);
  home << 0, -1.57, 0, -1.57, 0, 0;
  world->set_joints("robot_1", home);
  auto published = std::make_shared<PublishedWorld>();
  SimulationActor::Options options;
  options.publish_to = published;
  options.realtime = true;  // paced to the runtime's clock: virtual time here
  auto sim = rt.spawn<SimulationActor>({.name = "simulation"}, world, options);
  rt.run_until_idle();
  ASSERT_TRUE(published->current());
  EXPECT_EQ(published->current()->time_s(), 0.0);
  Eigen::VectorXd q = home;
  q[0] = 1.0;
  Primitive p;
  p.kind = StepKind::kMoveTo;
  p.target = model->forward(q);
  sim.send(Perform{"robot_1", p});
  rt.run_until_idle();
  const double t0 = published->current()->time_s();
  rt.advance(std::chrono::milliseconds(300));
  // Paced: about as much simulated time has passed as virtual time, not the whole move at once.
  const double t1 = published->current()->time_s();
  EXPECT_GT(t1, t0);
  EXPECT_LE(t1, 0.3 + 0.2 + 1e-9);  // at most one turn (200 steps) ahead of the clock
  rt.advance(std::chrono::seconds(10));
  EXPECT_LT(
      (published->current()->tool_pose("robot_1")->translation() - p.target.translation()).norm(),
      1e-3);
}

}  // namespace
}  // namespace mrs::sim
