#pragma once

// One WebSocket connection of the server: an operator's, or a watcher's (without the token).
// Included by server.cpp only.

#include "server_impl.hpp"

namespace mrs::serve {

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
    // What was said before it opened, so that a page joining late has the log and the steps.
    if (auto h = s_.history_message()) queue(std::move(h));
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

}  // namespace mrs::serve
