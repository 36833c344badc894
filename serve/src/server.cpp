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
namespace {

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

/// A session message routed to one connection carries the connection in its ref, put there by
/// the server when it forwarded the message that asked: "@<connection>:<the client's ref>".
std::string tag_ref(std::uint64_t connection, const std::string& ref) {
  return fmt::format("@{}:{}", connection, ref);
}
std::optional<std::pair<std::uint64_t, std::string>> untag_ref(const std::string& ref) {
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

bool equal_in_constant_time(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const auto x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const auto y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ y);
  }
  return diff == 0;
}

std::string query_param(std::string_view target, std::string_view name) {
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

const char* mime_type(const std::filesystem::path& p) {
  const auto ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json" || ext == ".map") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  return "application/octet-stream";
}

/// The file a request path names under the web root, or nothing: "/" is index.html, /app/...
/// the page's modules, /vendor/three/... three.js as npm installed it. Nothing else, and no
/// path with "..", a backslash or a character outside [A-Za-z0-9._/-].
std::optional<std::filesystem::path> file_for(const std::filesystem::path& root,
                                              std::string_view path) {
  if (path == "/" || path == "/index.html") return root / "index.html";
  for (char c : path) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '/' ||
          c == '-'))
      return std::nullopt;
  }
  if (path.find("..") != std::string_view::npos || path.find("//") != std::string_view::npos ||
      path.find("/.") != std::string_view::npos)
    return std::nullopt;
  constexpr std::string_view kApp = "/app/";
  constexpr std::string_view kThree = "/vendor/three/";
  if (path.starts_with(kApp)) return root / "app" / std::string(path.substr(kApp.size()));
  if (path.starts_with(kThree)) {
    const auto rest = path.substr(kThree.size());
    if (!rest.starts_with("build/") && !rest.starts_with("examples/jsm/")) return std::nullopt;
    return root / "node_modules" / "three" / std::string(rest);
  }
  return std::nullopt;
}

}  // namespace

bool is_loopback(const std::string& host) {
  if (host == "localhost") return true;
  boost::system::error_code ec;
  const auto a = asio::ip::make_address(host, ec);
  return !ec && a.is_loopback();
}

nlohmann::json to_json(const ServerCounters& c) {
  return {{"connections_total", c.connections_total},
          {"connections_open", c.connections_open},
          {"connections_refused", c.connections_refused},
          {"frames_in", c.frames_in},
          {"messages_forwarded", c.messages_forwarded},
          {"frames_rejected",
           {{"invalid", c.rejected_invalid},
            {"binary", c.rejected_binary},
            {"too_big", c.rejected_too_big},
            {"rate", c.rejected_rate},
            {"watch_only", c.rejected_watch_only},
            {"ending", c.rejected_ending},
            {"busy", c.rejected_busy}}},
          {"connections_closed",
           {{"bad_frames", c.closed_bad_frames},
            {"too_slow", c.closed_too_slow},
            {"too_big", c.closed_too_big}}},
          {"messages_out", c.messages_out},
          {"state_frames_sent", c.state_frames_sent},
          {"state_frames_skipped", c.state_frames_skipped},
          {"http_requests", c.http_requests},
          {"http_not_found", c.http_not_found},
          {"http_bad", c.http_bad}};
}

