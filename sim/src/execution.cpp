#include "mrs/sim/execution.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "mrs/sim/world_model.hpp"

namespace mrs::sim {
namespace {

constexpr double kDefaultJointSpeed = 1.0;  // rad/s or m/s, when the URDF gives no limit
// A planned configuration is used when it puts the tool this close to the target (the planner
// solves a pose quantized to 0.5 mm and about 0.001 per quaternion component).
constexpr double kPlannedPoseToleranceM = 0.001;
constexpr double kPlannedPoseToleranceRad = 0.01;

/// The pose of a box centred at `centre` in the frame `frame`: at its centre, turned as `frame`.
Eigen::Isometry3d box_pose(const Eigen::Isometry3d& frame, const Eigen::Vector3d& centre) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = frame.linear();
  out.translation() = frame * centre;
  return out;
}

}  // namespace

// ---- Motion

Motion::Motion(Eigen::VectorXd from, Eigen::VectorXd to, const RobotModel& model)
    : from_(std::move(from)), to_(std::move(to)) {
  // Cubic time scaling s(t) = 3 (t/T)^2 - 2 (t/T)^3 peaks at 1.5 / T: the slowest joint sets T.
  for (std::size_t i = 0; i < model.dof(); ++i) {
    const double v =
        model.joints()[i].max_velocity > 0 ? model.joints()[i].max_velocity : kDefaultJointSpeed;
    const auto k = static_cast<Eigen::Index>(i);
    duration_s_ = std::max(duration_s_, 1.5 * std::abs(to_[k] - from_[k]) / v);
  }
}

Eigen::VectorXd Motion::at(double t_s) const {
  if (duration_s_ <= 0) return to_;
  const double u = std::clamp(t_s / duration_s_, 0.0, 1.0);
  const double s = u * u * (3.0 - 2.0 * u);
  return from_ + s * (to_ - from_);
}

Eigen::VectorXd Motion::velocity_at(double t_s) const {
  if (duration_s_ <= 0) return Eigen::VectorXd::Zero(to_.size());
  const double u = std::clamp(t_s / duration_s_, 0.0, 1.0);
  return (6.0 * u * (1.0 - u) / duration_s_) * (to_ - from_);
}

// ---- SimulationActor

SimulationActor::SimulationActor(std::shared_ptr<Workcell> world, Options options)
    : world_(std::move(world)), options_(std::move(options)), ik_rng_(options_.ik_seed) {
  // A robot the scenario declares unavailable is so until someone says otherwise.
  if (options_.model) {
    for (const auto& r : options_.model->robots) {
      if (!r.available) robot_out_.insert(r.id);
    }
  }
  publish();
}

void SimulationActor::publish() {
  if (options_.publish_to)
    options_.publish_to->publish(std::make_shared<const WorldSnapshot>(*world_, unavailable()));
}

void SimulationActor::continue_advancing() {
  if (!options_.realtime) {
    self().send(Advance{});
    return;
  }
  // Paced: the next turn when the runtime's clock has caught up with simulated time.
  if (!pace_origin_) pace_origin_ = std::pair{now(), world_->time_s()};
  const auto due = pace_origin_->first +
                   std::chrono::duration_cast<actors::Duration>(std::chrono::duration<double>(
                       (world_->time_s() - pace_origin_->second) / options_.speed));
  const auto wait = due > now() ? due - now() : actors::Duration{0};
  after(wait, [this] { self().send(Advance{}); });
}

void SimulationActor::on(ExecutePlan p) {
  if (p.ends_planning) gate_.add(Pause::kPlanning, -1);
  const auto robots = world_->robots();
  const auto known = [&](const core::RobotId& r) {
    return std::find(robots.begin(), robots.end(), r.str()) != robots.end();
  };
  if (auto ended = schedule_.add(p.id, std::move(p.steps), known)) {
    // Refused or empty: time stands still until the sender has read it, as after any plan.
    // (Not through reading_: a refused id may be a plan under way, whose own report takes its
    // own pause.)
    if (p.report_pause) gate_.add(Pause::kReportUnread, 1);
    options_.reports.send(std::move(*ended));
  } else {
    if (p.report_pause) reading_.insert(p.id);
    start_ready(p.id);
    settle();
  }
  publish();
  resume();
}

