#include "ros2_command.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <random>
#include <thread>

#include "mrs/ros2/bag.hpp"
#include "mrs/serve/server.hpp"
#include "mrs/session/protocol.hpp"

namespace mrs::app {

std::string record_problem(const Ros2Args& a) {
  return a.record.empty() ? "" : ros2::bag_target_problem(a.record);
}

std::unique_ptr<ros2::CellPublisher> start_cell(const Ros2Args& a, const RobotsArgs& robots,
                                                const config::Scenario& s, session::RunOptions& o,
                                                std::string& why) {
  why.clear();
  if (!a.any()) return nullptr;
  if (why = record_problem(a); !why.empty()) return nullptr;
  ros2::CellOptions c;
  c.dds = a.publish;
  c.domain = robots.domain;
  c.record_dir = a.record;
  c.remote_robots = o.remote_robots;
  c.joint_prefix = robots.joint_prefix;
  if (!o.world) o.world = std::make_shared<sim::PublishedWorld>();
  auto cell = ros2::CellPublisher::start(s, c, o.world);
  if (!cell) {
    why = cell.error().message;
    return nullptr;
  }
  auto* publisher = cell->get();
  o.output = [publisher, before = std::move(o.output)](const nlohmann::json& j) {
    if (before) before(j);
    publisher->operator_message(j);
  };
  if (a.publish)
    spdlog::info("the cell is published for ROS 2 on DDS domain {} (docs/ros2.md)", robots.domain);
  if (!a.record.empty()) spdlog::info("recording a rosbag2 bag into {}", a.record);
  return std::move(*cell);
}

int finish_cell(std::unique_ptr<ros2::CellPublisher> cell, const Ros2Args& a,
                const nlohmann::json* end) {
  if (!cell) return 0;
  if (end) cell->operator_message(*end);
  const auto st = cell->finish();
  cell.reset();
  if (!end && !a.record.empty()) {
    // The session never ran: no bag of it is left behind.
    std::error_code ec;
    std::filesystem::remove_all(a.record, ec);
    return 0;
  }
  if (!st) {
    std::cerr << "mrs: the bag: " << st.error().message << "\n";
    return kExitFailed;
  }
  if (!a.record.empty()) spdlog::info("the bag is in {}", a.record);
  return 0;
}

namespace {

struct Recorded {
  std::int64_t stamp_ns = 0;
  enum class Kind { kScene, kState, kOperator } kind = Kind::kOperator;
  std::string text;
};

/// The bag's messages the page needs, in the bag's order; "" or why it cannot be replayed.
std::string read_recording(const std::string& dir, std::vector<Recorded>& out) {
  auto bag = ros2::BagReader::open(dir);
  if (!bag) return bag.error().message;
  const auto scene = (*bag)->topic_id("/mrs/scene");
  const auto state = (*bag)->topic_id("/mrs/state");
  const auto ops = (*bag)->topic_id("/mrs/operator");
  if (!scene || !state || !ops) {
    return dir +
           " is a rosbag2 bag but not one of an MRS session: it lacks /mrs/scene, /mrs/state or "
           "/mrs/operator (record one with mrs run --record or mrs serve --record)";
  }
  while (auto m = (*bag)->next()) {
    Recorded r;
    if (m->topic == *scene) {
      r.kind = Recorded::Kind::kScene;
    } else if (m->topic == *state) {
      r.kind = Recorded::Kind::kState;
    } else if (m->topic == *ops) {
      r.kind = Recorded::Kind::kOperator;
    } else {
      continue;
    }
    auto text = ros2::string_message_text(m->data);
    if (!text)
      return fmt::format("{}: a message at {} ns is not a std_msgs/String", dir, m->stamp_ns);
    r.stamp_ns = m->stamp_ns;
    r.text = std::move(*text);
    out.push_back(std::move(r));
  }
  if (out.empty() || out.front().kind != Recorded::Kind::kScene)
    return dir + ": the recording does not begin with the scene (/mrs/scene)";
  return "";
}

/// Answers the pages' hello and state with the recorded scene, until the input closes.
void answer_pages(serve::Server& srv, const nlohmann::json& scene) {
  while (auto item = srv.next()) {
    if (item->error) {
      srv.send(session::error_message(*item->error, item->line));
      continue;
    }
    if (const auto* hello = std::get_if<session::Hello>(&*item->message)) {
      auto j = scene;
      j["type"] = "welcome";
      j["operator"] = hello->operator_id;
      j["approval"] = false;
      if (!hello->ref.empty()) j["ref"] = hello->ref;
      srv.send(j);
    } else if (const auto* q = std::get_if<session::StateQuery>(&*item->message)) {
      auto j = scene;
      if (!q->ref.empty()) j["ref"] = q->ref;
      srv.send(j);
    }
    // Anything else acts, which no page of a replay may: the server refused it already.
  }
}

/// A token nobody is told: 128 bits from the system's random device, in hex.
std::string unguessable_token() {
  std::random_device rd;
  std::string out;
  for (int i = 0; i < 4; ++i) out += fmt::format("{:08x}", rd());
  return out;
}

/// The page's address without its token (a replay's page only watches).
std::string watch_url(std::string url) {
  if (const auto q = url.find("?token="); q != std::string::npos) url.erase(q);
  return url;
}

}  // namespace

int replay(const ReplayArgs& a) {
  std::vector<Recorded> recording;
  if (auto why = read_recording(a.dir, recording); !why.empty()) {
    std::cerr << "mrs replay: " << why << "\n";
    return kExitBadInput;
  }
  const auto scene = nlohmann::json::parse(recording.front().text, nullptr, false);
  if (scene.is_discarded()) {
    std::cerr << "mrs replay: " << a.dir << ": the recorded scene is not JSON\n";
    return kExitBadInput;
  }
  serve::ServerOptions so;
  so.host = a.host;
  so.port = a.port;
  // Watch-only: no page may act. Away from loopback the server wants a token, which then
  // nobody is given.
  so.token = serve::is_loopback(a.host) ? "" : unguessable_token();
  so.interrupted = "replay: interrupted: the replay ends";
  so.web_root = a.web_root.empty() ? web_root() : a.web_root;
  so.handle_signals = true;
  static const config::Scenario kNoScenario{};
  auto server = serve::Server::start(kNoScenario, so, nullptr);
  if (!server) {
    std::cerr << "mrs replay: " << server.error().message << "\n";
    return kExitBadInput;
  }
  auto& srv = **server;
  std::cout << "mrs replay: " << a.dir << " (" << scene.value("scenario", "?")
            << ") is being replayed. Open this address in a browser:\n\n    "
            << watch_url(srv.url()) << "\n\nThe page watches; Ctrl-C ends the replay.\n"
            << std::flush;
  std::thread answers([&] { answer_pages(srv, scene); });
  // Paced by the bag's timestamps (the simulated time) at --speed, from the first.
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto t0 = recording.front().stamp_ns;
  std::size_t sent = 0;
  for (const auto& r : recording) {
    if (so.stop->load()) break;
    const auto due = start + std::chrono::duration_cast<Clock::duration>(std::chrono::nanoseconds(
                                 static_cast<std::int64_t>((r.stamp_ns - t0) / a.speed)));
    while (Clock::now() < due && !so.stop->load())
      std::this_thread::sleep_for(
          std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(50)));
    if (r.kind == Recorded::Kind::kState) {
      srv.send_state(r.text);
    } else if (r.kind == Recorded::Kind::kOperator) {
      auto j = nlohmann::json::parse(r.text, nullptr, false);
      if (!j.is_discarded()) srv.send(j);
    }
    ++sent;
  }
  if (!so.stop->load()) {
    std::cout << fmt::format(
                     "mrs replay: the recording ended ({} messages); Ctrl-C ends the replay\n",
                     sent)
              << std::flush;
  }
  while (!so.stop->load()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  srv.close_input();
  answers.join();
  srv.shutdown();
  return 0;
}

}  // namespace mrs::app