std::string metrics_text(const ServerCounters& c) {
  std::string out;
  auto counter = [&](const char* name, const char* help, std::uint64_t v, const char* labels = "") {
    out += fmt::format("# HELP {} {}\n# TYPE {} counter\n{}{} {}\n", name, help, name, name, labels,
                       v);
  };
  auto gauge = [&](const char* name, const char* help, std::uint64_t v) {
    out += fmt::format("# HELP {} {}\n# TYPE {} gauge\n{} {}\n", name, help, name, name, v);
  };
  gauge("mrs_serve_connections_open", "WebSocket connections open now.", c.connections_open);
  counter("mrs_serve_connections_total", "WebSocket connections accepted.", c.connections_total);
  counter("mrs_serve_connections_refused_total", "WebSocket connections refused (limit).",
          c.connections_refused);
  counter("mrs_serve_frames_in_total", "Frames received from clients.", c.frames_in);
  counter("mrs_serve_messages_forwarded_total", "Client messages passed to the session.",
          c.messages_forwarded);
  out += "# HELP mrs_serve_frames_rejected_total Frames refused with an error, by reason.\n";
  out += "# TYPE mrs_serve_frames_rejected_total counter\n";
  for (const auto& [reason, v] : {std::pair{"invalid", c.rejected_invalid},
                                  {"binary", c.rejected_binary},
                                  {"too_big", c.rejected_too_big},
                                  {"rate", c.rejected_rate},
                                  {"watch_only", c.rejected_watch_only},
                                  {"ending", c.rejected_ending},
                                  {"busy", c.rejected_busy}})
    out += fmt::format("mrs_serve_frames_rejected_total{{reason=\"{}\"}} {}\n", reason, v);
  out += "# HELP mrs_serve_connections_closed_total Connections the server closed, by reason.\n";
  out += "# TYPE mrs_serve_connections_closed_total counter\n";
  for (const auto& [reason, v] : {std::pair{"bad_frames", c.closed_bad_frames},
                                  {"too_slow", c.closed_too_slow},
                                  {"too_big", c.closed_too_big}})
    out += fmt::format("mrs_serve_connections_closed_total{{reason=\"{}\"}} {}\n", reason, v);
  counter("mrs_serve_messages_out_total", "Session messages written to clients.", c.messages_out);
  counter("mrs_serve_state_frames_sent_total", "State frames written to clients.",
          c.state_frames_sent);
  counter("mrs_serve_state_frames_skipped_total",
          "State frames replaced by a newer one before a slow client could take them.",
          c.state_frames_skipped);
  counter("mrs_serve_http_requests_total", "HTTP requests.", c.http_requests);
  counter("mrs_serve_http_not_found_total", "HTTP requests for nothing served.", c.http_not_found);
  counter("mrs_serve_http_bad_total", "HTTP requests refused as malformed or not allowed.",
          c.http_bad);
  return out;
}

// ---------------------------------------------------------------------------------------------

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
  void unicast(std::uint64_t id, const std::shared_ptr<const std::string>& text, bool scene);
  void on_signal();
  void stop_all();
};

