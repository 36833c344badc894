// The server of `mrs serve` with WebSocket clients on loopback: the watch-only and the token
// paths, hostile frames, many clients coming and going while the case study runs.

#include "mrs/serve/server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <map>
#include <set>
#include <thread>
#include <vector>

#include "mrs/config/scenario.hpp"
#include "mrs/planner/library.hpp"
#include "mrs/planner/plan_json.hpp"
#include "mrs/session/report.hpp"
#include "serve/served_session.hpp"
#include "serve/ws_client.hpp"
#include "support/case_study.hpp"

namespace mrs {
namespace {

using nlohmann::json;
using test::ServedSession;
using test::WsClient;
using namespace std::chrono_literals;

constexpr auto kWait = 60s;  // a bound, never a timing assertion
const std::string kToken = "s3cret-token";

using testing::case_study;

serve::ServerOptions token_options() {
  serve::ServerOptions o;
  o.token = kToken;
  return o;
}

bool is(const json& j, const std::string& type) { return j.value("type", "") == type; }

/// Waits for the task of `action` to reach `state` (task messages), returning its number.
std::optional<std::uint64_t> wait_task(WsClient& c, const std::string& action,
                                       const std::string& state) {
  auto m = c.wait_for(
      [&](const json& j) { return is(j, "task") && j["action"] == action && j["state"] == state; },
      kWait);
  if (!m) return std::nullopt;
  return (*m)["task"].get<std::uint64_t>();
}

/// The case study's operator over the protocol: the parts to the welding location, and once the
/// weld is done, the composite to the pallet.
void drive_case_study(WsClient& op) {
  op.send(json{{"type", "hello"}, {"operator", "operator_1"}});
  ASSERT_TRUE(op.wait_type("welcome", kWait));
  for (const auto& [part, dx] : {std::pair{"metal_part_1", 0.08}, {"metal_part_2", -0.08}}) {
    op.send(json{{"type", "select"}, {"object", part}});
    op.send(json{
        {"type", "drag"}, {"object", part}, {"to", "welding_location"}, {"offset_m", {dx, 0, 0}}});
    op.send(json{{"type", "release"}, {"object", part}});
  }
  ASSERT_TRUE(wait_task(op, "Weld_Metal_Part", "done")) << "the weld was not done";
  const std::string composite = "metal_part_1+metal_part_2";
  op.send(json{{"type", "select"}, {"object", composite}});
  op.send(json{{"type", "drag"}, {"object", composite}, {"to", "pallet_top"}});
  op.send(json{{"type", "release"}, {"object", composite}});
  ASSERT_TRUE(wait_task(op, "Move_Metal_Part", "done")) << "the composite was not moved";
}

/// A GET on loopback, the whole answer as text (the server closes: no keep-alive).
std::string http_get(std::uint16_t port, const std::string& target) {
  boost::asio::io_context ioc;
  boost::asio::ip::tcp::socket socket(ioc);
  socket.connect({boost::asio::ip::make_address("127.0.0.1"), port});
  const std::string request = "GET " + target +
                              " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                              "\r\nConnection: close\r\n\r\n";
  boost::asio::write(socket, boost::asio::buffer(request));
  std::string out;
  boost::system::error_code ec;
  char buf[4096];
  for (std::size_t n; (n = socket.read_some(boost::asio::buffer(buf), ec)) > 0 || !ec;)
    out.append(buf, n);
  return out;
}

/// What an outcome is, to compare runs: each task's action, objects, final state and plan
/// tree, and where every object ended.
std::string outcome(const session::RunResult& r) {
  std::string out;
  for (const auto& t : r.deduced) {
    out += t.action + "(";
    for (const auto& o : t.objects) out += o + " ";
    out += ") " + std::string(session::to_string(r.task_states.at(t.seq))) + "\n";
  }
  for (const auto& run : r.tasks) out += planner::tree_text(run.plan.tree);
  for (const auto& o : r.objects) out += o.id + ": " + o.state + "\n";
  return out;
}

// A page shows where a dragged part would meet another from the welcome alone: each object's
// welding spots in its own frame, as the scenario gives them, and how close spots must be; and
// the inspector shows each robot's joints against their limits.
TEST(Server, TheWelcomeCarriesWeldingSpotsTheirToleranceAndJointLimits) {
  const auto s = case_study();
  ServedSession served(s, token_options());
  ASSERT_EQ(served.error(), "");
  WsClient op(served.port(), kToken);
  ASSERT_TRUE(op.connected()) << op.error();
  op.send(json{{"type", "hello"}, {"operator", "operator_1"}});
  auto welcome = op.wait_type("welcome", kWait);
  ASSERT_TRUE(welcome);
  EXPECT_DOUBLE_EQ((*welcome)["weld_contact_m"].get<double>(), planner::kWeldContactM);
  for (const auto& o : (*welcome)["objects"]) {
    const auto* spec = s.model.object(o["id"].get<std::string>());
    ASSERT_NE(spec, nullptr) << o.dump();
    ASSERT_EQ(o["welding_spots"].size(), spec->welding_spots.size()) << o.dump();
    for (std::size_t i = 0; i < spec->welding_spots.size(); ++i) {
      const auto& w = o["welding_spots"][i];
      EXPECT_EQ(w["name"], spec->welding_spots[i].name);
      EXPECT_EQ(w["process"], spec->welding_spots[i].process);
      for (int k = 0; k < 3; ++k)
        EXPECT_DOUBLE_EQ(w["xyz"][k].get<double>(), spec->welding_spots[i].position[k]);
    }
  }
  EXPECT_EQ((*welcome)["objects"][0]["welding_spots"].size(), 2U) << "metal_part_1 has two";
  // Each robot's joint limits, for the inspector, in the order of its joints.
  for (const auto& r : (*welcome)["robots"]) {
    const auto& model = s.robot_models.at(r["id"].get<std::string>());
    ASSERT_EQ(r["joint_limits"].size(), model->joints().size()) << r["id"];
    for (std::size_t i = 0; i < model->joints().size(); ++i) {
      EXPECT_DOUBLE_EQ(r["joint_limits"][i][0].get<double>(), model->joints()[i].lower);
      EXPECT_DOUBLE_EQ(r["joint_limits"][i][1].get<double>(), model->joints()[i].upper);
    }
  }
}

// A page that opens after the weld gets what was said before it: the tasks, the plan, every
// step and the execution, in the order they were sent, each with when it was sent.
TEST(Server, AConnectionThatOpensLateGetsTheHistory) {
  const auto s = case_study();
  ServedSession served(s, token_options());
  ASSERT_EQ(served.error(), "");
  WsClient op(served.port(), kToken);
  ASSERT_TRUE(op.connected()) << op.error();
  op.send(json{{"type", "hello"}, {"operator", "operator_1"}});
  ASSERT_TRUE(op.wait_type("welcome", kWait));
  for (const auto& [part, dx] : {std::pair{"metal_part_1", 0.08}, {"metal_part_2", -0.08}}) {
    op.send(json{{"type", "select"}, {"object", part}});
    op.send(json{
        {"type", "drag"}, {"object", part}, {"to", "welding_location"}, {"offset_m", {dx, 0, 0}}});
    op.send(json{{"type", "release"}, {"object", part}});
  }
  ASSERT_TRUE(wait_task(op, "Weld_Metal_Part", "done"));

  WsClient late(served.port());
  ASSERT_TRUE(late.connected()) << late.error();
  ASSERT_TRUE(late.wait_type("connected", kWait));
  auto h = late.wait_type("history", kWait);
  ASSERT_TRUE(h);
  EXPECT_EQ((*h)["kept"], 500);
  std::map<std::string, int> types;
  double last_at = 0;
  for (const auto& e : (*h)["messages"]) {
    types[e["message"]["type"].get<std::string>()] += 1;
    EXPECT_GE(e["at_unix_s"].get<double>(), last_at) << "oldest first";
    last_at = e["at_unix_s"].get<double>();
  }
  EXPECT_EQ(types["step"], 34) << "every step of the weld's plan";
  EXPECT_EQ(types["plan"], 1);
  EXPECT_EQ(types["execution"], 1);
  EXPECT_GE(types["event"], 6) << "the operator's selects, drags and releases";
  EXPECT_GE(types["task"], 3) << "waiting, planning, executing, done";
  EXPECT_EQ(types.count("welcome") + types.count("state") + types.count("connected"), 0U)
      << "only what was sent to everyone";
}

TEST(Server, WatchOnlyWithoutTheTokenActsWithIt) {
  const auto s = case_study();
  ServedSession served(s, token_options());
  ASSERT_EQ(served.error(), "");

  WsClient watcher(served.port());
  ASSERT_TRUE(watcher.connected()) << watcher.error();
  auto hi = watcher.wait_type("connected", kWait);
  ASSERT_TRUE(hi);
  EXPECT_FALSE((*hi)["can_act"].get<bool>());
  // Watching is allowed: the scene, and the state of the cell.
  watcher.send(json{{"type", "hello"}, {"operator", "watcher"}, {"ref", "w1"}});
  auto welcome = watcher.wait_type("welcome", kWait);
  ASSERT_TRUE(welcome);
  EXPECT_EQ((*welcome)["ref"], "w1");
  EXPECT_EQ((*welcome)["robots"].size(), 3U);
  EXPECT_FALSE((*welcome)["robots"][0]["segments"].empty()) << "the arm's chain, for drawing";
  // Acting is not: each act gets its error, and nothing reaches the session.
  watcher.send(json{{"type", "select"}, {"object", "metal_part_1"}, {"ref", "w2"}});
  watcher.send(json{{"type", "robot_available"}, {"robot", "robot_3"}, {"ref", "w3"}});
  for (const char* ref : {"w2", "w3"}) {
    auto e = watcher.wait_type("error", kWait);
    ASSERT_TRUE(e);
    EXPECT_EQ((*e)["ref"], ref);
    EXPECT_NE((*e)["error"].get<std::string>().find("watch but not act"), std::string::npos);
  }
  EXPECT_EQ(served.server().counters().rejected_watch_only, 2U);

  // The operator with the token drives the case study; the watcher sees it happen.
  WsClient op(served.port(), kToken);
  ASSERT_TRUE(op.connected()) << op.error();
  auto op_hi = op.wait_type("connected", kWait);
  ASSERT_TRUE(op_hi);
  EXPECT_TRUE((*op_hi)["can_act"].get<bool>());
  drive_case_study(op);
  ASSERT_FALSE(HasFailure());
  EXPECT_TRUE(wait_task(watcher, "Move_Metal_Part", "done")) << "the watcher sees the tasks";
  EXPECT_GT(watcher.states(), 0U) << "the watcher gets state frames";
  // A wrong token is a watcher too.
  WsClient wrong(served.port(), "not-the-token");
  auto wrong_hi = wrong.wait_type("connected", kWait);
  ASSERT_TRUE(wrong_hi);
  EXPECT_FALSE((*wrong_hi)["can_act"].get<bool>());

  auto r = served.finish();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(session::exit_code(*r), 0);
  EXPECT_EQ(r->deduced.size(), 2U);
  EXPECT_EQ(r->operator_errors, 0U) << "the watcher's acts never reached the session";
  auto end = watcher.wait_type("end", kWait);
  ASSERT_TRUE(end) << "every client gets the end";
  EXPECT_EQ((*end)["exit_code"], 0);
}

TEST(Server, HostileFramesEachGetTheirErrorAndNeverChangeTheSession) {
  const auto s = case_study();
  ServedSession served(s, token_options());
  ASSERT_EQ(served.error(), "");
  WsClient c(served.port(), kToken);
  ASSERT_TRUE(c.connected()) << c.error();
  ASSERT_TRUE(c.wait_type("connected", kWait));

  std::string deep;
  for (int i = 0; i < 5000; ++i) deep += "[";
  const std::vector<std::pair<std::string, bool>> hostile = {
      {"hello", false},
      {"", false},
      {"[]", false},
      {"42", false},
      {"\"drag\"", false},
      {"null", false},
      {"{}", false},
      {R"({"type": 5})", false},
      {R"({"type": "explode"})", false},
      {R"({"type": "select", "object": "metal_part_1", "bogus": 1})", false},
      {R"({"type": "select"})", false},
      {R"({"type": "select", "object": 7})", false},
      {R"({"type": "drag", "object": "metal_part_1", "to": "welding_location", "position": [0, 0, 0]})",
       false},
      {R"({"type": "drag", "object": "metal_part_1", "position": [0, 0]})", false},
      {R"({"type": "drag", "object": "metal_part_1", "position": [0, "x", 0]})", false},
      {R"({"type": "drag", "object": "metal_part_1", "position": [1e999, 0, 0]})", false},
      {R"({"type": "select", "object": ")" + std::string(300, 'x') + R"("})", false},
      {R"({"type": "retry", "request": -1})", false},
      {R"({"type": "retry", "request": "one"})", false},
      {R"({"type": "hello", "v": 2})", false},
      {R"({"type": "cancel", "request": 1, "task": 1})", false},
      {R"({"type": "interrupt", "task": 1, "then": "explode"})", false},
      {deep, false},
      {R"({"type": "select", "object": "metal_part_1")", false},
      {R"({"type": "select", "object": "\ud800"})", false},
      {R"({"type": "state"} trailing)", false},
      {R"({"type": "robot_available", "robot": "robot_3", "available": "yes"})", false},
      {std::string(std::size_t{70} * 1024, ' ') + R"({"type": "state"})", false},
      {"\x01\x02\x03binary", true},
      {R"({"type": "approval"})", false},
  };
  ASSERT_EQ(hostile.size(), 30U);
  for (std::size_t i = 0; i < hostile.size(); ++i) {
    c.send(hostile[i].first, hostile[i].second);
    auto e = c.next(kWait);
    ASSERT_TRUE(e) << "frame " << i << " got no answer";
    EXPECT_TRUE(is(*e, "error")) << "frame " << i << ": " << e->dump();
    EXPECT_FALSE((*e)["error"].get<std::string>().empty()) << "frame " << i;
  }
  // The connection is still good: a good message is answered.
  c.send(json{{"type", "state"}, {"ref", "ok"}});
  auto scene = c.wait_type("scene", kWait);
  ASSERT_TRUE(scene);
  EXPECT_EQ((*scene)["ref"], "ok");
  const auto counters = served.server().counters();
  EXPECT_EQ(counters.rejected(), 30U);
  EXPECT_EQ(counters.rejected_binary, 1U);
  EXPECT_EQ(counters.rejected_too_big, 1U);
  EXPECT_EQ(counters.messages_forwarded, 1U) << "only the state query reached the session";
  // The same counts at /metrics, as Prometheus reads them.
  const auto metrics = http_get(served.port(), "/metrics");
  EXPECT_NE(metrics.find("HTTP/1.1 200"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("mrs_serve_frames_rejected_total{reason=\"binary\"} 1\n"),
            std::string::npos)
      << metrics;
  EXPECT_NE(metrics.find("mrs_serve_frames_rejected_total{reason=\"too_big\"} 1\n"),
            std::string::npos);
  // Nothing outside the page is served.
  EXPECT_NE(http_get(served.port(), "/../CMakeLists.txt").find("HTTP/1.1 404"), std::string::npos);

  // Keeping on: the connection is closed (policy violation).
  for (int i = 0; i < 50; ++i) c.send(std::string("not json"));
  EXPECT_TRUE(c.wait_closed(kWait));
  EXPECT_EQ(c.close_code(), 1008);
  EXPECT_EQ(served.server().counters().closed_bad_frames, 1U);

  auto r = served.finish();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->deduced.empty());
  EXPECT_EQ(r->events_sent, 0U);
  EXPECT_EQ(r->operator_errors, 0U);
}

TEST(Server, AFloodIsRefusedBeyondTheRate) {
  const auto s = case_study();
  auto o = token_options();
  o.rate_per_s = 0.001;  // no refill within the test: the burst is all it may send
  o.rate_burst = 5;
  ServedSession served(s, o);
  ASSERT_EQ(served.error(), "");
  WsClient c(served.port(), kToken);
  ASSERT_TRUE(c.wait_type("connected", kWait));
  // Commands the session answers (and that change nothing): approval off, twenty times.
  for (int i = 0; i < 20; ++i)
    c.send(json{{"type", "approval"}, {"on", false}, {"ref", std::to_string(i)}});
  // The burst's five are answered; the sixth gets the one error; the rest are counted only.
  int replies = 0, errors = 0;
  while (replies < 5 || errors < 1) {
    auto m = c.next(kWait);
    ASSERT_TRUE(m) << replies << " replies and " << errors << " errors so far";
    if (is(*m, "reply")) ++replies;
    if (is(*m, "error")) {
      ++errors;
      EXPECT_NE((*m)["error"].get<std::string>().find("too many messages"), std::string::npos);
    }
  }
  for (int i = 0; i < 100000 && served.server().counters().frames_in < 20; ++i)
    std::this_thread::yield();
  EXPECT_EQ(served.server().counters().frames_in, 20U);
  EXPECT_EQ(served.server().counters().rejected_rate, 15U);
  EXPECT_EQ(served.server().counters().messages_forwarded, 5U);
  EXPECT_FALSE(c.closed()) << "15 refusals in a row are not yet enough to close it";
}

TEST(Server, FiftyClientsComingAndGoingLeaveTheOutcomeUnchanged) {
  const auto s = case_study();
  std::string alone;
  {
    ServedSession served(s, token_options());
    ASSERT_EQ(served.error(), "");
    WsClient op(served.port(), kToken);
    drive_case_study(op);
    ASSERT_FALSE(HasFailure());
    auto r = served.finish();
    ASSERT_TRUE(r) << r.error().message;
    alone = outcome(*r);
  }
  ServedSession served(s, token_options());
  ASSERT_EQ(served.error(), "");
  std::atomic<bool> stop{false};
  std::atomic<int> connected_once{0};
  std::atomic<std::uint64_t> visits{0};
  std::vector<std::thread> crowd;
  for (int i = 0; i < 50; ++i) {
    crowd.emplace_back([&, i] {
      bool counted = false;
      while (!stop) {
        WsClient w(served.port(), i % 2 ? kToken : "");
        if (!w.connected()) continue;
        w.send(json{{"type", "hello"}, {"operator", "watcher_" + std::to_string(i)}});
        if (w.wait_type("welcome", kWait) && !counted) {
          counted = true;
          ++connected_once;
        }
        ++visits;
        // Stay for a state frame or a moment, then leave (sometimes without a word).
        w.wait_type("task", 20ms);
        if (i % 3 == 0) w.close();
      }
    });
  }
  while (connected_once < 50) std::this_thread::yield();
  WsClient op(served.port(), kToken);
  drive_case_study(op);
  stop = true;
  for (auto& t : crowd) t.join();
  ASSERT_FALSE(HasFailure());
  auto r = served.finish();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(outcome(*r), alone);
  EXPECT_EQ(session::exit_code(*r), 0);
  EXPECT_GE(served.server().counters().connections_total, 51U);
  EXPECT_GE(visits.load(), 50U);
}

TEST(Server, RefusesToListenBeyondLoopbackWithoutAToken) {
  const auto s = case_study();
  serve::ServerOptions o;
  o.host = "0.0.0.0";
  o.port = 0;
  o.require_page = false;
  auto srv = serve::Server::start(s, o, std::make_shared<sim::PublishedWorld>());
  ASSERT_FALSE(srv);
  EXPECT_NE(srv.error().message.find("needs a token"), std::string::npos);
  EXPECT_TRUE(serve::is_loopback("127.0.0.1"));
  EXPECT_TRUE(serve::is_loopback("::1"));
  EXPECT_TRUE(serve::is_loopback("localhost"));
  EXPECT_FALSE(serve::is_loopback("0.0.0.0"));
  EXPECT_FALSE(serve::is_loopback("192.168.1.4"));
}

}  // namespace
}  // namespace mrs
