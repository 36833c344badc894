#pragma once

// A live session served over WebSocket on a free loopback port, its driver on a thread of its
// own: what `mrs serve` does, for the server's tests and bench_serve.

#include <future>
#include <memory>
#include <string>
#include <thread>

#include "mrs/config/scenario.hpp"
#include "mrs/serve/server.hpp"
#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"

namespace mrs::test {

class ServedSession {
 public:
  ServedSession(const config::Scenario& scenario, serve::ServerOptions so,
                session::RunOptions ro = {})
      : world_(std::make_shared<sim::PublishedWorld>()) {
    so.host = "127.0.0.1";
    so.port = 0;
    so.require_page = false;
    auto s = serve::Server::start(scenario, std::move(so), world_);
    if (!s) {
      error_ = s.error().message;
      return;
    }
    server_ = std::move(*s);
    ro.live = server_.get();
    ro.world = world_;
    ro.output = [srv = server_.get()](const nlohmann::json& j) { srv->send(j); };
    done_ = std::async(std::launch::async, [&scenario, ro] { return session::run(scenario, ro); });
  }
  ~ServedSession() {
    if (server_) {
      server_->close_input();
      if (done_.valid()) done_.wait();
      server_->shutdown();
    }
  }
  ServedSession(const ServedSession&) = delete;
  ServedSession& operator=(const ServedSession&) = delete;

  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] serve::Server& server() { return *server_; }
  [[nodiscard]] std::uint16_t port() const { return server_->port(); }

  /// Ends the operators' input and waits for the session to finish the work in hand.
  core::Result<session::RunResult> finish() {
    server_->close_input();
    auto r = done_.get();
    if (r) server_->send(session::end_message(*r));
    return r;
  }

 private:
  std::shared_ptr<sim::PublishedWorld> world_;
  std::unique_ptr<serve::Server> server_;
  std::future<core::Result<session::RunResult>> done_;
  std::string error_;
};

}  // namespace mrs::test