/// One WebSocket connection: an operator (or a watcher, without the token).
class Server::Impl::Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(Impl& server, std::uint64_t id, beast::tcp_stream stream, bool can_act)
      : s_(server),
        id_(id),
        ws_(std::move(stream)),
        can_act_(can_act),
        operator_(fmt::format("operator_{}", id)),
        tokens_(server.options.rate_burst),
        refill_(Clock::now()) {}

  void start(http::request<http::string_body> req) {
    req_ = std::move(req);
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "mrs"); }));
    ws_.read_message_max(kHardMaxFrameBytes);
    ws_.async_accept(req_, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return self->gone();
      self->open_ = true;
      self->hello_text();
      self->read();
      if (self->finishing_) self->write();
    });
  }

  [[nodiscard]] std::uint64_t id() const { return id_; }
  /// A welcome or scene for this connection is on its way out: it may ask again.
  void scene_answered() { asking_ = false; }

  /// A session message, in order; a client too far behind is closed.
  void queue(std::shared_ptr<const std::string> text) {
    if (!open_ || closing_) return;
    queued_bytes_ += text->size();
    out_.push_back(std::move(text));
    if (queued_bytes_ > s_.options.max_queue_bytes) {
      ++s_.counts.closed_too_slow;
      spdlog::warn("serve: connection {} is too slow ({} bytes waiting): closed", id_,
                   queued_bytes_);
      out_.clear();
      queued_bytes_ = 0;
      close(websocket::close_code::try_again_later, "too slow: messages were not taken");
      return;
    }
    write();
  }
  /// The latest state frame: one that is still waiting is replaced (a slow client skips).
  void state(std::shared_ptr<const std::string> frame) {
    if (!open_ || closing_) return;
    if (state_) ++s_.counts.state_frames_skipped;
    state_ = std::move(frame);
    write();
  }
  /// Closes once what is queued is written.
  void finish() {
    finishing_ = true;  // a handshake still in flight closes as soon as it is done
    if (open_) write();
  }

 private:
  void hello_text() {
    // Before the client's hello: who it is to the server and what it may do.
    nlohmann::json j = {{"type", "connected"}, {"v", session::kProtocolVersion},
                        {"connection", id_},   {"operator", operator_},
                        {"can_act", can_act_}, {"state_hz", s_.options.state_hz}};
    queue(std::make_shared<const std::string>(j.dump()));
    if (s_.last_frame) state(s_.last_frame);
  }

  void read() {
    ws_.async_read(
        in_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      if (ec == websocket::error::message_too_big) {
        ++s_.counts.rejected_too_big;
        ++s_.counts.closed_too_big;
      }
      return gone();
    }
    ++s_.counts.frames_in;
    const std::string text = beast::buffers_to_string(in_.data());
    in_.consume(in_.size());
    handle(text, ws_.got_text());
    if (open_ && !closing_) read();
  }

  /// Counts a bad frame; answers it with an error unless `quiet`; closes the connection when
  /// they keep on.
  void refuse(std::atomic<std::uint64_t>& counter, const std::string& message,
              const std::string& ref = "", bool quiet = false) {
    ++counter;
    ++bad_in_a_row_;
    if (!quiet) {
      queue(std::make_shared<const std::string>(
          session::error_message(session::ProtocolError{message, ref})
              .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)));
    }
    if (bad_in_a_row_ >= s_.options.max_bad_frames) {
      ++s_.counts.closed_bad_frames;
      spdlog::warn("serve: connection {} sent {} bad frames in a row: closed", id_, bad_in_a_row_);
      close(websocket::close_code::policy_error, "too many bad frames");
    }
  }

  void handle(const std::string& text, bool is_text) {
    // Rate first: a flood is refused before it costs any parsing, with one error a second.
    const auto now = Clock::now();
    tokens_ = std::min(
        s_.options.rate_burst,
        tokens_ + std::chrono::duration<double>(now - refill_).count() * s_.options.rate_per_s);
    refill_ = now;
    if (tokens_ < 1) {
      const bool quiet = now - last_rate_error_ < std::chrono::seconds(1);
      if (!quiet) last_rate_error_ = now;
      return refuse(s_.counts.rejected_rate,
                    fmt::format("too many messages: at most {} a second (bursts of {}); refused",
                                s_.options.rate_per_s, s_.options.rate_burst),
                    "", quiet);
    }
    tokens_ -= 1;
    if (!is_text) {
      return refuse(s_.counts.rejected_binary,
                    "binary frames are not part of the protocol: send JSON text");
    }
    if (text.size() > session::kMaxMessageBytes) {
      return refuse(s_.counts.rejected_too_big,
                    fmt::format("the message is {} bytes, over the limit of {}", text.size(),
                                session::kMaxMessageBytes));
    }
    auto m = session::parse_message(text, operator_);
    if (!m) return refuse(s_.counts.rejected_invalid, m.error().message, m.error().ref);
    bad_in_a_row_ = 0;
    std::string ref;  // the client's own, for the server's errors
    std::visit(
        [&](auto& msg) {
          ref = msg.ref;
          msg.ref = tag_ref(id_, msg.ref);
        },
        *m);
    if (auto* hello = std::get_if<session::Hello>(&*m)) {
      operator_ = hello->operator_id;
      if (!can_act_) hello->approval.reset();  // a watcher does not change how plans go
    }
    const bool acts = !std::holds_alternative<session::Hello>(*m) &&
                      !std::holds_alternative<session::StateQuery>(*m);
    if (acts && !can_act_) {
      return refuse(s_.counts.rejected_watch_only,
                    "this connection may watch but not act: open the address with the token "
                    "that `mrs serve` printed",
                    ref);
    }
    if (!acts) {
      // One scene at a time per connection: asking again before the answer is a flood.
      if (asking_) {
        return refuse(s_.counts.rejected_busy,
                      "a welcome or scene for this connection is on its way: wait for it", ref);
      }
      asking_ = true;
    }
    if (s_.input_closed) {
      if (acts) {
        return refuse(s_.counts.rejected_ending,
                      "the session is ending: it takes no more operator messages", ref);
      }
      asking_ = false;
      return;  // a hello or state query after the end: nobody is left to answer
    }
    Item item;
    item.message = std::move(*m);
    if (!s_.push(std::move(item))) {
      if (!acts) asking_ = false;
      return refuse(s_.counts.rejected_busy,
                    "the session has too many messages waiting: this one was refused", ref);
    }
    ++s_.counts.messages_forwarded;
  }

  void write() {
    if (writing_ || !open_) return;
    std::shared_ptr<const std::string> next;
    bool is_state = false;
    if (!out_.empty()) {
      next = std::move(out_.front());
      out_.pop_front();
      queued_bytes_ -= next->size();
    } else if (state_) {
      next = std::move(state_);
      state_.reset();
      is_state = true;
    } else {
      if (finishing_ && !closing_) close(websocket::close_code::going_away, "the session ended");
      return;
    }
    writing_ = true;
    ws_.text(true);
    ws_.async_write(asio::buffer(*next),
                    [self = shared_from_this(), next, is_state](beast::error_code ec, std::size_t) {
                      self->writing_ = false;
                      if (ec) return self->gone();
                      if (is_state) {
                        ++self->s_.counts.state_frames_sent;
                      } else {
                        ++self->s_.counts.messages_out;
                      }
                      if (!self->closing_) self->write();
                    });
  }

  void close(websocket::close_code code, const char* why) {
    if (closing_ || !open_) return;
    closing_ = true;
    out_.clear();
    queued_bytes_ = 0;
    state_.reset();
    // Beast lets a close wait for the write in flight.
    ws_.async_close(websocket::close_reason(code, why),
                    [self = shared_from_this()](beast::error_code) { self->gone(); });
  }

  void gone() {
    if (gone_) return;
    gone_ = true;
    open_ = false;
    if (s_.connections.erase(id_) > 0) --s_.counts.connections_open;
  }

  Impl& s_;
  std::uint64_t id_;
  websocket::stream<beast::tcp_stream> ws_;
  http::request<http::string_body> req_;  // the upgrade, until it is answered
  beast::flat_buffer in_;
  bool can_act_;
  std::string operator_;
  std::deque<std::shared_ptr<const std::string>> out_;
  std::size_t queued_bytes_ = 0;
  std::shared_ptr<const std::string> state_;
  bool open_ = false, writing_ = false, closing_ = false, finishing_ = false, gone_ = false;
  bool asking_ = false;  // a hello or state query of this connection is with the session
  double tokens_;
  Clock::time_point refill_;
  Clock::time_point last_rate_error_ = Clock::now() - std::chrono::hours(1);
  int bad_in_a_row_ = 0;
};

