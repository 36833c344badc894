// bench_planner: the Task Planning Component's speed (issue: planning).
//
//   casestudy_first_plan_ms       the case-study weld plan with an empty IK cache
//   casestudy_plans_per_s         the same plan again and again (IK cache warm), with up to 3
//                                 alternatives ranked by cost (the default)            target >=
//                                 1000
//   casestudy_plans_per_s_no_alternatives   the first valid plan only
//   scale_r<N>_plans_per_s        a weld task in a generated cell of N robots and 10 N parts
//   scale_r<N>_first_plan_ms      the same with an empty IK cache
//   scale_r<N>_plans_per_s_no_alternatives  the first valid plan only
//
//   generated_welds_needing_operator   every weld the scripts of generated cells (10, 30 and 100
//                                 robots, seeds 1 to 5) ask for, planned on the cell as the
//                                 operator's drags leave it: how many need the operator (goal 0);
//                                 generated_welds_proved_impossible of them, the search tried
//                                 every choice
//   weld_plan_r<N>_p50_ms, _p99_ms  one plan of each of those welds (IK cache warm)
//   generated_welds_not_proven    of those needing the operator, how many have no proof (a
//                                 search cut by its budget, or a reach check the numerical
//                                 inverse kinematics could not settle); each is listed
//   ik_closed_form_per_s          inverse kinematics of the shipped gripper arm, closed form, on
//                                 poses made by forward kinematics of random joint values
//   ik_numerical_per_s            the same poses with the numerical solver (the fallback)
//   ik_cache_cold_per_s           the same poses through the planner's cache, each asked once
//
// Usage: bench_planner [--seconds S] [--cells N...] [--weld-cells N...] [--seeds K]
//                      [--case-study-only]

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <random>

#include "bench_common.hpp"
#include "mrs/config/generate.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/planner/solver.hpp"
#include "mrs/sim/kinematics_cache.hpp"
#include "mrs/sim/robot_model.hpp"

