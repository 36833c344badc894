// bench_e2e: the whole pipeline (issue "mrs run").
//
//   casestudy_wall_s                 wall time of one run of the shipped case study on
//                                    ThreadPoolRuntime(2), simulation as fast as possible
//                                    (median of --runs)                           target < 1 s
//   casestudy_wall_s_deterministic   the same on the deterministic runtime
//   casestudy_sim_over_wall          simulated time over wall time (threads)
//   casestudy_threads_vs_deterministic  wall time ratio, same process
//
// With --stress, generated cells instead (mrs generate: stations of 3 robots, 10 parts per robot)
// of 10, 30 and 100 robots, each with 1 and 8 operators, on ThreadPoolRuntime(2), the
// simulation as fast as possible. Per cell, prefix stress_r<robots>_o<operators>_:
//
//   tasks_per_s        deduced tasks per wall second
//   plans_per_s        plans made (planned, repairs included) per wall second
//   events_per_s       physical events through deduction per wall second
//   latency_p50_ms     wall time from the event that completed a task (the operator's release)
//   latency_p99_ms       to its plan being ready, first attempts (waiting for robots included)
//   sim_over_wall      simulated time over wall time
//   peak_rss_mb        peak resident memory during the run (VmHWM, reset before it)
//   events_unaccounted events taken - handled - rejected (must be 0)
//   tasks_unaccounted  tasks deduced - planned - needing the operator - failed (must be 0)
//
// and over all cells: events_unaccounted, tasks_unaccounted (sums of absolute values).
//
// Usage: bench_e2e [--runs N] | bench_e2e --stress [--robots 10,30,100] [--operators 1,8]

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include <spdlog/spdlog.h>
#include "bench_common.hpp"

#include "mrs/config/generate.hpp"
#include "mrs/session/session.hpp"

namespace {

using mrs::bench::peak_rss_mb;
using mrs::bench::percentile;
using mrs::bench::reset_peak_rss;
using mrs::bench::result;
using namespace mrs;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    std::size_t used = 0;
    const int v = std::stoi(item, &used);
    if (used != item.size() || v < 1) throw std::invalid_argument(item);
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument(s);
  return out;
}