/// A plain HTTP connection: files of the page, /metrics, or the upgrade to a WebSocket.
class Server::Impl::HttpConnection : public std::enable_shared_from_this<HttpConnection> {
 public:
  HttpConnection(Impl& server, tcp::socket socket) : s_(server), stream_(std::move(socket)) {
    ++s_.http_connections;
  }
  ~HttpConnection() { --s_.http_connections; }
  HttpConnection(const HttpConnection&) = delete;
  HttpConnection& operator=(const HttpConnection&) = delete;

  void read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(std::uint64_t{16} * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

 private:
  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      return;
    }
    if (ec) {
      if (ec != beast::error::timeout && ec != asio::error::operation_aborted) {
        ++s_.counts.http_bad;
        respond(http::status::bad_request, "text/plain", "bad request: " + ec.message() + "\n",
                false);
      }
      return;
    }
    ++s_.counts.http_requests;
    auto req = parser_->release();
    head_ = req.method() == http::verb::head;
    if (!host_allowed(req[http::field::host])) {
      ++s_.counts.http_bad;
      return respond(http::status::forbidden, "text/plain",
                     "forbidden: this server answers to its own address only\n", false);
    }
    const std::string target(req.target());
    const std::string path = target.substr(0, target.find('?'));
    if (websocket::is_upgrade(req)) {
      if (path != "/ws") return not_found(req.keep_alive());
      // A page from another site must not drive the cell from the operator's browser.
      const auto origin = req[http::field::origin];
      if (!origin.empty()) {
        const std::string o(origin);
        const auto scheme = o.find("://");
        if (scheme == std::string::npos ||
            !beast::iequals(o.substr(scheme + 3), req[http::field::host])) {
          ++s_.counts.http_bad;
          return respond(http::status::forbidden, "text/plain",
                         "forbidden: the page's origin is not this server\n", false);
        }
      }
      const std::string token = query_param(target, "token");
      const bool can_act = !s_.options.token.empty() && !token.empty() &&
                           equal_in_constant_time(token, s_.options.token);
      // Watchers may not take the slots kept for operators.
      const std::size_t limit = can_act ? s_.options.max_connections
                                        : s_.options.max_connections -
                                              std::min(kOperatorSlots, s_.options.max_connections);
      if (s_.stopping || s_.connections.size() >= limit) {
        ++s_.counts.connections_refused;
        return respond(http::status::service_unavailable, "text/plain", "too many connections\n",
                       false);
      }
      const auto id = s_.next_connection++;
      auto c = std::make_shared<Connection>(s_, id, std::move(stream_), can_act);
      s_.connections.emplace(id, c);
      ++s_.counts.connections_total;
      ++s_.counts.connections_open;
      c->start(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      ++s_.counts.http_bad;
      return respond(http::status::method_not_allowed, "text/plain", "GET only\n",
                     req.keep_alive());
    }
    if (path == "/metrics") {
      return respond(http::status::ok, "text/plain; version=0.0.4",
                     metrics_text(Server::counters_of(s_)), req.keep_alive());
    }
    if (path == "/favicon.ico")
      return respond(http::status::no_content, "text/plain", "", req.keep_alive());
    const auto file = file_for(s_.web_root, path);
    if (!file) return not_found(req.keep_alive());
    std::error_code fec;
    if (!std::filesystem::is_regular_file(*file, fec)) return not_found(req.keep_alive());
    std::ifstream in(*file, std::ios::binary);
    if (!in) return not_found(req.keep_alive());
    std::ostringstream body;
    body << in.rdbuf();
    respond(http::status::ok, mime_type(*file), body.str(), req.keep_alive());
  }

