// bench_serve: `mrs serve` with watching clients (issue "the browser").
//
//   serve_wall_s_clients_<n>         wall time of the case study driven by one operator over
//                                    WebSocket, the cell as fast as it allows, with n watching
//                                    clients (0, 1, 10, 50; median of --runs)
//   serve_slowdown_50_vs_0           the ratio of the two                       goal <= 1.1 x
//   serve_state_fps_per_client_min   state frames a second each client gets while the robots
//   serve_state_fps_per_client_p50     move, paced to the wall clock, 50 clients    goal 30
//   serve_drag_to_clients_p50_ms     one operator's drag message to its wireframe update (the
//   serve_drag_to_clients_p99_ms       `event`) at each of 10 other clients         goal < 20 ms
//   serve_release_to_plan_p50_ms     the release that completes a task to its plan at each
//   serve_release_to_plan_p99_ms       watching client (the unpaced runs with clients)
//   serve_r99_wall_s_clients_0, _4   a generated cell of 99 robots (33 stations): 5 welds by one
//                                    operator one after another, unpaced, with 0 and 4 clients
//                                    that parse every
//                                    state frame as a page does (median of --runs)
//   serve_r99_slowdown_4_vs_0        the ratio of the two
//   serve_r99_release_to_plan_p50_ms, _p99_ms  each weld's release to its plan at each client
//   serve_r99_state_fps_per_client_min  state frames a second each decoding client gets while
//                                    the 5 welds run, paced to the wall clock        goal 30
//
// Usage: bench_serve [--runs N] [-v]

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "bench_common.hpp"
#include "mrs/config/generate.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/session/report.hpp"
#include "serve/served_session.hpp"
#include "serve/ws_client.hpp"

namespace {

using namespace mrs;
using bench::Clock;
using bench::result;
using nlohmann::json;
using test::ServedSession;
using test::WsClient;
using namespace std::chrono_literals;

const std::string kToken = "bench";

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

/// Watching clients; each keeps when it got the plan of each task, and its state frames' times.
struct Crowd {
  struct Watcher {
    std::mutex mu;
    std::map<std::uint64_t, Clock::time_point> plan_at;  // task -> first plan
    std::map<std::string, Clock::time_point> event_at;   // ref -> event
    std::vector<Clock::time_point> frames;
    std::size_t decoded = 0;  // the parsed frames' members, so that the parse is not idle
    std::unique_ptr<WsClient> client;
  };
  std::vector<std::unique_ptr<Watcher>> watchers;

  /// The state frames a second each client got from `from` to `to`.
  std::vector<double> frames_per_s(Clock::time_point from, Clock::time_point to) {
    std::vector<double> fps;
    for (auto& w : watchers) {
      std::lock_guard lock(w->mu);
      const auto n = std::count_if(w->frames.begin(), w->frames.end(),
                                   [&](auto t) { return t >= from && t <= to; });
      fps.push_back(static_cast<double>(n) / std::chrono::duration<double>(to - from).count());
    }
    return fps;
  }

