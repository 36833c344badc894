// bench_sim: kinematics and simulation speed.
//
//   ik_solves_per_s_<model>   RobotModel::inverse on random reachable targets (random seeds)
//   fk_per_s_<model>          RobotModel::forward
//   world_steps_per_s         Workcell::step of the 3-robot cell (1 ms step), robots moving
//   sim_realtime_factor       simulated time over wall time for that cell, through the
//                             SimulationActor executing moves on ThreadPoolRuntime(1)
//   bare_ode_steps_per_s      a bare ODE loop stepping the same bodies (same run)
//   sim_overhead_vs_bare_ode  MRS time per step over bare ODE time per step (target <= 1.3)

#include <fmt/format.h>
#include <ode/ode.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <future>

#include "bench_common.hpp"
#include "mrs/actors/thread_pool_runtime.hpp"
#include "mrs/sim/execution.hpp"

namespace {

using mrs::bench::Clock;
using mrs::bench::result;
using mrs::bench::seconds_since;
using namespace mrs;

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

void kinematics(const std::string& path, int solves) {
  auto m = sim::RobotModel::load(path);
  if (!m) {
    fmt::print(stderr, "{}", m.error().to_string());
    std::exit(2);
  }
  const std::string name = std::filesystem::path(path).stem().string();
  std::mt19937_64 rng(1);
  std::vector<Eigen::Isometry3d> targets;
  std::vector<Eigen::VectorXd> seeds;
  for (int i = 0; i < solves; ++i) {
    targets.push_back(m->forward(m->random_configuration(rng)));
    seeds.push_back(m->random_configuration(rng));
  }
  int solved = 0;
  auto t0 = Clock::now();
  for (int i = 0; i < solves; ++i) solved += m->inverse(targets[i], seeds[i], rng) ? 1 : 0;
  const double ik_s = seconds_since(t0);
  result("ik_solves_per_s_" + name, solves / ik_s, "1/s");
  result("ik_success_rate_" + name, static_cast<double>(solved) / solves, "fraction");
  const int fks = 200'000;
  double sink = 0;
  t0 = Clock::now();
  for (int i = 0; i < fks; ++i)
    sink += m->forward(seeds[static_cast<std::size_t>(i % solves)]).translation().x();
  result("fk_per_s_" + name, fks / seconds_since(t0), "1/s");
  if (sink == 12345.678) std::puts("");  // keep the loop
}

// The 3-robot cell: the shipped arms, four parts on the floor.
struct CellSetup {
  std::vector<std::pair<std::string, std::shared_ptr<const sim::RobotModel>>> robots;
  std::vector<Eigen::Isometry3d> bases{at(0, 0, 0), at(1.5, 0, 0), at(0.75, 1.2, 0)};
  std::vector<Eigen::Isometry3d> parts{at(0.6, 0.3, 0.05), at(0.9, -0.3, 0.05), at(0.75, 0.6, 0.05),
                                       at(1.2, 0.5, 0.05)};
};

CellSetup cell_setup(const std::string& source_dir) {
  CellSetup c;
  for (const char* f : {"mrs_arm_gripper_s", "mrs_arm_gripper_m", "mrs_arm_welder"}) {
    auto m = sim::RobotModel::load(source_dir + "/config/robots/" + f + ".urdf");
    if (!m) std::exit(2);
    c.robots.emplace_back(f, std::make_shared<const sim::RobotModel>(std::move(*m)));
  }
  return c;
}

std::shared_ptr<sim::Workcell> make_cell(const CellSetup& c) {
  auto w = std::make_shared<sim::Workcell>(1);
  for (std::size_t i = 0; i < c.robots.size(); ++i) {
    (void)w->add_robot("robot_" + std::to_string(i + 1), c.robots[i].second, c.bases[i]);
  }
  for (std::size_t i = 0; i < c.parts.size(); ++i) {
    (void)w->add_object("part_" + std::to_string(i + 1), Eigen::Vector3d(0.1, 0.1, 0.1), 1.0,
                        c.parts[i]);
  }
  return w;
}

// Two reachable joint configurations per robot to move between.
std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> waypoints(const CellSetup& c) {
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> out;
  for (std::size_t i = 0; i < c.robots.size(); ++i) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(6);
    Eigen::VectorXd b(6);
    a << 0.3, 0.4, -0.6, 0.0, 0.8, 0.0;
    b << -0.6, 0.7, -1.0, 0.5, 0.4, 1.0;
    out.emplace_back(a, b);
  }
  return out;
}