  void not_found(bool keep_alive) {
    ++s_.counts.http_not_found;
    respond(http::status::not_found, "text/plain", "not found\n", keep_alive);
  }

  /// Whether a request's Host is this server: on a loopback address, only loopback names (a
  /// page whose name was rebound to 127.0.0.1 must not read the cell); elsewhere, any.
  [[nodiscard]] bool host_allowed(beast::string_view host) const {
    if (!is_loopback(s_.options.host)) return true;
    std::string h(host);
    if (!h.empty() && h.front() == '[') {
      h = h.substr(1, h.find(']') == std::string::npos ? std::string::npos : h.find(']') - 1);
    } else if (const auto colon = h.find(':'); colon != std::string::npos) {
      h = h.substr(0, colon);
    }
    return beast::iequals(h, "localhost") || is_loopback(h);
  }

  void respond(http::status status, const char* type, std::string body, bool keep_alive) {
    const bool head = head_;
    auto res = std::make_shared<http::response<http::string_body>>(status, 11);
    res->set(http::field::server, "mrs");
    res->set(http::field::content_type, type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->keep_alive(keep_alive);
    const auto size = body.size();
    if (!head) res->body() = std::move(body);
    res->content_length(size);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
                        if (ec) return;
                        if (!res->keep_alive()) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                          return;
                        }
                        self->read();
                      });
  }

  Impl& s_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  bool head_ = false;  // the request being answered is a HEAD
};

void Server::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec) {
      if (ec == asio::error::operation_aborted || !acceptor.is_open()) return;
      // Out of file descriptors, say: try again in a moment rather than spin.
      spdlog::warn("serve: accept: {}", ec.message());
      accept_retry.expires_after(std::chrono::milliseconds(100));
      accept_retry.async_wait([this](beast::error_code e) {
        if (!e && !stopping) accept();
      });
      return;
    }
    beast::error_code ignored;
    if (http_connections >= kMaxHttpConnections) {
      socket.close(ignored);  // too many at once: the client may come back
    } else {
      socket.set_option(tcp::no_delay(true), ignored);  // small frames go out at once
      std::make_shared<HttpConnection>(*this, std::move(socket))->read();
    }
    accept();
  });
}

