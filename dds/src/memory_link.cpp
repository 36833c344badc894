#include "mrs/dds/memory_link.hpp"

#include <variant>

namespace mrs::dds {

class MemoryBus::Session final : public SessionLink {
 public:
  explicit Session(std::shared_ptr<MemoryBus> bus) : bus_(std::move(bus)) {}
  void attach(const std::string& robot, Handlers handlers) override {
    std::lock_guard lock(bus_->mu_);
    bus_->robots_[robot].session = std::move(handlers);
  }
  void send(const sim::ToDriver& message) override {
    std::vector<DriverLink::Handlers> to;
    {
      std::lock_guard lock(bus_->mu_);
      if (const auto* c = std::get_if<sim::DriveClock>(&message)) {
        if (c->until_s <= bus_->clock_s_) return;
        bus_->clock_s_ = c->until_s;
        ++bus_->counts_.clocks;
        for (const auto& [id, r] : bus_->robots_) {
          if (r.alive && r.driver.clock) to.push_back(r.driver);
        }
      } else {
        const std::string& robot = std::holds_alternative<sim::DriveStep>(message)
                                       ? std::get<sim::DriveStep>(message).robot
                                       : std::get<sim::DriveStop>(message).robot;
        auto it = bus_->robots_.find(robot);
        if (it == bus_->robots_.end() || !it->second.alive) return;
        to.push_back(it->second.driver);
        if (const auto* s = std::get_if<sim::DriveStep>(&message)) {
          ++it->second.steps;
          it->second.step_start_s = s->start_s;
        }
        ++(std::holds_alternative<sim::DriveStep>(message) ? bus_->counts_.steps
                                                           : bus_->counts_.stops);
      }
    }
    for (const auto& h : to) {
      if (const auto* s = std::get_if<sim::DriveStep>(&message)) {
        if (h.step) h.step(*s);
      } else if (const auto* st = std::get_if<sim::DriveStop>(&message)) {
        if (h.stop) h.stop(*st);
      } else if (h.clock) {
        h.clock(std::get<sim::DriveClock>(message));
      }
    }
  }
  std::vector<std::string> wait_for(const std::vector<std::string>& robots,
                                    std::chrono::milliseconds /*timeout*/) override {
    std::lock_guard lock(bus_->mu_);
    std::vector<std::string> missing;
    for (const auto& r : robots) {
      auto it = bus_->robots_.find(r);
      if (it == bus_->robots_.end() || !it->second.alive) missing.push_back(r);
    }
    return missing;
  }

 private:
  std::shared_ptr<MemoryBus> bus_;
};

class MemoryBus::Driver final : public DriverLink {
 public:
  Driver(std::shared_ptr<MemoryBus> bus, std::string robot)
      : bus_(std::move(bus)), robot_(std::move(robot)) {}
  void attach(Handlers handlers) override {
    DriveClockHandler late;
    double clock = 0;
    {
      std::lock_guard lock(bus_->mu_);
      bus_->robots_[robot_].driver = std::move(handlers);
      late = bus_->robots_[robot_].driver.clock;
      clock = bus_->clock_s_;
    }
    // The clock's last value, as a late reader of DDS's `rt/clock` gets it.
    if (late && clock > 0) late(sim::DriveClock{clock});
  }
  void report(const sim::DriveReport& report) override {
    std::function<void(sim::DriveReport)> to;
    std::function<void(bool, std::string)> died;
    {
      std::lock_guard lock(bus_->mu_);
      auto& r = bus_->robots_[robot_];
      if (!r.alive) return;
      if (r.die_in != 0 && r.steps == r.die_in &&
          report.stamp_s >= r.step_start_s + r.die_after_s - 1e-9) {
        r.alive = false;
        r.die_in = 0;
        died = r.session.liveliness;
      } else {
        ++bus_->counts_.reports;
        to = r.session.report;
      }
    }
    if (died) died(false, robot_ + "'s driver lost its liveliness (killed in a test)");
    if (to) to(report);
  }
  void joint_state(double /*stamp_s*/, const std::vector<std::string>& /*names*/,
                   const Eigen::VectorXd& /*positions*/) override {
    std::lock_guard lock(bus_->mu_);
    if (bus_->robots_[robot_].alive) ++bus_->counts_.joint_states;
  }

 private:
  using DriveClockHandler = std::function<void(sim::DriveClock)>;
  std::shared_ptr<MemoryBus> bus_;
  std::string robot_;
};

std::shared_ptr<SessionLink> MemoryBus::session() {
  return std::make_shared<Session>(shared_from_this());
}

std::shared_ptr<DriverLink> MemoryBus::driver(const std::string& robot) {
  {
    std::lock_guard lock(mu_);
    robots_[robot].alive = true;
  }
  return std::make_shared<Driver>(shared_from_this(), robot);
}

void MemoryBus::set_alive(const std::string& robot, bool alive, const std::string& why) {
  std::function<void(bool, std::string)> to;
  DriverLink::Handlers driver;
  double clock = 0;
  {
    std::lock_guard lock(mu_);
    auto& r = robots_[robot];
    if (r.alive == alive) return;
    r.alive = alive;
    to = r.session.liveliness;
    driver = r.driver;
    clock = clock_s_;
  }
  if (to) to(alive, alive ? "" : (why.empty() ? robot + "'s driver stopped" : why));
  if (alive && driver.clock && clock > 0) driver.clock(sim::DriveClock{clock});
}

void MemoryBus::kill_during(const std::string& robot, std::uint64_t nth, double after_s) {
  std::lock_guard lock(mu_);
  auto& r = robots_[robot];
  r.die_in = nth;
  r.die_after_s = after_s;
}

MemoryBus::Counts MemoryBus::counts() const {
  std::lock_guard lock(mu_);
  return counts_;
}

}  // namespace mrs::dds
