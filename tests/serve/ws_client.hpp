#pragma once

// A WebSocket client of `mrs serve` for tests and benchmarks: Beast on an io_context thread of
// its own (every read and write on that thread), messages handed over in a queue; state frames
// are counted (and their arrival times kept on request) rather than queued.

#include <sys/resource.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <thread>

namespace mrs::test {

class WsClient {
 public:
  using Clock = std::chrono::steady_clock;
  /// Called on the client's thread for every message (state frames too), as it arrives, with
  /// its text. A tapped client parses nothing: its queue has {"type": ...} of each message.
  using Tap = std::function<void(std::string_view, Clock::time_point)>;

  /// `background`: the client's thread runs at the lowest priority (nice 19), a stand-in for a
  /// browser on a machine of its own that takes only what the cell leaves of the cores.
  explicit WsClient(std::uint16_t port, const std::string& token = "", Tap tap = {},
                    bool background = false)
      : ws_(ioc_), tap_(std::move(tap)) {
    namespace asio = boost::asio;
    asio::ip::tcp::resolver resolver(ioc_);
    boost::system::error_code ec;
    asio::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)), ec);
    if (!ec) ws_.next_layer().set_option(asio::ip::tcp::no_delay(true), ec);
    if (!ec) {
      ws_.handshake("127.0.0.1:" + std::to_string(port),
                    token.empty() ? "/ws" : "/ws?token=" + token, ec);
    }
    if (ec) {
      error_ = ec.message();
      return;
    }
    open_ = true;
    read();
    thread_ = std::thread([this, background] {
      // Linux: a thread's nice value is its own.
      if (background) (void)setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 19);
      ioc_.run();
    });
  }
  ~WsClient() {
    close();
    if (thread_.joinable()) thread_.join();
  }
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  [[nodiscard]] bool connected() const { return open_; }
  [[nodiscard]] const std::string& error() const { return error_; }

  void send(const std::string& text, bool binary = false) {
    boost::asio::post(ioc_, [this, text, binary] {
      out_.emplace_back(text, binary);
      if (out_.size() == 1) write();
    });
  }
  void send(const nlohmann::json& j) { send(j.dump()); }

  /// The next message that is not a state frame, waiting at most `timeout`.
  std::optional<nlohmann::json> next(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mu_);
    if (!cv_.wait_for(lock, timeout, [&] { return !messages_.empty() || closed_; }))
      return std::nullopt;
    if (messages_.empty()) return std::nullopt;
    auto j = std::move(messages_.front());
    messages_.pop_front();
    return j;
  }
  /// Skips messages until one for which `pred` holds (returned), or the timeout.
  template <typename Pred>
  std::optional<nlohmann::json> wait_for(Pred pred, std::chrono::milliseconds timeout) {
    const auto until = Clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
      if (left.count() <= 0) return std::nullopt;
      auto m = next(left);
      if (!m) return std::nullopt;
      if (pred(*m)) return m;
    }
  }
  std::optional<nlohmann::json> wait_type(const std::string& type,
                                          std::chrono::milliseconds timeout) {
    return wait_for([&](const nlohmann::json& j) { return j.value("type", "") == type; }, timeout);
  }

  /// The value of the last "type" key (the message's own: keys are in order, nested objects
  /// come before it).
  static std::string type_of(std::string_view text) {
    constexpr std::string_view kType = R"("type":")";
    const auto at = text.rfind(kType);
    if (at == std::string_view::npos) return "";
    const auto from = at + kType.size();
    return std::string(text.substr(from, text.find('"', from) - from));
  }

  [[nodiscard]] std::uint64_t states() const { return states_; }
  /// Closed by the server (or the network): with the close code the server gave.
  [[nodiscard]] bool closed() const {
    std::lock_guard lock(mu_);
    return closed_;
  }
  [[nodiscard]] int close_code() const {
    std::lock_guard lock(mu_);
    return close_code_;
  }
  bool wait_closed(std::chrono::milliseconds timeout) {
    std::unique_lock lock(mu_);
    return cv_.wait_for(lock, timeout, [&] { return closed_; });
  }

  void close() {
    if (!open_.exchange(false)) return;
    boost::asio::post(ioc_, [this] {
      ws_.async_close(boost::beast::websocket::close_code::normal,
                      [this](boost::system::error_code) {
                        boost::system::error_code ignored;
                        ws_.next_layer().close(ignored);
                      });
    });
  }

 private:
  void read() {
    ws_.async_read(in_, [this](boost::system::error_code ec, std::size_t) {
      const auto at = Clock::now();
      if (ec) {
        std::lock_guard lock(mu_);
        closed_ = true;
        close_code_ = ws_.reason().code;
        cv_.notify_all();
        return;
      }
      auto text = boost::beast::buffers_to_string(in_.data());
      in_.consume(in_.size());
      // A state frame is known by its end (keys are in order, "type" last) and not parsed: a
      // browser would, on a machine of its own; here many clients share the server's cores.
      constexpr std::string_view kStateEnd = R"("type":"state"})";
      if (tap_) tap_(text, at);
      if (std::string_view(text).ends_with(kStateEnd)) {
        ++states_;
        read();
        return;
      }
      auto j = tap_ ? nlohmann::json{{"type", type_of(text)}}
                    : nlohmann::json::parse(text, nullptr, false);
      {
        std::lock_guard lock(mu_);
        messages_.push_back(std::move(j));
        cv_.notify_all();
      }
      read();
    });
  }
  void write() {
    auto& [text, binary] = out_.front();
    ws_.binary(binary);
    ws_.async_write(boost::asio::buffer(text), [this](boost::system::error_code ec, std::size_t) {
      out_.pop_front();
      if (!ec && !out_.empty()) write();
    });
  }

  boost::asio::io_context ioc_;
  boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws_;
  boost::beast::flat_buffer in_;
  std::deque<std::pair<std::string, bool>> out_;
  Tap tap_;
  std::thread thread_;
  std::atomic<bool> open_{false};
  std::string error_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<nlohmann::json> messages_;
  std::atomic<std::uint64_t> states_{0};
  bool closed_ = false;
  int close_code_ = 0;
};

}  // namespace mrs::test