// The robots' joint values at step s: each shuttles between its two waypoints.
std::vector<Eigen::VectorXd> joints_at(const CellSetup& c, const std::vector<sim::Motion>& there,
                                       const std::vector<sim::Motion>& back, int s) {
  std::vector<Eigen::VectorXd> out;
  const double t = s * 0.001;
  for (std::size_t i = 0; i < c.robots.size(); ++i) {
    const double period = there[i].duration_s() * 2;
    const double phase = std::fmod(t, period);
    out.push_back(phase < there[i].duration_s() ? there[i].at(phase)
                                                : back[i].at(phase - there[i].duration_s()));
  }
  return out;
}

double workcell_steps_per_s(const CellSetup& c, int steps) {
  auto w = make_cell(c);
  const auto wp = waypoints(c);
  std::vector<sim::Motion> there, back;
  for (std::size_t i = 0; i < c.robots.size(); ++i) {
    there.emplace_back(wp[i].first, wp[i].second, *c.robots[i].second);
    back.emplace_back(wp[i].second, wp[i].first, *c.robots[i].second);
  }
  std::vector<std::string> names;
  for (std::size_t i = 0; i < c.robots.size(); ++i)
    names.push_back("robot_" + std::to_string(i + 1));
  const auto t0 = Clock::now();
  for (int s = 0; s < steps; ++s) {
    const auto q = joints_at(c, there, back, s);
    for (std::size_t i = 0; i < c.robots.size(); ++i) w->set_joints(names[i], q[i]);
    w->step(0.001);
  }
  return steps / seconds_since(t0);
}

void bare_near(void* data, dGeomID a, dGeomID b) {
  auto* ctx = static_cast<std::pair<dWorldID, dJointGroupID>*>(data);
  dBodyID ba = dGeomGetBody(a);
  dBodyID bb = dGeomGetBody(b);
  if (ba == bb) return;
  const bool a_static = !ba || dBodyIsKinematic(ba);
  const bool b_static = !bb || dBodyIsKinematic(bb);
  if (a_static && b_static) return;
  dContact contact[8];
  const int n = dCollide(a, b, 8, &contact[0].geom, sizeof(dContact));
  for (int i = 0; i < n; ++i) {
    contact[i].surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
    contact[i].surface.mu = 0.9;
    contact[i].surface.soft_erp = 0.2;
    contact[i].surface.soft_cfm = 1e-6;
    dJointAttach(dJointCreateContact(ctx->first, ctx->second, &contact[i]), ba, bb);
  }
}

// The same bodies in plain ODE: four boxes on a plane and the arms' capsules as kinematic
// bodies, moved to poses computed before the timed loop; the same contact settings; no MRS.
double bare_ode_steps_per_s(const CellSetup& c, int steps) {
  const auto wp = waypoints(c);
  std::vector<sim::Motion> there, back;
  for (std::size_t i = 0; i < c.robots.size(); ++i) {
    there.emplace_back(wp[i].first, wp[i].second, *c.robots[i].second);
    back.emplace_back(wp[i].second, wp[i].first, *c.robots[i].second);
  }
  // Capsule poses per step: midpoint and direction between consecutive segment origins.
  struct Capsule {
    Eigen::Vector3d mid;
    Eigen::Quaterniond rot;
  };
  std::vector<std::vector<Capsule>> poses(static_cast<std::size_t>(steps));
  std::size_t capsules = 0;
  for (int s = 0; s < steps; ++s) {
    const auto q = joints_at(c, there, back, s);
    for (std::size_t i = 0; i < c.robots.size(); ++i) {
      const auto frames = c.robots[i].second->segment_frames(q[i]);
      Eigen::Vector3d prev = c.bases[i].translation();
      for (const auto& f : frames) {
        const Eigen::Vector3d p = (c.bases[i] * f).translation();
        if ((p - prev).norm() >= 0.02) {
          poses[static_cast<std::size_t>(s)].push_back(
              {(p + prev) / 2, Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(),
                                                                  (p - prev).normalized())});
        }
        prev = p;
      }
    }
    capsules = poses[static_cast<std::size_t>(s)].size();
  }
  dInitODE2(0);
  dWorldID world = dWorldCreate();
  dWorldSetGravity(world, 0, 0, -9.81);
  dWorldSetERP(world, 0.2);
  dWorldSetCFM(world, 1e-7);
  dSpaceID space = dSimpleSpaceCreate(nullptr);
  dJointGroupID contacts = dJointGroupCreate(0);
  dCreatePlane(space, 0, 0, 1, 0);
  for (const auto& p : c.parts) {
    dBodyID b = dBodyCreate(world);
    dMass m;
    dMassSetBoxTotal(&m, 1.0, 0.1, 0.1, 0.1);
    dBodySetMass(b, &m);
    dGeomSetBody(dCreateBox(space, 0.1, 0.1, 0.1), b);
    dBodySetPosition(b, p.translation().x(), p.translation().y(), p.translation().z());
  }
  std::vector<dBodyID> arm;
  for (std::size_t k = 0; k < capsules; ++k) {
    dBodyID b = dBodyCreate(world);
    dBodySetKinematic(b);
    dGeomSetBody(dCreateCapsule(space, 0.05, 0.2), b);
    arm.push_back(b);
  }
  std::pair<dWorldID, dJointGroupID> ctx{world, contacts};
  const auto t0 = Clock::now();
  for (int s = 0; s < steps; ++s) {
    const auto& ps = poses[static_cast<std::size_t>(s)];
    for (std::size_t k = 0; k < arm.size(); ++k) {
      const dQuaternion dq = {ps[k].rot.w(), ps[k].rot.x(), ps[k].rot.y(), ps[k].rot.z()};
      dBodySetPosition(arm[k], ps[k].mid.x(), ps[k].mid.y(), ps[k].mid.z());
      dBodySetQuaternion(arm[k], dq);
    }
    dSpaceCollide(space, &ctx, &bare_near);
    dWorldStep(world, 0.001);
    dJointGroupEmpty(contacts);
  }
  const double rate = steps / seconds_since(t0);
  dJointGroupDestroy(contacts);
  dSpaceDestroy(space);
  dWorldDestroy(world);
  return rate;
}