namespace {

using mrs::bench::Clock;
using mrs::bench::result;
using mrs::bench::seconds_since;
using namespace mrs;

struct Measured {
  double first_ms;
  double per_s;
  planner::Plan plan;
};

Measured measure(const config::Scenario& s, const planner::TaskView& task, double until_s,
                 int alternatives, double seconds, bool backtrack = true) {
  auto kin = config::make_kinematics(s);
  planner::SolverOptions options;
  options.alternatives = alternatives;
  options.backtrack = backtrack;
  planner::Solver solver(*s.patterns, *kin, options);
  const planner::Projection world(config::model_after_drags(s, until_s));
  auto t0 = Clock::now();
  Measured m{0, 0, solver.plan(task, world)};
  m.first_ms = seconds_since(t0) * 1e3;
  int n = 0;
  t0 = Clock::now();
  do {
    auto p = solver.plan(task, world);
    if (p.status != m.plan.status) {
      fmt::print(stderr, "bench_planner: the plan changed between runs\n");
      std::exit(1);
    }
    ++n;
  } while (seconds_since(t0) < seconds);
  m.per_s = n / seconds_since(t0);
  return m;
}

std::string write_cell(int robots, std::uint64_t seed) {
  config::GenerateOptions g;
  g.robots = robots;
  g.parts = 10 * robots;
  g.seed = seed;
  g.config_dir = std::string(MRS_SOURCE_DIR) + "/config";
  const auto dir = std::filesystem::temp_directory_path() / "mrs_bench_planner";
  std::filesystem::create_directories(dir);
  const auto path = dir / fmt::format("cell_r{}_s{}.yaml", robots, seed);
  std::FILE* f = std::fopen(path.c_str(), "w");
  const auto text = config::generate_scenario(g);
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
  return path.string();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

config::Scenario load(const std::string& path);

/// Every weld of the script of each generated cell, planned where the operator's drags leave
/// the cell: how many need the operator, and how long one plan takes.
int generated_welds(const std::vector<int>& cells, int seeds) {
  int needing = 0, impossible = 0, welds = 0;
  for (int robots : cells) {
    std::vector<double> ms;
    for (int seed = 1; seed <= seeds; ++seed) {
      const auto s = load(write_cell(robots, static_cast<std::uint64_t>(seed)));
      auto kin = config::make_kinematics(s);
      const planner::Solver solver(*s.patterns, *kin);
      for (const auto& pair : config::dragged_pairs(s)) {
        const planner::TaskView task{"Weld_Metal_Part", {pair.a, pair.b}};
        const planner::Projection world(config::model_after_drags(s, pair.time_s));
        (void)solver.plan(task, world);  // the IK cache warms
        const auto t0 = Clock::now();
        const auto plan = solver.plan(task, world);
        ms.push_back(seconds_since(t0) * 1e3);
        ++welds;
        if (plan.status == planner::Plan::Status::kPlanned) continue;
        ++needing;
        if (plan.search.proof()) ++impossible;
        fmt::print("r{} seed {}: weld of {} needs the operator ({}): {}\n", robots, seed,
                   fmt::join(task.objects, " and "),
                   plan.search.proof()     ? "proved: every choice tried, every rejection a fact"
                   : plan.search.exhausted ? "not proven: unproven reach checks"
                                           : plan.search.stopped_by,
                   plan.user_request ? plan.user_request->message : plan.failure);
      }
    }
    result(fmt::format("weld_plan_r{}_p50_ms", robots), percentile(ms, 0.5), "ms");
    result(fmt::format("weld_plan_r{}_p99_ms", robots), percentile(ms, 0.99), "ms");
  }
  fmt::print("{} welds in the generated cells\n", welds);
  result("generated_welds_needing_operator", needing, "count");
  result("generated_welds_proved_impossible", impossible, "count");
  result("generated_welds_not_proven", needing - impossible, "count");
  return needing;
}

/// Inverse kinematics per second of one arm, on poses made by forward kinematics of random
/// joint values over the whole ranges: the closed form, the numerical solver, and the planner's
/// cache asked each pose once (cold).
void inverse_kinematics(const config::Scenario& s, double seconds) {
  const auto& model = s.robot_models.begin()->second;
  std::mt19937_64 rng(99);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 20000; ++i) poses.push_back(model->forward(model->random_configuration(rng)));
  const Eigen::VectorXd home = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model->dof()));
  for (const bool closed : {true, false}) {
    sim::RobotModel::IkOptions o;
    o.closed_form = closed;
    o.restarts = sim::KinematicsCache::kNumericalRestarts;
    std::size_t n = 0, found = 0;
    const auto t0 = Clock::now();
    do {
      found += model->solve(poses[n % poses.size()], home, rng, o).q ? 1 : 0;
      ++n;
    } while (seconds_since(t0) < seconds && n < poses.size());
    const double per_s = static_cast<double>(n) / seconds_since(t0);
    fmt::print("{}: {} of {} found\n", closed ? "closed form" : "numerical", found, n);
    result(closed ? "ik_closed_form_per_s" : "ik_numerical_per_s", per_s, "1/s");
  }
  auto kin = config::make_kinematics(s);
  const std::string robot = s.robot_models.begin()->first;
  const Eigen::Isometry3d base = [&] {
    for (const auto& r : s.model.robots)
      if (r.id == robot) return r.base;
    return Eigen::Isometry3d(Eigen::Isometry3d::Identity());
  }();
  std::size_t n = 0;
  const auto t0 = Clock::now();
  do {
    (void)kin->reach(robot, base * poses[n]);
    ++n;
  } while (seconds_since(t0) < seconds && n < poses.size());
  result("ik_cache_cold_per_s", static_cast<double>(n) / seconds_since(t0), "1/s");
}