void SimulationActor::on(Interrupt i) {
  if (auto r = schedule_.interrupt(i.plan)) report(std::move(*r));
  resume();
}

void SimulationActor::start_ready(std::uint64_t plan) {
  for (const auto& s : schedule_.take_ready(plan))
    start(s.step->robot.str(), s.step->primitive, Scheduled{plan, s.step->id.str()});
}

void SimulationActor::deliver(const std::string& robot, Requester& to, StepOutcome out) {
  if (auto* promise = std::get_if<actors::Promise<StepOutcome>>(&to)) {
    promise->deliver(std::move(out));
    return;
  }
  auto& s = std::get<Scheduled>(to);
  outcomes_.push_back(StepDone{s.step, robot, std::move(out), s.plan});
}

void SimulationActor::settle() {
  // An outcome releases the steps that wait for it at once: they start at this simulated time.
  while (!outcomes_.empty()) {
    StepDone d = std::move(outcomes_.front());
    outcomes_.pop_front();
    options_.progress.send(d);
    if (auto r = schedule_.ended(d)) {
      report(std::move(*r));
      continue;
    }
    start_ready(d.plan);
  }
}

void SimulationActor::report(ExecutionReport r) {
  // The reader acts on the report before time goes on (a repair, the next task, a request).
  if (reading_.erase(r.plan)) gate_.add(Pause::kReportUnread, 1);
  options_.reports.send(std::move(r));
}

void SimulationActor::on(Perform p, actors::Promise<StepOutcome> done) {
  start(p.robot, p.primitive, std::move(done));
  publish();
  resume();
}

void SimulationActor::on(Gate g) {
  for (std::size_t i = 0; i < kPauseReasons; ++i) gate_.add(static_cast<Pause>(i), g.delta[i]);
  resume();
}

void SimulationActor::resume() {
  const bool more = !active_.empty() || world_->time_s() < horizon_ - 1e-9;
  if (more && !advancing_ && may_advance()) {
    // The turn says whether the world still waits for a driver.
    advancing_ = true;
    self().send(Advance{});
  } else if (!advancing_) {
    wait_for_drivers(false);  // it waits for something else, or for nothing
  }
}

void SimulationActor::on(RunUntil r) {
  horizon_ = r.time_s;
  resume();
}

void SimulationActor::on(SetWireframe w) {
  if (!world_->has_object(w.object)) return;
  // The runner gives where the object's box is; a composite's body origin is its centre of mass.
  Eigen::Isometry3d wire = world_->wireframe_pose(w.object);
  if (w.orientation) wire.linear() = *w.orientation;
  wire.translation() = w.position - wire.linear() * world_->bounding_box(w.object).center;
  world_->set_wireframe_pose(w.object, wire);
  directed_.insert(w.object);
  publish();
}

WireframeOf::Reply SimulationActor::on(WireframeOf w) const {
  if (!world_->has_object(w.object))
    return core::Failure{core::Error{"the workcell has no object '" + w.object + "'"}};
  return box_pose(world_->wireframe_pose(w.object), world_->bounding_box(w.object).center);
}

Drag::Reply SimulationActor::on(Drag d) {
  if (!world_->has_object(d.object))
    return core::Failure{core::Error{"the workcell has no object '" + d.object + "'"}};
  if (d.yaw_rad && !std::isfinite(*d.yaw_rad))
    return core::Failure{core::Error{"a wireframe's heading must be a finite angle"}};
  Eigen::Vector3d centre = core::drag_destination(d.point, d.offset);
  std::optional<Eigen::Matrix3d> turned;
  if (d.yaw_rad) turned = core::with_yaw(world_->wireframe_pose(d.object).linear(), *d.yaw_rad);
  if (!d.location.empty()) {
    const auto* loc = options_.model ? options_.model->location(d.location) : nullptr;
    if (!loc)
      return core::Failure{core::Error{"the workcell has no location '" + d.location + "'"}};
    // The wireframe rests on the floor as the solid stands (turned as asked: a turn about the
    // vertical keeps its height).
    Eigen::Matrix3d stands = world_->solid_pose(d.object).linear();
    if (d.yaw_rad) stands = core::with_yaw(stands, *d.yaw_rad);
    centre = core::drag_destination(*loc, d.offset, stands, world_->bounding_box(d.object).size_m);
  }
  on(SetWireframe{d.object, centre, turned});
  return box_pose(world_->wireframe_pose(d.object), world_->bounding_box(d.object).center);
}