using ReportProtocol = std::variant<sim::ExecutionReport>;
class Done : public actors::Actor<ReportProtocol> {
 public:
  explicit Done(std::promise<sim::ExecutionReport>* p) : p_(p) {}
  void on(sim::ExecutionReport r) { p_->set_value(std::move(r)); }

 private:
  std::promise<sim::ExecutionReport>* p_;
};

// Simulated over wall time: the three robots shuttle between their waypoints, a plan executed by
// the simulation's actor.
double realtime_factor(const CellSetup& c, int round_trips) {
  auto w = make_cell(c);
  actors::ThreadPoolRuntime rt(1);
  std::promise<sim::ExecutionReport> done;
  auto fut = done.get_future();
  sim::SimulationActor::Options options;
  options.reports = rt.spawn<Done>({}, &done);
  auto simulation = rt.spawn<sim::SimulationActor>({.name = "simulation"}, w, options);
  const auto wp = waypoints(c);
  std::vector<sim::PlanStep> plan;
  for (std::size_t i = 0; i < c.robots.size(); ++i) {
    const std::string id = "robot_" + std::to_string(i + 1);
    std::string prev;
    for (int k = 0; k < 2 * round_trips; ++k) {
      sim::Primitive p;
      p.kind = core::StepKind::kMoveTo;
      p.target = c.bases[i] * c.robots[i].second->forward(k % 2 == 0 ? wp[i].second : wp[i].first);
      const std::string step = fmt::format("{}_{}", id, k);
      plan.push_back(core::plan_step(
          step, id, p, prev.empty() ? std::vector<std::string>{} : std::vector{prev}));
      prev = step;
    }
  }
  const auto t0 = Clock::now();
  simulation.send(sim::ExecutePlan{plan});
  const auto report = fut.get();
  const double wall = seconds_since(t0);
  rt.shutdown();
  if (!report.ok) {
    fmt::print(stderr, "bench_sim: the plan failed: {}\n", report.failure);
    std::exit(1);
  }
  return report.makespan_s / wall;
}

}  // namespace

int main(int argc, char** argv) {
  std::string source_dir = MRS_SOURCE_DIR;
  std::string data_dir = MRS_SHARED_DATA;
  int solves = 1000;
  int steps = 20000;
  CLI::App app{"Kinematics and simulation speed"};
  app.add_option("--ik-solves", solves, "IK solves per model");
  app.add_option("--steps", steps, "World steps for the step-rate measurements");
  app.add_option("--data", data_dir, "The shared data folder (with urdf/)");
  CLI11_PARSE(app, argc, argv);

  std::vector<std::string> models;
  for (const auto& entry : std::filesystem::directory_iterator(data_dir + "/urdf")) {
    if (entry.path().extension() == ".urdf") models.push_back(entry.path().string());
  }
  std::sort(models.begin(), models.end());
  for (const auto& m : models) kinematics(m, solves);
  for (const char* f : {"mrs_arm_gripper_s", "mrs_arm_gripper_m", "mrs_arm_welder"}) {
    kinematics(source_dir + "/config/robots/" + f + ".urdf", solves);
  }
  const auto cell = cell_setup(source_dir);
  const double mrs_rate = workcell_steps_per_s(cell, steps);
  const double bare_rate = bare_ode_steps_per_s(cell, steps);
  result("world_steps_per_s", mrs_rate, "1/s");
  result("bare_ode_steps_per_s", bare_rate, "1/s");
  result("sim_overhead_vs_bare_ode", bare_rate / mrs_rate, "x");
  result("sim_realtime_factor", realtime_factor(cell, 5), "x");
  return 0;
}
