#include "mrs/dds/driver.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string_view>
#include <utility>

namespace mrs::dds {

double Controller::known_s() const { return std::numeric_limits<double>::infinity(); }

// ---- SimulatedController

SimulatedController::SimulatedController(std::shared_ptr<const sim::RobotModel> model)
    : model_(std::move(model)),
      at_(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model_->dof()))) {}

core::Status check_step(const sim::RobotModel& model, const sim::DriveStep& step) {
  const auto dof = static_cast<Eigen::Index>(model.dof());
  if (step.from.size() != dof) {
    return core::Failure{
        core::Error{fmt::format("the step starts from {} joint values; {} has {} joints",
                                step.from.size(), model.name(), dof)}};
  }
  if (step.primitive.kind != core::StepKind::kMoveTo) return core::ok();
  if (step.goal.size() != dof) {
    return core::Failure{core::Error{fmt::format("the move's goal has {} joint values; {} has {}",
                                                 step.goal.size(), model.name(), dof)}};
  }
  for (Eigen::Index j = 0; j < dof; ++j) {
    const auto& limit = model.joints()[static_cast<std::size_t>(j)];
    if (step.goal[j] < limit.lower - 1e-9 || step.goal[j] > limit.upper + 1e-9) {
      return core::Failure{core::Error{fmt::format(
          "the move's goal puts joint {} at {:.4f}, outside its limits [{:.4f}, {:.4f}]",
          limit.name, step.goal[j], limit.lower, limit.upper)}};
    }
  }
  return core::ok();
}

core::Result<double> SimulatedController::begin(const sim::DriveStep& step) {
  if (auto ok = check_step(*model_, step); !ok) return core::Failure{ok.error()};
  motion_.reset();
  at_ = step.from;
  duration_s_ = 0;
  switch (step.primitive.kind) {
    case core::StepKind::kMoveTo: {
      motion_.emplace(step.from, step.goal, *model_);
      duration_s_ = motion_->duration_s();
      return duration_s_;
    }
    case core::StepKind::kGrasp:
    case core::StepKind::kRelease:
      return 0.0;
    case core::StepKind::kHold:
    case core::StepKind::kWeld:
      duration_s_ = std::max(0.0, step.primitive.duration_s);
      return duration_s_;
  }
  return core::Failure{core::Error{"unknown primitive"}};
}

Eigen::VectorXd SimulatedController::joints_at(double t_s) const {
  return motion_ ? motion_->at(t_s) : at_;
}

std::optional<Controller::Ending> SimulatedController::ending() const {
  return Ending{duration_s_, false, ""};
}

void SimulatedController::stop(const Eigen::VectorXd& joints) {
  motion_.reset();
  if (joints.size() == at_.size()) at_ = joints;
}

// ---- RobotDriver

RobotDriver::RobotDriver(std::string robot, std::vector<std::string> joint_names,
                         Controller& controller, DriverLink& link, double rate_hz)
    : robot_(std::move(robot)),
      names_(std::move(joint_names)),
      controller_(controller),
      link_(link),
      period_s_(1.0 / (rate_hz > 0 ? rate_hz : 100.0)) {}

void RobotDriver::reset() {
  current_.reset();
  clock_s_ = 0;
  last_id_ = 0;
}

void RobotDriver::start_at(const Eigen::VectorXd& joints) {
  state_s_ = 0;
  state_ = joints;
}

void RobotDriver::on(const sim::DriveStep& step) {
  last_id_ = step.id;
  current_.reset();
  auto took = controller_.begin(step);
  if (!took) {
    report(sim::DriveReport::Status::kFailed, step.start_s, step.from,
           fmt::format("{} by {}: the driver refused it: {}", to_string(step.primitive.kind),
                       robot_, took.error().message));
    return;
  }
  current_ = Current{step, step.start_s};
  report_until_clock();
}