void Server::Impl::tick() {
  // The latest snapshot, once: every connection gets the same text; one that has not taken
  // the last yet gets this instead.
  if (auto snap = world ? world->current() : nullptr; snap && snap != last_published) {
    last_published = snap;
    last_frame = std::make_shared<const std::string>(
        session::state_frame(*snap).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
    for (auto& [id, c] : connections) c->state(last_frame);
  }
  // On a fixed schedule (not a period after the work), so that the rate is state_hz.
  const auto period =
      std::chrono::microseconds(static_cast<std::int64_t>(1e6 / std::max(1.0, options.state_hz)));
  const auto now = Clock::now();
  next_tick = next_tick + period < now ? now + period : next_tick + period;
  ticker.expires_at(next_tick);
  ticker.async_wait([this](beast::error_code ec) {
    if (!ec && !stopping) tick();
  });
}

void Server::Impl::broadcast(const std::shared_ptr<const std::string>& text) {
  // A copy: a connection closing for being slow leaves the map while we go through it.
  auto all = connections;
  for (auto& [id, c] : all) c->queue(text);
}

void Server::Impl::unicast(std::uint64_t id, const std::shared_ptr<const std::string>& text,
                           bool scene) {
  if (auto it = connections.find(id); it != connections.end()) {
    if (scene) it->second->scene_answered();
    it->second->queue(text);
  }
}

void Server::Impl::on_signal() {
  if (++interrupts >= 2) {
    spdlog::error("serve: interrupted again: stopping at once (no report)");
    std::_Exit(130);
  }
  spdlog::warn(
      "serve: interrupted: taking no more operator messages; the session stops within seconds "
      "(Ctrl-C again to stop at once, without a report)");
  if (options.stop) options.stop->store(true);
  close_input();
  signals->async_wait([this](beast::error_code ec, int) {
    if (!ec) on_signal();
  });
}

void Server::Impl::stop_all() {
  stopping = true;
  beast::error_code ignored;
  acceptor.close(ignored);
  accept_retry.cancel();
  ticker.cancel();
  if (signals) signals->cancel(ignored);
  auto all = connections;
  for (auto& [id, c] : all) c->finish();
}

// ---------------------------------------------------------------------------------------------

Server::Server(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Server::~Server() { shutdown(); }

ServerCounters Server::counters_of(const Impl& i) {
  const auto& a = i.counts;
  ServerCounters c;
  c.connections_total = a.connections_total;
  c.connections_open = a.connections_open;
  c.connections_refused = a.connections_refused;
  c.frames_in = a.frames_in;
  c.messages_forwarded = a.messages_forwarded;
  c.rejected_invalid = a.rejected_invalid;
  c.rejected_binary = a.rejected_binary;
  c.rejected_too_big = a.rejected_too_big;
  c.rejected_rate = a.rejected_rate;
  c.rejected_watch_only = a.rejected_watch_only;
  c.rejected_ending = a.rejected_ending;
  c.rejected_busy = a.rejected_busy;
  c.closed_bad_frames = a.closed_bad_frames;
  c.closed_too_slow = a.closed_too_slow;
  c.closed_too_big = a.closed_too_big;
  c.messages_out = a.messages_out;
  c.state_frames_sent = a.state_frames_sent;
  c.state_frames_skipped = a.state_frames_skipped;
  c.http_requests = a.http_requests;
  c.http_not_found = a.http_not_found;
  c.http_bad = a.http_bad;
  return c;
}

core::Result<std::unique_ptr<Server>> Server::start(
    const config::Scenario& scenario, ServerOptions options,
    std::shared_ptr<const sim::PublishedWorld> world) {
  auto fail = [](std::string m) { return core::Failure{core::Error{std::move(m)}}; };
  if (!is_loopback(options.host) && options.token.empty()) {
    return fail("listening on " + options.host +
                " (not a loopback address) needs a token: give --token");
  }
  if (options.token.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                      "0123456789-._~") != std::string::npos) {
    return fail(
        "the token may have letters, digits and - . _ ~ only (it goes into a URL as it is)");
  }
  const std::filesystem::path root(options.web_root);
  if (!options.require_page) {
    // The protocol only.
  } else if (!std::filesystem::exists(root / "index.html")) {
    return fail("the page is not at " + (root / "index.html").string() +
                ": give --web-root the folder of index.html");
  }
  if (options.require_page &&
      !std::filesystem::exists(root / "node_modules" / "three" / "build" / "three.module.js")) {
    return fail("three.js is not installed under " + (root / "node_modules").string() +
                ": run scripts/install-web (make build does)");
  }
  auto impl = std::make_unique<Impl>(scenario, std::move(options), std::move(world));
  beast::error_code ec;
  const auto address = impl->options.host == "localhost"
                           ? asio::ip::make_address("127.0.0.1", ec)
                           : asio::ip::make_address(impl->options.host, ec);
  if (ec) return fail("'" + impl->options.host + "' is not an IP address: " + ec.message());
  const tcp::endpoint endpoint(address, impl->options.port);
  impl->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl->acceptor.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) impl->acceptor.bind(endpoint, ec);
  if (!ec) impl->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    return fail(fmt::format("cannot listen on {}:{}: {}", impl->options.host, impl->options.port,
                            ec.message()));
  }
  impl->port = impl->acceptor.local_endpoint().port();
  if (impl->options.handle_signals) {
    impl->signals.emplace(impl->ioc, SIGINT, SIGTERM);
    impl->signals->async_wait([i = impl.get()](beast::error_code e, int) {
      if (!e) i->on_signal();
    });
  }
  impl->accept();
  impl->tick();
  impl->thread = std::thread([i = impl.get()] { i->ioc.run(); });
  return std::unique_ptr<Server>(new Server(std::move(impl)));
}