config::Scenario load(const std::string& path) {
  auto s = config::load_scenario(path);
  if (!s) {
    fmt::print(stderr, "{}", s.error().to_string());
    std::exit(2);
  }
  return std::move(*s);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_planner: plans per second for the case study and for generated cells"};
  double seconds = 1.0;
  app.add_option("--seconds", seconds, "how long to repeat each plan")->check(CLI::PositiveNumber);
  std::vector<int> cells = {3, 10, 30, 100};
  app.add_option("--cells", cells, "robots in each generated cell (10 parts per robot)");
  std::vector<int> weld_cells = {10, 30, 100};
  app.add_option("--weld-cells", weld_cells,
                 "robots in the generated cells whose every weld is planned");
  int seeds = 5;
  app.add_option("--seeds", seeds, "seeds of those cells (1 to K)")->check(CLI::PositiveNumber);
  bool case_study_only = false;
  app.add_flag("--case-study-only", case_study_only,
               "measure the case study alone (no generated cells), for profiling");
  CLI11_PARSE(app, argc, argv);
  if (case_study_only) {
    cells.clear();
    weld_cells.clear();
  }

  const auto cs = load(config::shipped_scenario(MRS_SOURCE_DIR));
  const planner::TaskView weld{"Weld_Metal_Part", {"metal_part_1", "metal_part_2"}};
  const auto with = measure(cs, weld, 4.0, 3, seconds);
  if (with.plan.status != planner::Plan::Status::kPlanned) {
    fmt::print(stderr, "bench_planner: the case study did not plan\n");
    return 1;
  }
  const auto without = measure(cs, weld, 4.0, 0, seconds);
  fmt::print(
      "case study: {} steps, {} alternatives, {} pattern invocations per plan (with "
      "alternatives)\n",
      with.plan.steps.size(), with.plan.alternatives.size(), with.plan.invocations);
  result("casestudy_first_plan_ms", with.first_ms, "ms");
  result("casestudy_plans_per_s_no_alternatives", without.per_s, "1/s");
  const auto thesis = measure(cs, weld, 4.0, 0, seconds, false);
  result("casestudy_plans_per_s_first_answer", thesis.per_s, "1/s");

  for (int robots : cells) {
    const auto s = load(write_cell(robots, 1));
    // The first assembly: the first two drags of the script.
    std::vector<std::string> parts;
    double until = 0;
    for (const auto& e : s.script) {
      if (e.kind == core::PhysicalEvent::Kind::kDrag && parts.size() < 2) {
        parts.push_back(e.object);
        until = e.time_s;
      }
    }
    const planner::TaskView task{"Weld_Metal_Part", parts};
    const auto m = measure(s, task, until, 3, seconds);
    if (m.plan.status != planner::Plan::Status::kPlanned) {
      fmt::print(stderr, "bench_planner: the weld in the {}-robot cell did not plan: {}\n", robots,
                 m.plan.user_request ? m.plan.user_request->message : m.plan.failure);
      return 1;
    }
    fmt::print(
        "cell r{}: {} objects, plan {} with {} steps, {} invocations, {} search nodes, {} plans "
        "found\n",
        robots, s.model.objects.size(), planner::to_string(m.plan.status), m.plan.steps.size(),
        m.plan.invocations, m.plan.search.nodes, m.plan.search.plans);
    result(fmt::format("scale_r{}_first_plan_ms", robots), m.first_ms, "ms");
    result(fmt::format("scale_r{}_plans_per_s", robots), m.per_s, "1/s");
    const auto first = measure(s, task, until, 0, seconds);
    result(fmt::format("scale_r{}_plans_per_s_no_alternatives", robots), first.per_s, "1/s");
  }
  result("casestudy_plans_per_s", with.per_s, "1/s");
  inverse_kinematics(cs, seconds);
  if (!weld_cells.empty()) generated_welds(weld_cells, seeds);
  return 0;
}