Describe::Reply SimulationActor::on(Describe d) {
  if (d.planning) gate_.add(Pause::kPlanning, 1);
  if (!options_.model) return core::WorkcellModel{};
  auto m = describe(*world_, *options_.model, composites_);
  for (auto& r : m.robots) r.available = !unavailable(r.id);
  return m;
}

void SimulationActor::on(InjectFault f) {
  if (!f.robot.empty() && f.after_steps > 0) lose_after_[f.robot] = f.after_steps;
  if (!f.slips.empty()) slips_.insert(f.slips);
}

void SimulationActor::on(MoveByHand m) {
  if (!world_->has_object(m.object)) {
    spdlog::warn("t={:.3f} s: {} cannot be moved by hand: it is not in the workcell",
                 world_->time_s(), m.object);
    return;
  }
  for (const auto& r : world_->robots()) {
    if (world_->held_by(r) != m.object) continue;
    (void)world_->release(r);
    const std::string why = fmt::format("{} was taken out of the gripper by hand at t={:.3f} s",
                                        m.object, world_->time_s());
    bool failed = false;
    for (auto it = active_.begin(); it != active_.end();) {
      if (it->robot != r) {
        ++it;
        continue;
      }
      stop_driver(*it);
      finish(*it, false, fmt::format("{} by {}: {}", to_string(it->primitive.kind), r, why));
      it = active_.erase(it);
      failed = true;
    }
    if (!failed) emptied_[r] = why;  // between steps: its next one fails
  }
  Eigen::Isometry3d pose = world_->solid_pose(m.object);
  pose.translation() = m.position - pose.linear() * world_->bounding_box(m.object).center;
  world_->place(m.object, pose);
  spdlog::warn("t={:.3f} s: {} moved by hand to [{:.3f} {:.3f} {:.3f}]", world_->time_s(), m.object,
               m.position.x(), m.position.y(), m.position.z());
  settle();
  publish();
  resume();
}

void SimulationActor::on(SetAvailable a) {
  auto& why = a.driver ? driver_gone_ : robot_out_;
  if (a.available) {
    why.erase(a.robot);
    publish();
    return;
  }
  why.insert(a.robot);
  for (auto it = active_.begin(); it != active_.end();) {
    if (it->robot != a.robot) {
      ++it;
      continue;
    }
    stop_driver(*it);
    finish(*it, false,
           fmt::format("{} by {}: {} became unavailable at t={:.3f} s",
                       to_string(it->primitive.kind), a.robot, a.robot, world_->time_s()));
    it = active_.erase(it);
  }
  settle();
  publish();
  resume();
}

std::optional<Eigen::VectorXd> SimulationActor::move_goal(const std::string& robot,
                                                          const Primitive& prim) {
  const auto& model = world_->model(robot);
  const Eigen::Isometry3d in_base = world_->base(robot).inverse() * prim.target;
  const Eigen::VectorXd& q = world_->joints(robot);
  // The planner's configuration, when it puts the tool where the target says (its collision
  // check was made in it); else a solution from where the arm is.
  if (prim.joints.size() == q.size()) {
    const Eigen::Isometry3d got = model.forward(prim.joints);
    const double dp = (got.translation() - in_base.translation()).norm();
    const double da = Eigen::AngleAxisd(got.linear().transpose() * in_base.linear()).angle();
    bool inside = true;
    for (std::size_t j = 0; j < model.dof(); ++j) {
      const auto& limit = model.joints()[j];
      const double v = prim.joints[static_cast<Eigen::Index>(j)];
      inside = inside && v >= limit.lower - 1e-9 && v <= limit.upper + 1e-9;
    }
    if (inside && dp <= kPlannedPoseToleranceM && da <= kPlannedPoseToleranceRad)
      return prim.joints;
  }
  return model.inverse(in_base, q, ik_rng_);
}

std::optional<std::string> SimulationActor::refusal(const std::string& robot,
                                                    const Primitive& prim) {
  if (unavailable(robot)) return robot + " is unavailable";
  if (auto e = emptied_.find(robot); e != emptied_.end()) {
    // Its part was taken by hand between steps: the next step fails if it counts on holding
    // it (a plan made before); one that does not (a plan made since) goes ahead.
    const std::string why = e->second;
    emptied_.erase(e);
    const bool counts_on_it = (prim.kind == StepKind::kMoveTo && !prim.object.empty()) ||
                              prim.kind == StepKind::kRelease || prim.kind == StepKind::kHold;
    if (counts_on_it && !world_->held_by(robot)) return why;
  }
  return std::nullopt;
}