void RobotDriver::on(const sim::DriveStop& stop) {
  if (stop.id != last_id_) return;  // not the step it last began
  current_.reset();
  controller_.stop(stop.joints);
  state_s_ = stop.at_s;
  state_ = stop.joints;
  link_.joint_state(stop.at_s, names_, stop.joints);
}

void RobotDriver::republish_state() {
  if (state_.size() > 0) link_.joint_state(state_s_, names_, state_);
}

void RobotDriver::on(const sim::DriveClock& clock) {
  if (clock.until_s <= clock_s_) return;
  clock_s_ = clock.until_s;
  report_until_clock();
}

void RobotDriver::report_until_clock() {
  if (!current_) return;
  Current& c = *current_;
  const double start = c.step.start_s;
  const auto ending = controller_.ending();
  // The simulation's tolerance: a step ends at the clock it ends within a nanosecond of.
  const double end_s = ending ? start + ending->at_s : 0;
  const bool ends = ending && (end_s <= start || end_s <= clock_s_ + 1e-9);
  // No further than the clock, nor than the controller knows where the arm is.
  const double until = ends ? end_s : std::min(clock_s_, start + controller_.known_s());
  // On the rate's grid of simulated time, then at the clock (or the end).
  for (auto k = static_cast<std::int64_t>(std::floor(c.reported_s / period_s_ + 1e-9)) + 1;; ++k) {
    const double t = static_cast<double>(k) * period_s_;
    if (t >= until - 1e-9) break;
    report(sim::DriveReport::Status::kRunning, t, controller_.joints_at(t - start));
    c.reported_s = t;
  }
  if (ends) {
    const Eigen::VectorXd q = controller_.joints_at(end_s - start);
    const auto kind = c.step.primitive.kind;
    current_.reset();
    if (ending->failed) {
      report(sim::DriveReport::Status::kFailed, end_s, q,
             fmt::format("{} by {}: {}", to_string(kind), robot_, ending->reason));
      return;
    }
    ++steps_done_;
    report(sim::DriveReport::Status::kDone, end_s, q);
    return;
  }
  if (until > c.reported_s + 1e-9) {
    report(sim::DriveReport::Status::kRunning, until, controller_.joints_at(until - start));
    c.reported_s = until;
  }
}

void RobotDriver::report(sim::DriveReport::Status status, double stamp_s, const Eigen::VectorXd& q,
                         std::string reason) {
  state_s_ = stamp_s;
  state_ = q;
  link_.joint_state(stamp_s, names_, q);  // first: a link learns the joints' names from it
  link_.report(sim::DriveReport{robot_, last_id_, status, stamp_s, q, std::move(reason)});
}

}  // namespace mrs::dds

namespace mrs::dds {

std::vector<std::string> joint_names(const sim::RobotModel& model, const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& j : model.joints()) out.push_back(prefix + j.name);
  return out;
}

std::string joint_prefix(const std::string& pattern, const std::string& robot) {
  static constexpr std::string_view kRobot = "{robot}";
  std::string out;
  std::size_t from = 0;
  for (auto at = pattern.find(kRobot); at != std::string::npos; at = pattern.find(kRobot, from)) {
    out.append(pattern, from, at - from);
    out += robot;
    from = at + kRobot.size();
  }
  out.append(pattern, from);
  return out;
}

DriverActor::DriverActor(std::string robot, std::shared_ptr<const sim::RobotModel> model,
                         std::shared_ptr<DriverLink> link, double rate_hz)
    : link_(std::move(link)),
      controller_(model),
      driver_(std::move(robot), joint_names(*model), controller_, *link_, rate_hz) {}

void DriverActor::on_start() {
  auto me = self();
  link_->attach(DriverLink::Handlers{[me](sim::DriveStep s) { me.send(std::move(s)); },
                                     [me](sim::DriveStop s) { me.send(std::move(s)); },
                                     [me](sim::DriveClock c) { me.send(c); }, nullptr});
}

}  // namespace mrs::dds
