#include "mrs/dds/proxy.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <utility>

namespace mrs::dds {

DriverProxy::DriverProxy(std::string robot, std::shared_ptr<SessionLink> link,
                         actors::Sink<DriverLiveliness> session)
    : robot_(std::move(robot)), link_(std::move(link)), session_(std::move(session)) {}

void DriverProxy::on_start() {
  auto me = self();
  link_->attach(
      robot_, SessionLink::Handlers{[me](sim::DriveReport r) { me.send(FromDriver{std::move(r)}); },
                                    [me, robot = robot_](bool alive, std::string why) {
                                      me.send(DriverLiveliness{robot, alive, std::move(why)});
                                    }});
}

void DriverProxy::on(ConnectTwin c) { sim_ = std::move(c.sim); }

void DriverProxy::on(sim::ToDriver m) {
  if (auto* step = std::get_if<sim::DriveStep>(&m)) {
    if (!alive_) {
      // Nobody would answer: the step fails here, now.
      if (sim_) {
        sim_->send(sim::DriveReport{robot_, step->id, sim::DriveReport::Status::kFailed,
                                    step->start_s, step->from,
                                    fmt::format("{} by {}: its driver is not running ({})",
                                                to_string(step->primitive.kind), robot_, gone_)});
      }
      return;
    }
  }
  link_->send(m);
}

void DriverProxy::on(FromDriver f) {
  if (sim_) sim_->send(std::move(f.report));
}

void DriverProxy::on(DriverLiveliness l) {
  if (l.alive == alive_) return;
  alive_ = l.alive;
  if (!alive_) {
    gone_ = l.why;
    spdlog::warn("{}'s driver is gone: {}", robot_, l.why);
  } else {
    spdlog::info("{}'s driver is back", robot_);
  }
  session_.send(std::move(l));
}

}  // namespace mrs::dds
