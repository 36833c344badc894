// bench_e2e: the whole pipeline (issue "mrs run").
//
//   casestudy_wall_s                 wall time of one run of the shipped case study on
//                                    ThreadPoolRuntime(2), simulation as fast as possible
//                                    (median of --runs)                           target < 1 s
//   casestudy_wall_s_deterministic   the same on the deterministic runtime
//   casestudy_sim_over_wall          simulated time over wall time (threads)
//   casestudy_threads_vs_deterministic  wall time ratio, same process
//
// Usage: bench_e2e [--runs N]

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <vector>

#include "bench_common.hpp"
#include <spdlog/spdlog.h>

#include "runner.hpp"

namespace {

using mrs::bench::result;
using namespace mrs;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_e2e: wall time of the whole case study"};
  int runs = 5;
  app.add_option("--runs", runs, "Runs per runtime (the median is reported)")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);

  auto s = config::load_scenario(config::shipped_scenario(MRS_SOURCE_DIR));
  if (!s) {
    fmt::print(stderr, "{}", s.error().to_string());
    return 2;
  }
  spdlog::set_level(spdlog::level::warn);
  std::vector<double> threads, det, ratio;
  for (int i = 0; i < runs; ++i) {
    for (bool deterministic : {false, true}) {
      app::RunOptions o;
      o.deterministic = deterministic;
      auto r = app::run(*s, o);
      if (!r) {
        fmt::print(stderr, "bench_e2e: {}\n", r.error().message);
        return 1;
      }
      const bool done = r->tasks.size() == 2 && std::all_of(r->tasks.begin(), r->tasks.end(), [](const auto& t) {
                          return t.execution && t.execution->ok;
                        });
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
