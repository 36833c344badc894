#pragma once

// The server's state behind `Server` (serve/include/mrs/serve/server.hpp): the I/O context, the
// connections, the counters and the operators' inbox, with what its parts share. Internal to
// the serve library; Asio and Beast stay out of its public header.

#include "mrs/serve/server.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include "mrs/session/protocol.hpp"

namespace mrs::serve {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

/// Frames above this are not read at all: the WebSocket is closed with "message too big".
/// Between kMaxMessageBytes and this, a frame is read, refused with an error, and forgotten.
constexpr std::size_t kHardMaxFrameBytes = std::size_t{1} << 20;
/// Connections kept for operators (with the token): watchers cannot take the last of them.
constexpr std::size_t kOperatorSlots = 16;
/// Plain HTTP connections open at once (each idles 30 s at most).
constexpr std::size_t kMaxHttpConnections = 512;
/// Operator messages waiting for the session; beyond, messages are refused ("busy").
constexpr std::size_t kMaxInbox = 10000;
/// What a connection that opens late gets of what was said before it (its `history`): the last
/// this many messages sent to every connection, state frames aside, and no more than
/// kHistoryBytes of them (the oldest go first), well under a slow client's limit.
constexpr std::size_t kHistoryKept = 500;
constexpr std::size_t kHistoryBytes = std::size_t{2} << 20;

/// A session message routed to one connection carries the connection in its ref, put there by
/// the server when it forwarded the message that asked: "@<connection>:<the client's ref>".
inline std::string tag_ref(std::uint64_t connection, const std::string& ref) {
  return fmt::format("@{}:{}", connection, ref);
}
inline std::optional<std::pair<std::uint64_t, std::string>> untag_ref(const std::string& ref) {
  if (ref.size() < 3 || ref[0] != '@') return std::nullopt;
  const auto colon = ref.find(':');
  if (colon == std::string::npos || colon == 1) return std::nullopt;
  std::uint64_t id = 0;
  for (std::size_t i = 1; i < colon; ++i) {
    if (ref[i] < '0' || ref[i] > '9') return std::nullopt;
    id = id * 10 + static_cast<std::uint64_t>(ref[i] - '0');
  }
  return std::pair{id, ref.substr(colon + 1)};
}

inline bool equal_in_constant_time(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const auto x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const auto y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ y);
  }
  return diff == 0;
}

inline std::string query_param(std::string_view target, std::string_view name) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return "";
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const auto pair = rest.substr(0, amp);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == name && eq != std::string_view::npos)
      return std::string(pair.substr(eq + 1));
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return "";
}

struct Server::Impl {
  class Connection;
  class HttpConnection;

  const config::Scenario& scenario;
  ServerOptions options;
  std::shared_ptr<const sim::PublishedWorld> world;
  asio::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  asio::steady_timer ticker{ioc};
  Clock::time_point next_tick = Clock::now();
  std::optional<asio::signal_set> signals;
  std::thread thread;
  std::uint16_t port = 0;
  std::filesystem::path web_root;

  // Touched on the server's thread only.
  std::map<std::uint64_t, std::shared_ptr<Connection>> connections;
  std::size_t http_connections = 0;  // plain HTTP connections open
  std::uint64_t next_connection = 1;
  asio::steady_timer accept_retry{ioc};
  std::shared_ptr<const sim::WorldSnapshot> last_published;
  std::shared_ptr<const std::string> last_frame;
  /// The messages sent to everyone, oldest first, each with the wall-clock time (Unix seconds)
  /// it was sent; `history_bytes` is the sum of their sizes.
  std::deque<std::pair<double, std::shared_ptr<const std::string>>> history;
  std::size_t history_bytes = 0;
  bool stopping = false;
  int interrupts = 0;

  // Counters: written on the server's thread, read anywhere.
  struct Atomic {
    std::atomic<std::uint64_t> connections_total{0}, connections_open{0}, connections_refused{0},
        frames_in{0}, messages_forwarded{0}, rejected_invalid{0}, rejected_binary{0},
        rejected_too_big{0}, rejected_rate{0}, rejected_watch_only{0}, rejected_ending{0},
        rejected_busy{0}, closed_bad_frames{0}, closed_too_slow{0}, closed_too_big{0},
        messages_out{0}, state_frames_sent{0}, state_frames_skipped{0}, http_requests{0},
        http_not_found{0}, http_bad{0};
  } counts;

  // The operators' messages, for the session's driver.
  std::mutex mu;
  std::condition_variable cv;
  std::deque<Item> inbox;
  std::atomic<bool> input_closed{false};
  std::atomic<bool> shut{false};

  Impl(const config::Scenario& s, ServerOptions o, std::shared_ptr<const sim::PublishedWorld> w)
      : scenario(s), options(std::move(o)), world(std::move(w)), web_root(options.web_root) {}

  void accept();
  void tick();
  /// Hands a message to the session's driver; false when the input is closed or too much is
  /// waiting already.
  bool push(Item item) {
    {
      std::lock_guard lock(mu);
      if (input_closed || inbox.size() >= kMaxInbox) return false;
      inbox.push_back(std::move(item));
    }
    cv.notify_one();
    return true;
  }
  void close_input() {
    {
      std::lock_guard lock(mu);
      input_closed = true;
    }
    cv.notify_all();
  }
  void broadcast(const std::shared_ptr<const std::string>& text);
  /// The `history` message of what was sent to everyone so far (null when nothing was).
  [[nodiscard]] std::shared_ptr<const std::string> history_message() const;
  void unicast(std::uint64_t id, const std::shared_ptr<const std::string>& text, bool scene);
  void on_signal();
  void stop_all();
};

}  // namespace mrs::serve