std::uint16_t Server::port() const { return impl_->port; }

std::string Server::url() const {
  const auto& h = impl_->options.host;
  const std::string host = h.find(':') != std::string::npos ? "[" + h + "]" : h;
  std::string u = fmt::format("http://{}:{}/", host, impl_->port);
  if (!impl_->options.token.empty()) u += "?token=" + impl_->options.token;
  return u;
}

std::optional<Server::Item> Server::next() {
  std::unique_lock lock(impl_->mu);
  impl_->cv.wait(lock, [&] { return !impl_->inbox.empty() || impl_->input_closed; });
  if (impl_->inbox.empty()) return std::nullopt;
  auto item = std::move(impl_->inbox.front());
  impl_->inbox.pop_front();
  return item;
}

void Server::send(const nlohmann::json& message) {
  if (impl_->shut) return;
  std::optional<std::uint64_t> to;
  bool scene = false;
  const nlohmann::json* out = &message;
  nlohmann::json copy;
  if (const auto it = message.find("ref"); it != message.end() && it->is_string()) {
    if (auto tagged = untag_ref(it->get<std::string>())) {
      copy = message;
      if (tagged->second.empty()) {
        copy.erase("ref");
      } else {
        copy["ref"] = tagged->second;
      }
      out = &copy;
      const auto type = message.value("type", "");
      if (type == "welcome" || type == "scene" || type == "error") to = tagged->first;
      scene = type == "welcome" || type == "scene";
    }
  }
  auto text = std::make_shared<const std::string>(
      out->dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  asio::post(impl_->ioc, [i = impl_.get(), to, text, scene] {
    if (to) {
      i->unicast(*to, text, scene);
    } else {
      i->broadcast(text);
    }
  });
}

void Server::close_input() { impl_->close_input(); }

bool Server::input_closed() const { return impl_->input_closed; }

void Server::shutdown() {
  if (impl_->shut.exchange(true)) return;
  // Every connection writes what it has queued, then closes; two seconds at most.
  asio::post(impl_->ioc, [i = impl_.get()] { i->stop_all(); });
  for (int i = 0; i < 100 && impl_->counts.connections_open > 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  impl_->close_input();
  impl_->ioc.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

ServerCounters Server::counters() const { return counters_of(*impl_); }

}  // namespace mrs::serve
