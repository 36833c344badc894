#pragma once

// One fixed scene, run to the end on the deterministic runtime: two robots carry parts until
// their welding spots meet (the simulation's weld checks they are within 1 cm), one welds them,
// the composite falls into place. Its result, printed exactly (hex floats), must be
// the same in one process and in two.

#include <fmt/format.h>

#include <string>

#include "mrs/actors/deterministic_runtime.hpp"
#include "mrs/sim/execution.hpp"
#include "support/collector.hpp"

namespace mrs::sim::testing {

inline std::string run_determinism_scene(const std::string& test_data, std::uint64_t seed) {
  auto at = [](double x, double y, double z) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.translation() = Eigen::Vector3d(x, y, z);
    return p;
  };
  actors::DeterministicRuntime rt(seed);
  auto world = std::make_shared<Workcell>(seed);
  auto m = RobotModel::load(test_data + "/urdf/six_axis_arm.urdf");
  if (!m) return "cannot load the robot: " + m.error().to_string();
  auto model = std::make_shared<const RobotModel>(std::move(*m));
  (void)world->add_robot("robot_1", model, at(0, 0, 0));
  // Facing each other, 0.48 m apart: turned by -90 degrees at the base joint, each brings its
  // box 0.19 m out along the line between them, and the boxes' faces meet half way.
  Eigen::Isometry3d facing = at(0.48, 0, 0);
  facing.rotate(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
  (void)world->add_robot("robot_2", model, facing);
  Eigen::VectorXd home(6);
  home << 0, -1.57, 0, -1.57, 0, 0;
  world->set_joints("robot_1", home);
  world->set_joints("robot_2", home);
  // Each box hangs 2.5 cm below its robot's gripper, to be grasped there.
  const auto at_tool = [&](const char* robot) {
    return at(0, 0, 0) * Eigen::Translation3d(world->tool_pose(robot).translation() -
                                              Eigen::Vector3d(0, 0, 0.075));
  };
  // Welding spots in the middle of the faces that will meet (each box turns with its robot's
  // base joint, by -90 degrees: a's +y face and b's -y face end up facing each other).
  const auto part = [](double mass_kg, double spot_y) {
    Workcell::ObjectSpec spec;
    spec.kind = "metal_part";
    spec.size_m = Eigen::Vector3d(0.1, 0.1, 0.1);
    spec.mass_kg = mass_kg;
    spec.welding_spots = {Eigen::Vector3d(0, spot_y, 0)};
    return spec;
  };
  (void)world->add_object("a", part(1.0, 0.05), at_tool("robot_1"));
  (void)world->add_object("b", part(1.5, -0.05), at_tool("robot_2"));
  auto sink = mrs::testing::collect<ExecutionReport>(rt, "sink");
  SimulationActor::Options options;
  options.reports = sink.address;
  auto sim = rt.spawn<SimulationActor>({.name = "simulation"}, world, options);
  auto move = [&](const std::string& robot) {
    Eigen::VectorXd q = home;
    q[0] = -M_PI / 2;
    Primitive p;
    p.kind = StepKind::kMoveTo;
    p.target = world->base(robot) * model->forward(q);
    return p;
  };
  using core::ObjectId;
  using core::plan_step;
  Primitive grasp_a{StepKind::kGrasp, ObjectId{"a"}};
  Primitive grasp_b{StepKind::kGrasp, ObjectId{"b"}};
  Primitive weld{StepKind::kWeld, ObjectId{"a"},  Eigen::Isometry3d::Identity(),
                 ObjectId{"b"},   ObjectId{"ab"}, 0.5};
  Primitive release{StepKind::kRelease};
  std::vector<PlanStep> plan{
      plan_step("g1", "robot_1", grasp_a),
      plan_step("g2", "robot_2", grasp_b),
      plan_step("m1", "robot_1", move("robot_1"), {"g1"}),
      plan_step("m2", "robot_2", move("robot_2"), {"g2"}),
      plan_step("w", "robot_1", weld, {"m1", "m2"}),
      plan_step("r1", "robot_1", release, {"w"}),
      plan_step("r2", "robot_2", release, {"w"}),
  };
  sim.send(ExecutePlan{plan});
  rt.run_until_idle();
  // Let the released composite settle (no primitive runs, so step the world directly).
  for (int i = 0; i < 500; ++i) world->step(0.001);
  const auto& reports = sink.inbox->of<ExecutionReport>();
  const ExecutionReport last = reports.empty() ? ExecutionReport{} : reports.back();
  const ExecutionReport* report = &last;
  std::string out = fmt::format("ok={} failure='{}' makespan={:a}\n", report->ok, report->failure,
                                report->makespan_s);
  for (const auto& id : world->objects()) {
    const auto m4 = world->solid_pose(id).matrix();
    out += id;
    for (int i = 0; i < 12; ++i) out += fmt::format(" {:a}", m4(i % 3, i / 3));
    out += '\n';
  }
  for (const auto& r : world->robots()) {
    out += r;
    for (Eigen::Index i = 0; i < world->joints(r).size(); ++i)
      out += fmt::format(" {:a}", world->joints(r)[i]);
    out += '\n';
  }
  return out + fmt::format("trace_digest={:016x}\n", rt.trace_digest());
}

}  // namespace mrs::sim::testing
