#pragma once

/// `mrs serve`: the operator protocol over WebSocket, and the page of the virtual model over
/// HTTP, from one Boost.Beast server on a thread of its own (docs/operator-protocol.md, "Over
/// WebSocket"). The server is the live session's operator source: each connection is an
/// operator; what it sends is checked here, frame by frame, before anything reaches the
/// session. It is also where the session's messages go: to every connection, or to the one that
/// asked (its welcome, a scene, an error). Between them it streams the cell's moving parts
/// (`state` frames) from the simulation's published snapshots.
///
/// Asio and Beast stay in server.cpp: this header is plain C++.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "mrs/config/scenario.hpp"
#include "mrs/core/result.hpp"
#include "mrs/session/session.hpp"
#include "mrs/sim/world_snapshot.hpp"

namespace mrs::serve {

struct ServerOptions {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8080;  ///< 0: any free port (port() tells which)
  /// Connections that present it (`/ws?token=...`) may act; the others may only watch. Empty:
  /// no connection may act (a watch-only server).
  std::string token;
  /// The page: index.html, app/ and node_modules/ (three.js, installed by npm).
  std::string web_root;
  /// Refuse to start when the page or three.js is not in web_root (off: serve the protocol
  /// only, as the server's own tests do).
  bool require_page = true;
  double state_hz = 30;  ///< state frames a second, at most
  /// Per connection: messages a second, and the burst allowed above it; frames beyond are
  /// refused with an error (one a second) and counted.
  double rate_per_s = 100;
  double rate_burst = 200;
  /// Per connection: bad frames in a row before it is closed (policy violation).
  int max_bad_frames = 40;
  /// Per connection: bytes of messages waiting to be written. A client this far behind is
  /// closed; state frames never wait (the latest replaces the one not yet written).
  std::size_t max_queue_bytes = std::size_t{8} << 20;
  /// WebSocket connections at once; the last 16 are kept for operators (with the token).
  std::size_t max_connections = 256;
  /// Ctrl-C (SIGINT, SIGTERM): the first ends the operators' input and sets `stop` (the session
  /// gets a few seconds to finish the work in hand, then stops where it is: RunOptions::stop),
  /// the second ends the process at once.
  bool handle_signals = false;
  /// What the first Ctrl-C says.
  std::string interrupted =
      "serve: interrupted: taking no more operator messages; the session stops within seconds "
      "(Ctrl-C again to stop at once, without a report)";
  /// Set by the first Ctrl-C when `handle_signals`; give it to the session's RunOptions::stop.
  std::shared_ptr<std::atomic<bool>> stop = std::make_shared<std::atomic<bool>>(false);
};

/// What the server has seen, for the report and `/metrics`.
struct ServerCounters {
  std::uint64_t connections_total = 0, connections_open = 0, connections_refused = 0;
  std::uint64_t frames_in = 0, messages_forwarded = 0;
  std::uint64_t rejected_invalid = 0, rejected_binary = 0, rejected_too_big = 0, rejected_rate = 0,
                rejected_watch_only = 0, rejected_ending = 0, rejected_busy = 0;
  std::uint64_t closed_bad_frames = 0, closed_too_slow = 0, closed_too_big = 0;
  std::uint64_t messages_out = 0, state_frames_sent = 0, state_frames_skipped = 0;
  std::uint64_t http_requests = 0, http_not_found = 0, http_bad = 0;
  [[nodiscard]] std::uint64_t rejected() const {
    return rejected_invalid + rejected_binary + rejected_too_big + rejected_rate +
           rejected_watch_only + rejected_ending + rejected_busy;
  }
};
[[nodiscard]] nlohmann::json to_json(const ServerCounters& c);
/// The counters in Prometheus's text format (`/metrics`).
[[nodiscard]] std::string metrics_text(const ServerCounters& c);

class Server final : public session::OperatorSource {
 public:
  /// Listens on options.host:port and serves until shutdown(). `world` is where the session's
  /// simulation publishes (session::RunOptions::world).
  [[nodiscard]] static core::Result<std::unique_ptr<Server>> start(
      const config::Scenario& scenario, ServerOptions options,
      std::shared_ptr<const sim::PublishedWorld> world);
  ~Server() override;
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  [[nodiscard]] std::uint16_t port() const;
  /// The address to open, with the token in it.
  [[nodiscard]] std::string url() const;

  /// The next operator message from any connection (session::OperatorSource); nullopt once
  /// the input is closed and every message taken.
  std::optional<Item> next() override;
  /// A message of the session's (session::RunOptions::output): to the connection it answers,
  /// or to every connection. From any thread.
  void send(const nlohmann::json& message);
  /// A `state` frame made elsewhere than from the world's snapshots (`mrs replay`: one
  /// recorded): to every connection as the latest, replacing one not yet written, as the
  /// world's frames are. From any thread.
  void send_state(std::string frame);
  /// Ends the operators' input: next() returns nullopt once the messages in hand are taken;
  /// frames that act are refused from now on. Connections stay open and keep watching.
  void close_input();
  [[nodiscard]] bool input_closed() const;
  /// Writes what is queued, closes every connection and stops. Idempotent.
  void shutdown();

  [[nodiscard]] ServerCounters counters() const;

 private:
  struct Impl;
  explicit Server(std::unique_ptr<Impl> impl);
  static ServerCounters counters_of(const Impl& impl);
  std::unique_ptr<Impl> impl_;
};

/// Whether `host` is a loopback address (127.0.0.0/8, ::1 or "localhost").
[[nodiscard]] bool is_loopback(const std::string& host);

}  // namespace mrs::serve
