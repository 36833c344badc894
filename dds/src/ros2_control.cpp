#include "mrs/dds/ros2_control.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string_view>
#include <utility>

namespace mrs::dds {

// ---- Ros2ControlOptions

std::string Ros2ControlOptions::under_ns(const std::string& name) const {
  if (name.empty() || name.front() == '/') return name;
  return (ns == "/" ? "" : ns) + "/" + name;
}

bool Ros2ControlOptions::valid_name(const std::string& name) {
  // ROS 2's names: tokens of letters, digits and '_', none starting with a digit, joined by '/'.
  if (name.empty() || name.back() == '/') return false;
  std::size_t from = name.front() == '/' ? 1 : 0;
  while (from <= name.size()) {
    const auto to = std::min(name.find('/', from), name.size());
    if (to == from || std::isdigit(static_cast<unsigned char>(name[from]))) return false;
    for (auto k = from; k < to; ++k) {
      const auto c = static_cast<unsigned char>(name[k]);
      if (!std::isalnum(c) && c != '_') return false;
    }
    from = to + 1;
  }
  return true;
}

core::Result<Ros2ControlOptions> Ros2ControlOptions::parse(const std::string& spec,
                                                           const std::string& robot) {
  static constexpr std::string_view kKind = "ros2_control";
  Ros2ControlOptions o;
  o.ns = "/" + robot;
  if (spec.rfind(kKind, 0) != 0 || (spec.size() > kKind.size() && spec[kKind.size()] != ':')) {
    return core::Failure{core::Error{fmt::format(
        "--controller '{}': expected 'sim' or 'ros2_control[:NAMESPACE/CONTROLLER]'", spec)}};
  }
  if (spec.size() == kKind.size()) {
    if (!valid_name(o.ns)) {
      return core::Failure{core::Error{fmt::format(
          "--controller ros2_control: the robot's id '{}' is not a ROS 2 namespace; give one: "
          "ros2_control:/NAMESPACE/CONTROLLER",
          robot)}};
    }
    return o;
  }
  std::string path = spec.substr(kKind.size() + 1);
  if (!path.empty() && path.front() != '/') path.insert(path.begin(), '/');
  if (!valid_name(path)) {
    return core::Failure{core::Error{fmt::format(
        "--controller '{}': '{}' is not a ROS 2 name of a namespace and a controller (tokens of "
        "letters, digits and '_', none starting with a digit, joined by '/', as "
        "/robot_2/joint_trajectory_controller)",
        spec, spec.substr(kKind.size() + 1))}};
  }
  const auto slash = path.rfind('/');
  o.ns = slash == 0 ? "/" : path.substr(0, slash);
  o.controller = path.substr(slash + 1);
  return o;
}

// ---- Ros2ControlController

Ros2ControlController::Ros2ControlController(std::shared_ptr<const sim::RobotModel> model,
                                             std::vector<std::string> joint_names,
                                             Ros2ControlOptions options, Ros2ControlPort& port,
                                             std::function<double()> now)
    : model_(std::move(model)),
      names_(std::move(joint_names)),
      options_(std::move(options)),
      port_(port),
      now_(std::move(now)) {}

JointTrajectory Ros2ControlController::trajectory(const Eigen::VectorXd& from,
                                                  const Eigen::VectorXd& goal) const {
  const sim::Motion motion(from, goal, *model_);
  const double total = motion.duration_s();
  JointTrajectory t;
  t.joint_names = names_;
  const auto values = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  if (total <= 0) {  // nothing to move: the goal, held from the first point's time
    t.points.push_back(TrajectoryPoint{values(goal), std::vector<double>(goal.size(), 0.0),
                                       std::max(options_.point_period_s, 1e-3)});
    return t;
  }
  const auto n = std::max<long>(1, std::lround(std::ceil(total / options_.point_period_s)));
  for (long k = 1; k < n; ++k) {
    const double at = total * static_cast<double>(k) / static_cast<double>(n);
    t.points.push_back(TrajectoryPoint{values(motion.at(at)), values(motion.velocity_at(at)), at});
  }
  t.points.push_back(TrajectoryPoint{values(goal), std::vector<double>(goal.size(), 0.0), total});
  return t;
}

core::Result<double> Ros2ControlController::begin(const sim::DriveStep& step) {
  if (auto ok = check_step(*model_, step); !ok) return core::Failure{ok.error()};
  step_.reset();
  double planned = 0;
  switch (step.primitive.kind) {
    case core::StepKind::kMoveTo: {
      auto t = trajectory(step.from, step.goal);
      planned = t.points.back().time_from_start_s;
      port_.send(t);
      break;
    }
    case core::StepKind::kGrasp:
    case core::StepKind::kRelease:
      if (!options_.gripper.empty()) {
        const bool close = step.primitive.kind == core::StepKind::kGrasp;
        port_.command(options_.under_ns(options_.gripper),
                      close ? options_.gripper_closed : options_.gripper_open);
        planned = std::max(0.0, options_.gripper_s);
      }
      break;
    case core::StepKind::kWeld:
      if (!options_.torch.empty())
        port_.command(options_.under_ns(options_.torch), options_.torch_on);
      planned = std::max(0.0, step.primitive.duration_s);
      break;
    case core::StepKind::kHold:
      planned = std::max(0.0, step.primitive.duration_s);
      break;
  }
  step_ = Step{step, now_(), planned, {}, std::nullopt};
  // A step of no duration but a move's is done at once; a move waits for the joints.
  if (step.primitive.kind != core::StepKind::kMoveTo && planned <= 0) check_end(0);
  return planned;
}

void Ros2ControlController::on_joint_state(const std::vector<std::string>& names,
                                           const std::vector<double>& positions) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(names_.size()));
  for (std::size_t j = 0; j < names_.size(); ++j) {
    const auto at = std::find(names.begin(), names.end(), names_[j]);
    const auto i = static_cast<std::size_t>(at - names.begin());
    if (at == names.end() || i >= positions.size()) {  // not the arm's whole state
      if (ignored_ != names) ignored_ = names;
      ++ignored_count_;
      return;
    }
    q[static_cast<Eigen::Index>(j)] = positions[i];
  }
  measured_ = std::move(q);
  measured_at_ = now_();
  if (!step_ || step_->end) return;
  const double t = std::max(0.0, measured_at_ - step_->began_at);
  step_->states.emplace_back(t, measured_);
  check_end(t);
}