void SimulationActor::start(const std::string& robot, const Primitive& prim, Requester done) {
  const double now = world_->time_s();
  const auto reply = [&](bool ok, std::string reason) {
    if (ok) completed(robot);
    deliver(robot, done, StepOutcome{ok, std::move(reason), now, now});
  };
  const std::string what = std::string(to_string(prim.kind)) + " by " + robot;
  const auto driver = options_.drivers.find(robot);
  // A driver performs it: the twin waits for its reports (DriveReport).
  const auto drive = [&](Eigen::VectorXd goal) {
    const std::uint64_t id = ++drive_ids_;
    const Eigen::VectorXd& from = world_->joints(robot);
    driver->second.send(DriveStep{id, robot, prim, now, from, std::move(goal)});
    Active a{robot,          prim, std::nullopt, now, std::numeric_limits<double>::infinity(),
             std::move(done)};
    a.drive = id;
    a.reported.emplace_back(now, from);
    active_.push_back(std::move(a));
  };
  const bool remote = driver != options_.drivers.end();
  if (auto why = refusal(robot, prim)) {
    reply(false, what + ": " + *why);
    return;
  }
  try {
    switch (prim.kind) {
      case StepKind::kMoveTo: {
        auto goal = move_goal(robot, prim);
        if (!goal) {
          reply(false, what + ": no inverse kinematics solution for the target (unreachable)");
          return;
        }
        if (remote) {
          drive(std::move(*goal));
          return;
        }
        Motion motion(world_->joints(robot), *goal, world_->model(robot));
        active_.push_back({robot, prim, std::move(motion), now, now, std::move(done)});
        active_.back().end_s = now + active_.back().motion->duration_s();
        return;
      }
      case StepKind::kGrasp: {
        if (slips_.erase(prim.object.str())) {
          reply(false, what + ": " + prim.object.str() + " slipped out of the gripper");
          return;
        }
        [[fallthrough]];
      }
      case StepKind::kRelease: {
        if (remote) {
          drive({});
          return;
        }
        std::optional<Composite> none;
        const auto failed = take_effect(robot, prim, none);
        reply(!failed, failed.value_or(""));
        return;
      }
      case StepKind::kHold:
      case StepKind::kWeld:
        if (prim.kind == StepKind::kWeld &&
            (!world_->has_object(prim.object.str()) || !world_->has_object(prim.other.str()))) {
          reply(false,
                fmt::format("{}: {} and {} must both be there", what, prim.object, prim.other));
          return;
        }
        if (remote) {
          drive({});
          return;
        }
        active_.push_back({robot, prim, std::nullopt, now, now + prim.duration_s, std::move(done)});
        return;
    }
  } catch (const std::invalid_argument& e) {
    reply(false, what + ": " + e.what());
  }
}

void SimulationActor::finish(Active& a, bool ok, std::string reason, std::optional<Composite> made,
                             std::string touched_robot) {
  if (ok) completed(a.robot);
  deliver(a.robot, a.done,
          StepOutcome{ok, std::move(reason), a.start_s, world_->time_s(), std::move(made),
                      std::move(touched_robot)});
}

void SimulationActor::grant_drivers(int steps) {
  // The drivers may run a turn ahead; the world goes on when they have reported. At least the
  // next physics step, which may go past the horizon (as a world with no driver does: it stops
  // at the first step at or past it).
  double until = world_->time_s() + steps * options_.step_s;
  if (std::isfinite(horizon_)) until = std::min(until, horizon_);
  until = std::max(until, world_->time_s() + options_.step_s);
  if (until > granted_s_) {
    granted_s_ = until;
    for (const auto& [robot, sink] : options_.drivers) sink.send(DriveClock{until});
  }
}

void SimulationActor::completed(const std::string& robot) {
  auto it = lose_after_.find(robot);
  if (it == lose_after_.end() || ++completed_[robot] < it->second) return;
  spdlog::warn("fault: {} becomes unavailable after {} completed steps", robot, it->second);
  robot_out_.insert(robot);
  lose_after_.erase(it);
}