int stress(const std::vector<int>& robot_counts, const std::vector<int>& operator_counts) {
  spdlog::set_level(spdlog::level::err);
  std::int64_t events_off = 0, tasks_off = 0;
  for (const int robots : robot_counts) {
    for (const int ops : operator_counts) {
      config::GenerateOptions g;
      g.robots = robots;
      g.parts = 10 * robots;
      g.operators = ops;
      g.seed = 1;
      g.config_dir = std::string(MRS_SOURCE_DIR) + "/config";
      const auto name = fmt::format("stress_r{}_o{}", robots, ops);
      auto s = config::parse_scenario(config::generate_scenario(g), name + ".yaml", MRS_SOURCE_DIR);
      if (!s) {
        fmt::print(stderr, "bench_e2e: the generated scenario does not load:\n{}",
                   s.error().to_string());
        return 1;
      }
      reset_peak_rss();
      session::RunOptions o;
      o.threads = 2;
      auto r = session::run(*s, o);
      if (!r) {
        fmt::print(stderr, "bench_e2e: {}\n", r.error().message);
        return 1;
      }
      const double rss = peak_rss_mb();
      const auto b = session::balance(*r);
      std::size_t plans = 0;
      std::vector<double> latency_ms;
      for (const auto& t : r->tasks) {
        if (t.plan.status == planner::Plan::Status::kPlanned) ++plans;
        const auto seq = t.task.event_seq;
        if (t.attempt == 1 && seq >= 1 && seq <= r->event_sent_wall_s.size()) {
          latency_ms.push_back((t.ready_wall_s - r->event_sent_wall_s[seq - 1]) * 1e3);
        }
      }
      fmt::print(
          "{}: {} robots, {} parts, {} operator(s), {} objects; {} events, {} tasks ({} planned, "
          "{} need the "
          "operator, {} failed), {:.1f} s simulated in {:.2f} s\n",
          name, robots, g.parts, ops, s->model.objects.size(), b.events_in, b.tasks_deduced,
          b.tasks_done, b.tasks_needing_operator, b.tasks_failed, r->sim_time_s, r->wall_s);
      result(name + "_tasks_per_s", static_cast<double>(b.tasks_deduced) / r->wall_s, "tasks/s");
      result(name + "_plans_per_s", static_cast<double>(plans) / r->wall_s, "plans/s");
      result(name + "_events_per_s", static_cast<double>(b.events_in) / r->wall_s, "events/s");
      result(name + "_latency_p50_ms", percentile(latency_ms, 0.50), "ms");
      result(name + "_latency_p99_ms", percentile(latency_ms, 0.99), "ms");
      result(name + "_sim_over_wall", r->sim_time_s / r->wall_s, "x");
      result(name + "_peak_rss_mb", rss, "MiB");
      result(name + "_events_unaccounted", static_cast<double>(b.events_unaccounted), "count");
      result(name + "_tasks_unaccounted", static_cast<double>(b.tasks_unaccounted), "count");
      events_off += std::abs(b.events_unaccounted);
      tasks_off += std::abs(b.tasks_unaccounted);
    }
  }
  result("events_unaccounted", static_cast<double>(events_off), "count");
  result("tasks_unaccounted", static_cast<double>(tasks_off), "count");
  return events_off == 0 && tasks_off == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_e2e: wall time of the whole case study, or (--stress) of generated cells"};
  int runs = 5;
  bool stress_mode = false;
  std::string robots = "10,30,100", operators = "1,8";
  app.add_option("--runs", runs, "Runs per runtime (the median is reported)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--stress", stress_mode,
               "Generated cells on ThreadPoolRuntime(2) instead of the case study");
  app.add_option("--robots", robots, "With --stress: the cells' robot counts, comma-separated")
      ->capture_default_str();
  app.add_option("--operators", operators, "With --stress: the operator counts, comma-separated")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (stress_mode) {
    std::vector<int> robot_counts, operator_counts;
    try {
      robot_counts = parse_list(robots);
      operator_counts = parse_list(operators);
    } catch (const std::exception&) {
      fmt::print(stderr,
                 "bench_e2e: --robots and --operators take comma-separated positive numbers\n");
      return 2;
    }
    return stress(robot_counts, operator_counts);
  }

  auto s = config::load_scenario(config::shipped_scenario(MRS_SOURCE_DIR));
  if (!s) {
    fmt::print(stderr, "{}", s.error().to_string());
    return 2;
  }
  spdlog::set_level(spdlog::level::warn);
  std::vector<double> threads, det, ratio;
  for (int i = 0; i < runs; ++i) {
    for (bool deterministic : {false, true}) {
      session::RunOptions o;
      o.deterministic = deterministic;
      auto r = session::run(*s, o);
      if (!r) {
        fmt::print(stderr, "bench_e2e: {}\n", r.error().message);
        return 1;
      }
      const bool done = r->tasks.size() == 2 &&
                        std::all_of(r->tasks.begin(), r->tasks.end(),
                                    [](const auto& t) { return t.execution && t.execution->ok; });
      if (!done) {
        fmt::print(stderr, "bench_e2e: the case study did not run to the end\n");
        return 1;
      }
      (deterministic ? det : threads).push_back(r->wall_s);
      if (!deterministic) ratio.push_back(r->sim_time_s / r->wall_s);
    }
  }
  const double t = median(threads), d = median(det);
  fmt::print("{} runs per runtime\n", runs);
  result("casestudy_wall_s_deterministic", d, "s");
  result("casestudy_sim_over_wall", median(ratio), "x");
  result("casestudy_threads_vs_deterministic", t / d, "x");
  result("casestudy_wall_s", t, "s");
  return 0;
}
