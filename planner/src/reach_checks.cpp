// The standard constraints that ask the inverse kinematics (grip points and welding spots within
// reach, a tool clear of the others at its goal), and the tool poses they ask it about.
#include "builtin.hpp"

#include <cmath>
#include <string>

namespace mrs::planner {

Pose grip_tool_pose(const Pose& at, const core::GripPointSpec& grip, bool approach) {
  Pose t = at * grip.pose;
  if (approach) t.translation() -= t.linear().col(0) * kApproachM;
  return t;
}

Pose torch_pose(const Eigen::Vector3d& spot, bool approach) {
  Pose t = Pose::Identity();
  t.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  t.translation() = spot + Eigen::Vector3d(0, 0, approach ? kApproachM : 0.0);
  return t;
}

}  // namespace mrs::planner

namespace mrs::planner::builtin {
namespace {

/// Whether a robot reaches every one of `poses`: all; or one is proven out of reach (a proof
/// that not all are reached); or some were not found (the numerical solver's answer, not a
/// proof). `why` gets the inverse kinematics' reason for the pose that decided, when explaining.
enum class Reached { kAll, kUnreachable, kNotFound };
Reached reach_all(const EvalContext& c, const std::string& robot,
                  std::initializer_list<Eigen::Isometry3d> poses, std::string& why) {
  Reached out = Reached::kAll;
  const Eigen::Isometry3d* missed = nullptr;
  for (const auto& p : poses) {
    switch (c.kinematics.reach(robot, p)) {
      case core::Kinematics::Reach::kReached:
        break;
      case core::Kinematics::Reach::kUnreachable:
        if (c.explain) why = c.kinematics.why_not(robot, p);
        return Reached::kUnreachable;
      case core::Kinematics::Reach::kNotFound:
        out = Reached::kNotFound;
        if (!missed) missed = &p;
        break;
    }
  }
  if (missed && c.explain) why = c.kinematics.why_not(robot, *missed);
  return out;
}

/// How a check says what reach_all() found: "cannot reach" is a proof, with the inverse
/// kinematics' reason; "found no arm configuration for" is not, and says so.
std::string reach_words(Reached r) {
  return r == Reached::kNotFound ? " found no arm configuration for " : " cannot reach ";
}
std::string reach_reason(Reached r, const std::string& why) {
  if (r == Reached::kAll) return "";
  if (r == Reached::kNotFound)
    return " (numerical inverse kinematics, not a proof" + (why.empty() ? "" : ": " + why) + ")";
  return why.empty() ? "" : " (" + why + ")";
}

Check reach_grip(const EvalContext& c, int r, int o, const std::string& grip, const Pose& at,
                 const std::string& where) {
  const auto* g = c.world.grip_point(o, grip);
  const auto& rid = c.world.robot(r).spec->id;
  const auto& oid = c.world.object(o).spec->id;
  if (!g) return bad_args("no grip point '" + grip + "'");
  std::string why;
  const Reached reached =
      reach_all(c, rid, {grip_tool_pose(at, *g, false), grip_tool_pose(at, *g, true)}, why);
  const bool ok = reached == Reached::kAll;
  Check out = result(c, ok,
                     [&] {
                       return rid + (ok ? " reaches " : reach_words(reached)) + oid + " (" + grip +
                              ") " + where + " " + Value(at).to_string() +
                              reach_reason(reached, why);
                     },
                     {rid, oid});
  out.proven = reached != Reached::kNotFound;
  return out;
}

/// How far a tool at its goal must stay from every other robot's tool: two wrists (5 cm
/// capsules) with a torch between them.
constexpr double kToolClearanceM = 0.20;

}  // namespace

Check reach_actual(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[0], c);
  const int o = object_arg(a[1], c);
  if (r < 0 || o < 0 || !a[2].is_id()) return bad_args("needs a robot, an object, a grip point");
  return reach_grip(c, r, o, a[2].id(), c.world.object(o).pose, "at");
}

Check reach_goal(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[0], c);
  const int o = object_arg(a[1], c);
  if (r < 0 || o < 0 || !a[2].is_pose() || !a[3].is_id()) {
    return bad_args("needs a robot, an object, a goal pose, a grip point");
  }
  return reach_grip(c, r, o, a[3].id(), a[2].pose(), "at the goal");
}

Check goal_clear(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[0], c);
  const int o = object_arg(a[1], c);
  if (r < 0 || o < 0 || !a[2].is_pose() || !a[3].is_id()) {
    return bad_args("needs a robot, an object, a goal pose, a grip point");
  }
  const auto* g = c.world.grip_point(o, a[3].id());
  if (!g) return bad_args("no grip point '" + a[3].id() + "'");
  const Eigen::Vector3d tool = grip_tool_pose(a[2].pose(), *g, false).translation();
  const auto& rid = c.world.robot(r).spec->id;
  for (int i = 0; i < static_cast<int>(c.world.robots().size()); ++i) {
    if (i == r) continue;
    const auto& other = c.world.robot(i);
    const double d = (other.tool.translation() - tool).norm();
    if (d < kToolClearanceM) {
      return result(c, false,
                    [&] {
                      return std::string(rid + "'s tool at " + a[3].id() + " would be " + fmt(d) +
                                         " m from " + other.spec->id + "'s (at least " +
                                         fmt(kToolClearanceM) + " m)");
                    },
                    {rid, other.spec->id});
    }
  }
  return result(c, true,
                [&] {
                  return std::string(rid + "'s tool at " + a[3].id() +
                                     " keeps clear of the other robots' tools");
                },
                {rid});
}

Check reach_spots(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[0], c);
  const int o = object_arg(a[1], c);
  if (r < 0 || o < 0) return bad_args("needs a robot and an object");
  const auto& rid = c.world.robot(r).spec->id;
  const auto& os = c.world.object(o);
  if (os.spec->welding_spots.empty())
    return result(c, false, [&] { return std::string(os.spec->id + " has no welding spots"); },
                  {os.spec->id});
  // A spot proven out of reach decides; one the numerical solver missed only if none is.
  const core::WeldingSpotSpec* missed = nullptr;
  Reached missed_as = Reached::kAll;
  std::string missed_why;
  for (const auto& s : os.spec->welding_spots) {
    const Eigen::Vector3d p = os.pose * s.position;
    std::string why;
    const Reached reached = reach_all(c, rid, {torch_pose(p, false), torch_pose(p, true)}, why);
    if (reached == Reached::kAll || (missed && reached == Reached::kNotFound)) continue;
    missed = &s;
    missed_as = reached;
    missed_why = std::move(why);
    if (reached == Reached::kUnreachable) break;
  }
  if (missed) {
    const Eigen::Vector3d p = os.pose * missed->position;
    Check out = result(c, false,
                       [&] {
                         return rid + reach_words(missed_as) + "welding spot " + missed->name +
                                " of " + os.spec->id + " at " +
                                Value(Pose(Eigen::Translation3d(p))).to_string() +
                                reach_reason(missed_as, missed_why);
                       },
                       {rid, os.spec->id});
    out.proven = missed_as != Reached::kNotFound;
    return out;
  }
  return result(c, true,
                [&] { return std::string(rid + " reaches every welding spot of " + os.spec->id); },
                {rid, os.spec->id});
}

}  // namespace mrs::planner::builtin