void SimulationActor::on(Advance) {
  const bool bounded = std::isfinite(horizon_);
  // Paced: a new origin is taken before the turn's steps, so that they wait their share of
  // the wall clock too (taken after, each new origin let one turn run ahead).
  if (options_.realtime && !pace_origin_) pace_origin_ = std::pair{now(), world_->time_s()};
  // Paced, a turn is at most a 60th of a second of the wall clock: the world is published
  // (and seen moving) at 60 Hz or more.
  const int steps = options_.realtime
                        ? std::clamp(static_cast<int>(options_.speed / (60 * options_.step_s)), 1,
                                     options_.steps_per_turn)
                        : options_.steps_per_turn;
  for (int i = 0; i < steps; ++i) {
    // Stop when nothing moves (and no horizon is ahead), at the horizon, or while the gate is
    // shut (a plan being made, a report unread).
    const bool at_horizon = bounded && world_->time_s() >= horizon_ - 1e-9;
    bool stop = !may_advance() || at_horizon || (active_.empty() && !bounded);
    if (!stop && active_.empty() && !options_.realtime && world_->at_rest()) {
      world_->skip_to(horizon_);  // nothing would change: jump
      stop = true;
    }
    if (stop) {
      advancing_ = false;
      wait_for_drivers(false);
      // Paused at a horizon, or while robots are under way (a report being read, a plan being
      // made), the clock keeps its origin: simulated time keeps tracking the wall
      // clock across the pause (it catches up after it).
      if (!bounded && active_.empty()) pace_origin_.reset();
      publish();
      return;
    }
    if (!drivers_reached(world_->time_s() + options_.step_s)) {
      grant_drivers(steps);
      wait_for_drivers(true);
      advancing_ = false;
      publish();
      return;
    }
    world_->step(options_.step_s);
    const double t = world_->time_s();
    follow_arms(t);
    stop_collided(t);
    finish_completed(t);
    // The steps these outcomes release start now, before the world steps again.
    settle();
    if (options_.publish_to && options_.publish_to->due(t)) publish();
  }
  publish();
  continue_advancing();
}

void SimulationActor::follow_arms(double t) {
  for (auto& a : active_) {
    if (a.motion) {
      world_->set_joints(a.robot, a.motion->at(t - a.start_s));
    } else if (a.drive != 0) {
      // The arm follows its driver's reports, linearly between two of them.
      auto& r = a.reported;
      while (r.size() > 1 && r[1].first <= t + 1e-12) r.pop_front();
      if (a.ended && a.ended->joints.size() > 0 && t + 1e-9 >= a.end_s) {
        world_->set_joints(a.robot, a.ended->joints);
      } else if (r.size() > 1) {
        const double u = (t - r[0].first) / (r[1].first - r[0].first);
        world_->set_joints(a.robot,
                           r[0].second + std::clamp(u, 0.0, 1.0) * (r[1].second - r[0].second));
      } else if (r.size() == 1 && r[0].first > a.start_s) {
        world_->set_joints(a.robot, r[0].second);
      }
    }
  }
}

void SimulationActor::stop_collided(double t) {
  // A moving robot that touches something stops there, and its move fails with the reason.
  for (const auto& c : world_->collisions()) {
    for (auto it = active_.begin(); it != active_.end(); ++it) {
      const bool moving = it->motion || (it->drive != 0 && it->primitive.kind == StepKind::kMoveTo);
      if (it->robot != c.robot || !moving) continue;
      if (it->drive != 0) stop_driver(*it);
      const auto slash = c.other.find('/');  // "robot_x/link_y": another arm
      finish(*it, false,
             fmt::format("move_to by {}: collision of {} with {} at t={:.3f} s", c.robot, c.link,
                         c.other, t),
             std::nullopt, slash == std::string::npos ? "" : c.other.substr(0, slash));
      active_.erase(it);
      break;
    }
  }
}

void SimulationActor::finish_completed(double t) {
  // Completed primitives, in the order they were started (deterministic).
  for (auto it = active_.begin(); it != active_.end();) {
    if (t + 1e-9 < it->end_s) {
      ++it;
      continue;
    }
    if (it->ended && it->ended->status == DriveReport::Status::kFailed) {
      finish(*it, false, it->ended->reason);
    } else {
      std::optional<Composite> made;
      const auto failed = take_effect(it->robot, it->primitive, made);
      finish(*it, !failed, failed.value_or(""), std::move(made));
    }
    it = active_.erase(it);
  }
}

