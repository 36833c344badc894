#include "mrs/serve/server.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "http_connection.hpp"
#include "server_impl.hpp"
#include "websocket_connection.hpp"

namespace mrs::serve {

bool is_loopback(const std::string& host) {
  if (host == "localhost") return true;
  boost::system::error_code ec;
  const auto a = asio::ip::make_address(host, ec);
  return !ec && a.is_loopback();
}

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
  const double now_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  history.emplace_back(now_s, text);
  history_bytes += text->size();
  while (history.size() > kHistoryKept || history_bytes > kHistoryBytes) {
    history_bytes -= history.front().second->size();
    history.pop_front();
  }
  // A copy: a connection closing for being slow leaves the map while we go through it.
  auto all = connections;
  for (auto& [id, c] : all) c->queue(text);
}

std::shared_ptr<const std::string> Server::Impl::history_message() const {
  if (history.empty()) return nullptr;
  // The messages as they were sent, spliced in: no parse and dump of each again. Keys in the
  // order nlohmann::json writes them (sorted), so that "type" comes last as in every message.
  std::string out = fmt::format(R"({{"kept":{},"messages":[)", kHistoryKept);
  out.reserve(history_bytes + history.size() * 40 + 64);
  bool first = true;
  for (const auto& [at_s, text] : history) {
    out += first ? "" : ",";
    first = false;
    out += fmt::format(R"({{"at_unix_s":{:.3f},"message":)", at_s);  // "message" after: sorted
    out += *text;
    out += '}';
  }
  out += R"(],"type":"history"})";
  return std::make_shared<const std::string>(std::move(out));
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
  spdlog::warn("{}", options.interrupted);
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

void Server::send_state(std::string frame) {
  if (impl_->shut) return;
  auto text = std::make_shared<const std::string>(std::move(frame));
  asio::post(impl_->ioc, [i = impl_.get(), text] {
    i->last_frame = text;
    for (auto& [id, c] : i->connections) c->state(text);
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