void Ros2ControlController::check_end(double t_s) {
  Step& s = *step_;
  if (s.step.primitive.kind != core::StepKind::kMoveTo) {
    if (t_s + 1e-12 < s.planned_s) return;
    s.end = Ending{s.planned_s, false, ""};
    if (s.step.primitive.kind == core::StepKind::kWeld && !options_.torch.empty())
      port_.command(options_.under_ns(options_.torch), options_.torch_off);
    return;
  }
  // As the joint_trajectory_controller judges its goal: from the trajectory's end on, every
  // joint within the goal tolerance.
  const Eigen::VectorXd error = (measured_ - s.step.goal).cwiseAbs();
  if (t_s + 1e-9 >= s.planned_s && error.maxCoeff() <= options_.goal_tolerance) {
    s.end = Ending{t_s, false, ""};
    return;
  }
  if (t_s <= s.planned_s + options_.goal_time_s) return;
  s.end = Ending{
      t_s, true,
      fmt::format("{} did not bring the arm to its goal by {:.2f} s after the trajectory's end "
                  "({:.2f} s): {}",
                  options_.under_ns(options_.controller), options_.goal_time_s, s.planned_s,
                  off_goal())};
}

std::string Ros2ControlController::off_goal() const {
  std::string out;
  const auto& goal = step_->step.goal;
  for (std::size_t j = 0; j < names_.size(); ++j) {
    const auto k = static_cast<Eigen::Index>(j);
    const double e = measured_[k] - goal[k];
    if (std::abs(e) <= options_.goal_tolerance) continue;
    out += fmt::format("{}{} is at {:.4f}, {:+.4f} from its goal {:.4f} (tolerance {:.4f})",
                       out.empty() ? "" : "; ", names_[j], measured_[k], e, goal[k],
                       options_.goal_tolerance);
  }
  return out;
}

Eigen::VectorXd Ros2ControlController::joints_at(double t_s) const {
  if (!step_) return measured_;
  const auto& states = step_->states;
  const auto after = std::upper_bound(states.begin(), states.end(), t_s + 1e-9,
                                      [](double t, const auto& s) { return t < s.first; });
  if (after == states.begin()) return step_->step.from;
  return std::prev(after)->second;
}

double Ros2ControlController::known_s() const {
  if (!step_ || step_->states.empty()) return 0;
  return step_->states.back().first;
}

std::optional<Controller::Ending> Ros2ControlController::ending() const {
  return step_ ? step_->end : std::nullopt;
}

void Ros2ControlController::stop(const Eigen::VectorXd& joints) {
  const bool torch_on = step_ && step_->step.primitive.kind == core::StepKind::kWeld &&
                        !step_->end && !options_.torch.empty();
  step_.reset();
  // The arm stays where it is: a trajectory of one point there replaces the one under way.
  const Eigen::VectorXd& hold = measured_.size() > 0 ? measured_ : joints;
  if (hold.size() == static_cast<Eigen::Index>(names_.size())) {
    JointTrajectory t;
    t.joint_names = names_;
    t.points.push_back(TrajectoryPoint{std::vector<double>(hold.data(), hold.data() + hold.size()),
                                       std::vector<double>(names_.size(), 0.0),
                                       std::max(options_.point_period_s, 1e-3)});
    port_.send(t);
  }
  if (torch_on) port_.command(options_.under_ns(options_.torch), options_.torch_off);
}

}  // namespace mrs::dds