std::optional<std::string> SimulationActor::take_effect(const std::string& robot,
                                                        const Primitive& prim,
                                                        std::optional<Composite>& made) {
  const std::string what = std::string(to_string(prim.kind)) + " by " + robot;
  switch (prim.kind) {
    case StepKind::kGrasp: {
      const auto s = world_->grasp(robot, prim.object.str());
      if (!s) return what + ": " + s.error().message;
      return std::nullopt;
    }
    case StepKind::kRelease: {
      const auto held = world_->held_by(robot);
      const auto s = world_->release(robot);
      if (!s) return what + ": " + s.error().message;
      // An object the operator never directed (an obstacle moved out of the way): its
      // wireframe follows it, so the model shows no intent the operator did not have.
      if (held && !directed_.count(*held))
        world_->set_wireframe_pose(*held, world_->solid_pose(*held));
      return std::nullopt;
    }
    case StepKind::kWeld: {
      const auto& id = prim.composite.str();
      const auto s = world_->weld(prim.object.str(), prim.other.str(), id);
      if (!s) return "weld: " + s.error().message;
      made = Composite{id, world_->parts_of(id)};
      return std::nullopt;
    }
    case StepKind::kMoveTo:
    case StepKind::kHold:
      return std::nullopt;
  }
  return std::nullopt;
}

void SimulationActor::stop_driver(const Active& a) {
  if (a.drive == 0) return;
  if (auto d = options_.drivers.find(a.robot); d != options_.drivers.end())
    d->second.send(DriveStop{a.drive, a.robot, world_->time_s(), world_->joints(a.robot)});
}

bool SimulationActor::drivers_reached(double t_s) const {
  return std::all_of(active_.begin(), active_.end(), [&](const Active& a) {
    return a.drive == 0 || a.ended || a.reported.back().first >= t_s - 1e-9;
  });
}

std::set<std::string> SimulationActor::unavailable() const {
  std::set<std::string> out = robot_out_;
  out.insert(driver_gone_.begin(), driver_gone_.end());
  return out;
}

void SimulationActor::wait_for_drivers(bool waiting) {
  if (options_.waiting_for_drivers) options_.waiting_for_drivers->store(waiting ? 1 : 0);
}

void SimulationActor::on(DriveReport r) {
  const auto it = std::find_if(active_.begin(), active_.end(), [&](const Active& a) {
    return a.drive == r.id && a.robot == r.robot;
  });
  if (it == active_.end()) return;  // a step the twin has ended already
  if (r.status == DriveReport::Status::kRunning) {
    if (r.stamp_s > it->reported.back().first) it->reported.emplace_back(r.stamp_s, r.joints);
  } else {
    it->end_s = std::max(r.stamp_s, it->start_s);
    // The arm's path runs to where the step ended.
    if (r.joints.size() > 0 && it->end_s > it->reported.back().first)
      it->reported.emplace_back(it->end_s, r.joints);
    it->ended = std::move(r);
    // Instantaneous in the simulation too: a grasp or release takes effect as it is reported,
    // and a failure reported at the start ends the step there.
    const bool now = it->end_s <= world_->time_s() + 1e-9;
    const auto kind = it->primitive.kind;
    if (now && (it->ended->status == DriveReport::Status::kFailed || kind == StepKind::kGrasp ||
                kind == StepKind::kRelease)) {
      if (it->ended->status == DriveReport::Status::kFailed) {
        finish(*it, false, it->ended->reason);
      } else {
        std::optional<Composite> none;
        const auto failed = take_effect(it->robot, it->primitive, none);
        finish(*it, !failed, failed.value_or(""));
      }
      active_.erase(it);
      settle();
      publish();
    }
  }
  resume();
}

ReadCell::Reply SimulationActor::on(ReadCell) const {
  ReadCell::Reply out;
  for (const auto& id : world_->objects()) {
    out.objects.push_back(
        {id, world_->solid_pose(id).translation(), world_->wireframe_pose(id).translation()});
  }
  out.unavailable = unavailable();
  return out;
}

}  // namespace mrs::sim