  /// `decode`: each client parses every state frame whole, as a page does.
  Crowd(std::uint16_t port, int n, bool decode = false) {
    for (int i = 0; i < n; ++i) {
      auto w = std::make_unique<Watcher>();
      auto* raw = w.get();
      w->client = std::make_unique<WsClient>(
          port, "",
          [raw, decode](std::string_view text, Clock::time_point at) {
            const auto type = WsClient::type_of(text);
            if (type == "state" && decode) {
              const auto frame = json::parse(text);
              std::lock_guard lock(raw->mu);
              raw->decoded += frame.size();
            }
            std::lock_guard lock(raw->mu);
            if (type == "state") {
              raw->frames.push_back(at);
            } else if (type == "plan") {
              // The plan's own "task" is the last one (the plan object has "task_seq").
              const auto k = text.rfind(R"("task":)");
              if (k != std::string_view::npos)
                raw->plan_at.emplace(std::strtoull(text.data() + k + 7, nullptr, 10), at);
            } else if (type == "event") {
              const auto k = text.rfind(R"("ref":")");
              if (k != std::string_view::npos) {
                const auto from = k + 7;
                raw->event_at.emplace(std::string(text.substr(from, text.find('"', from) - from)),
                                      at);
              }
            }
          },
          /*background=*/true);
      w->client->wait_type("connected", 10s);
      watchers.push_back(std::move(w));
    }
  }
};

/// Waits until the task of `action` is done; throws with what happened instead when it ends
/// otherwise (or an event of the operator's is rejected).
bool wait_task(WsClient& c, const std::string& action) {
  auto m = c.wait_for(
      [&](const json& j) {
        const auto type = j.value("type", "");
        if (type == "event_rejected" || type == "error") return true;
        if (type != "task" || j["action"] != action) return false;
        const auto state = j["state"].get<std::string>();
        return state == "done" || state == "awaiting_operator" || state == "failed" ||
               state == "cancelled";
      },
      30s);
  if (!m) return false;
  if ((*m)["type"] != "task" || (*m)["state"] != "done")
    throw std::runtime_error(action + ": " + m->dump());
  return true;
}

struct Run {
  double wall_s = 0;
  std::vector<Clock::time_point> releases;  // the releases that complete tasks 1 and 2
};

/// The case study by one operator over WebSocket (as the server's tests drive it).
Run drive(std::uint16_t port) {
  WsClient op(port, kToken);
  Run run;
  const auto t0 = Clock::now();
  op.send(json{{"type", "hello"}, {"operator", "operator_1"}});
  op.wait_type("welcome", 60s);
  for (const auto& [part, dx] : {std::pair{"metal_part_1", 0.08}, {"metal_part_2", -0.08}}) {
    op.send(json{{"type", "select"}, {"object", part}});
    op.send(json{
        {"type", "drag"}, {"object", part}, {"to", "welding_location"}, {"offset_m", {dx, 0, 0}}});
    if (std::string(part) == "metal_part_2") run.releases.push_back(Clock::now());
    op.send(json{{"type", "release"}, {"object", part}});
  }
  if (!wait_task(op, "Weld_Metal_Part")) throw std::runtime_error("the weld was not done");
  const std::string composite = "metal_part_1+metal_part_2";
  op.send(json{{"type", "select"}, {"object", composite}});
  op.send(json{{"type", "drag"}, {"object", composite}, {"to", "pallet_top"}});
  run.releases.push_back(Clock::now());
  op.send(json{{"type", "release"}, {"object", composite}});
  if (!wait_task(op, "Move_Metal_Part")) throw std::runtime_error("the move was not done");
  run.wall_s = bench::seconds_since(t0);
  return run;
}

/// The operator message of a script event.
json message_of(const config::ScriptEvent& e) {
  static const char* const kTypes[] = {"select", "drag", "release"};
  json m{{"type", kTypes[static_cast<int>(e.kind)]}, {"object", e.object}};
  if (e.kind != core::PhysicalEvent::Kind::kDrag) return m;
  if (e.position) {
    m["position"] = {e.position->x(), e.position->y(), e.position->z()};
  } else {
    m["to"] = e.location;
    m["offset_m"] = {e.offset_m.x(), e.offset_m.y(), e.offset_m.z()};
  }
  return m;
}

/// The first `welds` welds of `cell`'s script, by one operator over WebSocket, one after another
/// (the next two parts once the last weld is done): the times of the releases that complete
/// them.
std::vector<Clock::time_point> weld(std::uint16_t port, const config::Scenario& cell, int welds) {
  WsClient op(port, kToken);
  op.send(json{{"type", "hello"}, {"operator", "operator_1"}});
  op.wait_type("welcome", 120s);
  std::vector<Clock::time_point> releases;
  int releases_of_parts = 0;
  for (const auto& e : cell.script) {
    if (static_cast<int>(releases.size()) == welds) break;
    if (e.object.find('+') != std::string::npos) continue;  // a composite to its pallet
    const bool completes =
        e.kind == core::PhysicalEvent::Kind::kRelease && ++releases_of_parts % 2 == 0;
    if (completes) releases.push_back(Clock::now());
    op.send(message_of(e));
    if (completes && !wait_task(op, "Weld_Metal_Part"))
      throw std::runtime_error("a weld was not done");
  }
  return releases;
}

/// A generated cell of 99 robots (33 stations) served to 4 clients that parse every state frame:
/// the session's slowdown against no client (5 welds one after another, unpaced, median of
/// `runs`), release ->
/// plan at each client, and each client's state frames a second while the robots move, paced.
int generated_cell(int runs) {
  config::GenerateOptions g;
  g.robots = 99;
  g.parts = 66;
  g.config_dir = std::string(MRS_SOURCE_DIR) + "/config";
  const auto path = std::filesystem::temp_directory_path() / "mrs_bench_serve_r99.yaml";
  {
    std::ofstream out(path);
    out << config::generate_scenario(g);
  }
  auto cell = config::load_scenario(path.string());
  if (!cell) {
    fmt::print(stderr, "{}", cell.error().to_string());
    return 2;
  }
  serve::ServerOptions so;
  so.token = kToken;
  constexpr int kWelds = 5, kClients = 4;
  std::map<int, std::vector<double>> walls;
  std::vector<double> release_to_plan;
  for (int r = 0; r < runs; ++r) {
    for (const int n : {0, kClients}) {
      ServedSession served(*cell, so);
      Crowd crowd(served.port(), n, /*decode=*/true);
      const auto t0 = Clock::now();
      const auto releases = weld(served.port(), *cell, kWelds);
      walls[n].push_back(bench::seconds_since(t0));
      if (!served.finish()) throw std::runtime_error("the generated cell's session failed");
      for (auto& w : crowd.watchers) {
        std::lock_guard lock(w->mu);
        for (std::size_t t = 0; t < releases.size(); ++t) {
          if (auto it = w->plan_at.find(t + 1); it != w->plan_at.end())
            release_to_plan.push_back(ms(it->second - releases[t]));
        }
      }
    }
  }
  result("serve_r99_wall_s_clients_0", percentile(walls[0], 0.5), "s");
  result("serve_r99_wall_s_clients_4", percentile(walls[kClients], 0.5), "s");
  result("serve_r99_slowdown_4_vs_0", percentile(walls[kClients], 0.5) / percentile(walls[0], 0.5),
         "x");
  result("serve_r99_release_to_plan_p50_ms", percentile(release_to_plan, 0.5), "ms");
  result("serve_r99_release_to_plan_p99_ms", percentile(release_to_plan, 0.99), "ms");
  // Paced: the frames each decoding client gets while the 5 welds run.
  session::RunOptions ro;
  ro.realtime = true;
  ServedSession served(*cell, so, ro);
  Crowd crowd(served.port(), kClients, /*decode=*/true);
  const auto from = Clock::now();
  weld(served.port(), *cell, kWelds);
  const auto to = Clock::now();
  const auto fps = crowd.frames_per_s(from, to);
  result("serve_r99_state_fps_per_client_min", *std::min_element(fps.begin(), fps.end()), "Hz");
  if (!served.finish()) throw std::runtime_error("the paced generated cell's session failed");
  return 0;
}

int main_(int runs, bool verbose) {
  spdlog::set_level(verbose ? spdlog::level::info : spdlog::level::err);
  auto scenario =
      config::load_scenario(std::string(MRS_SOURCE_DIR) + "/config/scenarios/weld_cell.yaml");
  if (!scenario) {
    fmt::print(stderr, "{}", scenario.error().to_string());
    return 2;
  }
  serve::ServerOptions so;
  so.token = kToken;

  // 1. The session's wall time with 0, 1, 10 and 50 watchers, runs interleaved so that the
  // machine's drift spreads over every count alike.
  const std::vector<int> counts = {0, 1, 10, 50};
  std::map<int, std::vector<double>> walls;
  std::vector<double> release_to_plan;
  for (int r = 0; r < runs; ++r) {
    for (const int n : counts) {
      ServedSession served(*scenario, so);
      Crowd crowd(served.port(), n);
      Run run;
      try {
        run = drive(served.port());
      } catch (const std::exception& e) {
        // What the session made of it, for the message.
        auto got = served.finish();
        if (got) fmt::print(stderr, "{}", session::summary_text(*got));
        throw;
      }
      walls[n].push_back(run.wall_s);
      if (!served.finish()) throw std::runtime_error("the session failed");
      for (auto& w : crowd.watchers) {
        std::lock_guard lock(w->mu);
        for (std::size_t t = 0; t < run.releases.size(); ++t) {
          if (auto it = w->plan_at.find(t + 1); it != w->plan_at.end())
            release_to_plan.push_back(ms(it->second - run.releases[t]));
        }
      }
    }
  }
  for (const int n : counts)
    result(fmt::format("serve_wall_s_clients_{}", n), percentile(walls[n], 0.5), "s");
  result("serve_slowdown_50_vs_0", percentile(walls[50], 0.5) / percentile(walls[0], 0.5), "x");
  result("serve_release_to_plan_p50_ms", percentile(release_to_plan, 0.5), "ms");
  result("serve_release_to_plan_p99_ms", percentile(release_to_plan, 0.99), "ms");

  // 2. State frames each of 50 clients gets while the robots move, paced to the wall clock.
  {
    session::RunOptions ro;
    ro.realtime = true;
    ServedSession served(*scenario, so, ro);
    Crowd crowd(served.port(), 50);
    WsClient op(served.port(), kToken);
    op.send(json{{"type", "hello"}, {"operator", "operator_1"}});
    op.wait_type("welcome", 60s);
    for (const auto& [part, dx] : {std::pair{"metal_part_1", 0.08}, {"metal_part_2", -0.08}}) {
      op.send(json{{"type", "select"}, {"object", part}});
      op.send(json{{"type", "drag"},
                   {"object", part},
                   {"to", "welding_location"},
                   {"offset_m", {dx, 0, 0}}});
      op.send(json{{"type", "release"}, {"object", part}});
    }
    auto executing = op.wait_for(
        [](const json& j) { return j.value("type", "") == "task" && j["state"] == "executing"; },
        60s);
    const auto from = Clock::now();
    if (!executing || !wait_task(op, "Weld_Metal_Part")) throw std::runtime_error("no weld");
    const auto to = Clock::now();
    const auto fps = crowd.frames_per_s(from, to);
    result("serve_state_fps_per_client_min", *std::min_element(fps.begin(), fps.end()), "Hz");
    result("serve_state_fps_per_client_p50", percentile(fps, 0.5), "Hz");
    if (!served.finish()) throw std::runtime_error("the paced session failed");
  }

  // 3. One operator drags a wireframe about (60 drags a second, as a mouse does); 10 others
  // see each drag as an `event`.
  {
    ServedSession served(*scenario, so);
    Crowd crowd(served.port(), 10);
    WsClient op(served.port(), kToken);
    op.send(json{{"type", "hello"}, {"operator", "operator_1"}});
    op.wait_type("welcome", 60s);
    op.send(json{{"type", "select"}, {"object", "obstacle"}});
    std::map<std::string, Clock::time_point> sent;
    constexpr int kDrags = 300;
    for (int i = 0; i < kDrags; ++i) {
      const auto ref = fmt::format("d{}", i);
      sent[ref] = Clock::now();
      op.send(json{{"type", "drag"},
                   {"object", "obstacle"},
                   {"position", {1.5 + 0.001 * (i % 100), -0.5, 0.06}},
                   {"ref", ref}});
      std::this_thread::sleep_for(16ms);
    }
    op.send(json{{"type", "drag"}, {"object", "obstacle"}, {"position", {1.5, -0.5, 0.06}}});
    op.send(json{{"type", "release"}, {"object", "obstacle"}, {"ref", "last"}});
    op.wait_for([](const json& j) { return j.value("ref", "") == "last"; }, 60s);
    std::vector<double> latency;
    std::size_t missing = 0;
    for (auto& w : crowd.watchers) {
      std::lock_guard lock(w->mu);
      for (const auto& [ref, at] : sent) {
        auto it = w->event_at.find(ref);
        if (it == w->event_at.end()) {
          ++missing;
          continue;
        }
        latency.push_back(ms(it->second - at));
      }
    }
    result("serve_drag_to_clients_p50_ms", percentile(latency, 0.5), "ms");
    result("serve_drag_to_clients_p99_ms", percentile(latency, 0.99), "ms");
    result("serve_drag_updates_missing", static_cast<double>(missing), "count");
    if (!served.finish()) throw std::runtime_error("the drag session failed");
  }
  return generated_cell(runs);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_serve: mrs serve with watching clients"};
  int runs = 5;
  app.add_option("--runs", runs, "Runs of the case study per client count")
      ->check(CLI::Range(1, 100));
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "The sessions' log");
  CLI11_PARSE(app, argc, argv);
  try {
    return main_(runs, verbose);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_serve: {}\n", e.what());
    return 1;
  }
}
