#include "mrs/planner/library.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

namespace mrs::planner {
namespace {

using core::Error;
using core::Failure;
using Values = std::vector<Value>;

std::string fmt(double v, int digits = 2) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

/// The id an argument names, or "" when it is not an id.
const std::string& id_of(const Value& v) {
  static const std::string none;
  return v.is_id() ? v.id() : none;
}

int object_arg(const Value& v, const EvalContext& c) { return c.world.object_index(id_of(v)); }
int robot_arg(const Value& v, const EvalContext& c) { return c.world.robot_index(id_of(v)); }

Check bad_args(const std::string& what) { return {false, "cannot check: " + what, {}}; }

/// The answer, with its explanation written only when the search keeps one (formatting the
/// detail is most of a check's cost).
template <typename Detail>
Check result(const EvalContext& c, bool holds, Detail&& detail, std::vector<std::string> objects) {
  if (!c.explain) return {holds, {}, std::move(objects)};
  return {holds, detail(), std::move(objects)};
}

// ---- Constraint bodies

Check agent_available(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[0], c);
  if (r < 0) return bad_args("no robot '" + id_of(a[0]) + "'");
  const auto& s = c.world.robot(r);
  if (!s.spec->available)
    return result(c, false, [&] { return std::string(s.spec->id + " is marked unavailable"); },
                  {s.spec->id});
  if (s.reserved)
    return result(c, false,
                  [&] { return std::string(s.spec->id + " is reserved by a pattern above"); },
                  {s.spec->id});
  return result(c, true, [&] { return std::string(s.spec->id + " is available"); }, {s.spec->id});
}

std::string names(const Projection& w, const std::vector<int>& objects) {
  std::string out;
  for (int o : objects) out += (out.empty() ? "" : ", ") + w.object(o).spec->id;
  return out;
}

std::vector<std::string> ids(const Projection& w, const std::vector<int>& objects) {
  std::vector<std::string> out;
  for (int o : objects) out.push_back(w.object(o).spec->id);
  return out;
}

/// Objects in the way of grasping `o` where it is: overlapping it or resting on its top.
std::vector<int> on_top_of(const Projection& w, int o) {
  const auto& s = w.object(o);
  Pose probe = s.pose;
  probe.translation().z() += 0.02;  // a box raised 2 cm finds what stands on it
  auto out = w.blockers(o, probe, true);
  std::erase_if(out, [&](int b) { return w.object(b).spec->fixed; });
  return out;
}

Check actual_position_free(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return bad_args("no object '" + id_of(a[0]) + "'");
  const auto in_way = on_top_of(c.world, o);
  const auto& id = c.world.object(o).spec->id;
  if (in_way.empty())
    return result(c, true, [&] { return std::string(id + " is free to be taken"); }, {id});
  auto objs = ids(c.world, in_way);
  objs.insert(objs.begin(), id);
  return result(
      c, false, [&] { return std::string(id + " is blocked by " + names(c.world, in_way)); }, objs);
}

Check goal_position_free(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return bad_args("no object '" + id_of(a[0]) + "'");
  if (!a[1].is_pose()) return bad_args("the goal is not a pose");
  const auto in_way = c.world.blockers(o, a[1].pose(), true);
  const auto& id = c.world.object(o).spec->id;
  if (in_way.empty())
    return result(
        c, true,
        [&] { return std::string("the goal of " + id + " at " + a[1].to_string() + " is free"); },
        {id});
  auto objs = ids(c.world, in_way);
  objs.insert(objs.begin(), id);
  return result(
      c, false,
      [&] {
        return std::string("the goal of " + id + " at " + a[1].to_string() + " is blocked by " +
                           names(c.world, in_way));
      },
      objs);
}

Check object_movable(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return bad_args("no object '" + id_of(a[0]) + "'");
  const auto& s = *c.world.object(o).spec;
  if (s.fixed)
    return result(c, false,
                  [&] { return std::string(s.id + " is part of the cell and cannot be moved"); },
                  {s.id});
  return result(c, true, [&] { return std::string(s.id + " can be moved"); }, {s.id});
}

Check obj_in_position(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return bad_args("no object '" + id_of(a[0]) + "'");
  const auto& s = c.world.object(o);
  const double d = (s.pose.translation() - s.wireframe.translation()).norm();
  const double angle =
      Eigen::AngleAxisd(s.pose.linear().transpose() * s.wireframe.linear()).angle();
  const bool there = d <= 0.01 && angle <= 0.05;
  return result(
      c, there,
      [&] {
        return std::string(s.spec->id + (there ? " is at its wireframe"
                                               : " is " + fmt(d, 3) + " m from its wireframe"));
      },
      {s.spec->id});
}

Check compound_safe(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return bad_args("no object '" + id_of(a[0]) + "'");
  const auto& s = *c.world.object(o).spec;
  // The simulation's record of the weld, not only a composite's existence: made from two parts
  // or more, their welding spots within 1 cm when the torch joined them.
  const bool made = s.parts.size() >= 2 && s.weld_gap_m.has_value();
  const bool ok = made && *s.weld_gap_m <= kWeldContactM + 1e-9;
  return result(c, ok,
                [&] {
                  if (!made) return std::string(s.id + " is not a welded composite");
                  return std::string(s.id + " was welded from " + std::to_string(s.parts.size()) +
                                     " parts, their welding spots " + fmt(*s.weld_gap_m * 1000) +
                                     " mm apart" + (ok ? "" : " (more than 1 cm)"));
                },
                {s.id});
}

const core::LocationSpec* location_arg(const Value& v, const EvalContext& c) {
  return v.is_id() ? c.world.model().location(v.id()) : nullptr;
}

Check pallet_in_position(const Args& a, const EvalContext& c) {
  const auto* loc = location_arg(a[1], c);
  if (!loc) return bad_args("no location '" + id_of(a[1]) + "'");
  if (!a[0].is_pose()) return bad_args("the goal is not a pose");
  const bool on = loc->contains(a[0].pose().translation());
  return result(c, on,
                [&] {
                  return std::string("the goal " + a[0].to_string() +
                                     (on ? " is on " : " is not on ") + loc->name);
                },
                {loc->name});
}

Check pallet_free(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  const auto* loc = location_arg(a[1], c);
  if (o < 0 || !loc) return bad_args("needs an object and a location");
  const auto in = c.world.objects_in(*loc, o);
  if (in.empty())
    return result(c, true, [&] { return std::string(loc->name + " is free"); }, {loc->name});
  auto objs = ids(c.world, in);
  objs.insert(objs.begin(), loc->name);
  return result(
      c, false, [&] { return std::string(loc->name + " is blocked by " + names(c.world, in)); },
      objs);
}

Check can_carry(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[0], c);
  const int o = object_arg(a[1], c);
  if (r < 0 || o < 0) return bad_args("needs a robot and an object");
  const auto& rs = *c.world.robot(r).spec;
  const auto& os = *c.world.object(o).spec;
  const bool ok = os.mass_kg <= rs.payload_kg + 1e-9;
  return result(c, ok,
                [&] {
                  return std::string(os.id + " weighs " + fmt(os.mass_kg) + " kg; " + rs.id +
                                     " carries " + (ok ? "up to " : "at most ") +
                                     fmt(rs.payload_kg) + " kg");
                },
                {rs.id, os.id});
}

Check has_tool_kind(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[0], c);
  if (r < 0 || !a[1].is_id()) return bad_args("needs a robot and a tool kind");
  const auto& rs = *c.world.robot(r).spec;
  const bool ok = std::any_of(rs.tools.begin(), rs.tools.end(),
                              [&](const core::ToolSpec& t) { return t.kind == a[1].id(); });
  return result(c, ok,
                [&] { return std::string(rs.id + (ok ? " has a " : " has no ") + a[1].id()); },
                {rs.id});
}

Check tool_mounted(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[1], c);
  if (r < 0 || !a[0].is_id()) return bad_args("needs a tool and a robot");
  const auto& rs = *c.world.robot(r).spec;
  const bool ok = rs.tool(a[0].id()) != nullptr;
  return result(
      c, ok,
      [&] {
        return std::string(a[0].id() + (ok ? " is mounted on " : " is not mounted on ") + rs.id);
      },
      {rs.id});
}

Check tool_free(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[0], c);
  const int o = object_arg(a[1], c);
  if (r < 0 || o < 0) return bad_args("needs a robot and an object");
  const auto& rs = c.world.robot(r);
  const bool ok = rs.holding < 0 || rs.holding == o;
  if (ok)
    return result(c, true, [&] { return std::string(rs.spec->id + "'s gripper is free"); },
                  {rs.spec->id});
  const auto& held = c.world.object(rs.holding).spec->id;
  return result(c, false, [&] { return std::string(rs.spec->id + " holds " + held); },
                {rs.spec->id, held});
}

Check keeps_grip(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[0], c);
  const int o = object_arg(a[1], c);
  if (r < 0 || o < 0) return bad_args("needs a robot, an object and a grip point");
  const auto& rs = c.world.robot(r);
  const std::string grip = a[2].is_id() ? a[2].id() : a[2].to_string();
  if (rs.holding != o || rs.grip_point.empty() || rs.grip_point == grip) {
    return result(c, true, [&] { return std::string(rs.spec->id + " can take it at " + grip); },
                  {rs.spec->id});
  }
  return result(
      c, false,
      [&] { return rs.spec->id + " already holds it at " + rs.grip_point + ", not " + grip; },
      {rs.spec->id});
}

const core::ToolSpec* tool_arg(const Value& robot, const Value& tool, const EvalContext& c) {
  const int r = robot_arg(robot, c);
  return r < 0 || !tool.is_id() ? nullptr : c.world.robot(r).spec->tool(tool.id());
}

Check tool_suits_grip(const Args& a, const EvalContext& c) {
  const auto* tool = tool_arg(a[0], a[1], c);
  const int o = object_arg(a[2], c);
  if (!tool || o < 0 || !a[3].is_id())
    return bad_args("needs a robot, its tool, an object, a grip point");
  const auto* g = c.world.grip_point(o, a[3].id());
  if (!g) return bad_args("no grip point '" + a[3].id() + "'");
  const bool ok = g->tools.empty()
                      ? tool->kind == "gripper"
                      : std::find(g->tools.begin(), g->tools.end(), tool->kind) != g->tools.end();
  return result(c, ok,
                [&] {
                  return std::string(tool->name + " (" + tool->kind +
                                     (ok ? ") may take " : ") may not take ") + a[3].id());
                },
                {c.world.object(o).spec->id});
}

Check grip_point_unused(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  const int r = robot_arg(a[2], c);
  if (o < 0 || r < 0 || !a[1].is_id()) return bad_args("needs an object, a grip point, a robot");
  for (int h : c.world.holders(o)) {
    if (h != r && c.world.robot(h).grip_point == a[1].id()) {
      return result(
          c, false,
          [&] { return std::string(a[1].id() + " is taken by " + c.world.robot(h).spec->id); },
          {c.world.object(o).spec->id, c.world.robot(h).spec->id});
    }
  }
  return result(c, true, [&] { return std::string(a[1].id() + " is free"); },
                {c.world.object(o).spec->id});
}

Check grip_point_of(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0 || !a[1].is_id()) return bad_args("needs an object and a grip point");
  const bool ok = c.world.grip_point(o, a[1].id()) != nullptr;
  const auto& id = c.world.object(o).spec->id;
  return result(
      c, ok,
      [&] {
        return std::string(id + (ok ? " may be taken at " : " has no grip point ") + a[1].id());
      },
      {id});
}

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

/// How far a tool at its goal must stay from every other robot's tool: two wrists (5 cm
/// capsules) with a torch between them.
constexpr double kToolClearanceM = 0.20;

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

Check compound_fits_tool(const Args& a, const EvalContext& c) {
  const auto* tool = tool_arg(a[0], a[1], c);
  const int o = object_arg(a[2], c);
  if (!tool || o < 0) return bad_args("needs a robot, its tool, an object");
  const auto& s = *c.world.object(o).spec;
  const double longest = s.size_m.maxCoeff();
  const bool ok = longest <= tool->max_object_m + 1e-9;
  return result(c, ok,
                [&] {
                  return std::string(s.id + " is " + fmt(longest) + " m long; " + tool->name +
                                     " carries up to " + fmt(tool->max_object_m) + " m");
                },
                {s.id});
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

Check spots_suitable(const Args& a, const EvalContext& c) {
  const auto* tool = tool_arg(a[0], a[1], c);
  const int o = object_arg(a[2], c);
  if (!tool || o < 0) return bad_args("needs a robot, its tool, an object");
  const auto& os = *c.world.object(o).spec;
  for (const auto& s : os.welding_spots) {
    if (std::find(tool->processes.begin(), tool->processes.end(), s.process) ==
        tool->processes.end()) {
      return result(c, false,
                    [&] {
                      return std::string(tool->name + " cannot do " + s.process +
                                         " welding (spot " + s.name + " of " + os.id + ")");
                    },
                    {os.id});
    }
  }
  return result(c, true,
                [&] { return std::string(tool->name + " does the welding " + os.id + " needs"); },
                {os.id});
}

Check spots_aligned(const Args& a, const EvalContext& c) {
  const int o1 = object_arg(a[0], c);
  const int o2 = object_arg(a[1], c);
  if (o1 < 0 || o2 < 0) return bad_args("needs two objects");
  const auto& n1 = c.world.object(o1).spec->id;
  const auto& n2 = c.world.object(o2).spec->id;
  if (auto p = weld_point(c.world, o1, o2)) {
    return result(c, true,
                  [&] {
                    return std::string("welding spots of " + n1 + " and " + n2 + " meet at " +
                                       Value(Pose(Eigen::Translation3d(*p))).to_string());
                  },
                  {n1, n2});
  }
  return result(
      c, false,
      [&] { return std::string("no welding spot of " + n1 + " is within 1 cm of one of " + n2); },
      {n1, n2});
}

Check has_spots(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return bad_args("no object '" + id_of(a[0]) + "'");
  const auto& s = *c.world.object(o).spec;
  const bool ok = !s.welding_spots.empty();
  return result(c, ok,
                [&] {
                  return std::string(s.id + " has " + std::to_string(s.welding_spots.size()) +
                                     " welding spot(s)");
                },
                {s.id});
}

Check objects_match(const Args& a, const EvalContext& c) {
  const int o1 = object_arg(a[0], c);
  const int o2 = object_arg(a[1], c);
  if (o1 < 0 || o2 < 0) return bad_args("needs two objects");
  const auto& s1 = *c.world.object(o1).spec;
  const auto& s2 = *c.world.object(o2).spec;
  if (o1 == o2)
    return result(c, false, [&] { return std::string(s1.id + " cannot be welded to itself"); },
                  {s1.id});
  for (const auto& w1 : s1.welding_spots) {
    for (const auto& w2 : s2.welding_spots) {
      if (w1.process == w2.process) {
        return result(
            c, true,
            [&] {
              return std::string(s1.id + " and " + s2.id + " both take " + w1.process + " welding");
            },
            {s1.id, s2.id});
      }
    }
  }
  return result(c, false,
                [&] { return std::string(s1.id + " and " + s2.id + " share no welding process"); },
                {s1.id, s2.id});
}

// ---- Functions

core::Result<Values> one(Value v) { return Values{std::move(v)}; }
core::Result<Values> fail(std::string m) { return Failure{Error{std::move(m)}}; }

core::Result<Values> robots_with(const Args& a, const EvalContext& c) {
  Values out;
  for (const auto& r : c.world.robots()) {
    if (!r.reserved && (a.empty() || r.spec->can(id_of(a[0])))) out.emplace_back(r.spec->id);
  }
  return out;
}

core::Result<Values> tools_of(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[0], c);
  if (r < 0) return fail("no robot '" + id_of(a[0]) + "'");
  Values out;
  for (const auto& t : c.world.robot(r).spec->tools) {
    if (t.kind == id_of(a[1])) out.emplace_back(t.name);
  }
  return out;
}

core::Result<Values> grip_points(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return fail("no object '" + id_of(a[0]) + "'");
  Values out;
  for (const auto& g : c.world.object(o).spec->grip_points) out.emplace_back(g.name);
  return out;
}

core::Result<Values> welding_spots(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return fail("no object '" + id_of(a[0]) + "'");
  Value::Ids out;
  for (const auto& s : c.world.object(o).spec->welding_spots) out.push_back(s.name);
  return one(Value(std::move(out)));
}

core::Result<Values> solid_pose(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return fail("no object '" + id_of(a[0]) + "'");
  return one(c.world.object(o).pose);
}

core::Result<Values> wireframe_pose(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return fail("no object '" + id_of(a[0]) + "'");
  return one(c.world.object(o).wireframe);
}

core::Result<Values> first_id(const Projection& w, const std::vector<int>& objects,
                              const std::string& what) {
  for (int o : objects) {
    if (!w.object(o).spec->fixed) return one(w.object(o).spec->id);
  }
  return fail("nothing movable " + what);
}

core::Result<Values> blocker_on(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return fail("no object '" + id_of(a[0]) + "'");
  return first_id(c.world, on_top_of(c.world, o), "is on " + id_of(a[0]));
}

core::Result<Values> blocker_at(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0 || !a[1].is_pose()) return fail("needs an object and a pose");
  return first_id(c.world, c.world.blockers(o, a[1].pose(), true),
                  "blocks the goal of " + id_of(a[0]));
}

core::Result<Values> blocker_in(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  const auto* loc = location_arg(a[1], c);
  if (o < 0 || !loc) return fail("needs an object and a location");
  return first_id(c.world, c.world.objects_in(*loc, o), "is in " + loc->name);
}

core::Result<Values> free_places(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return fail("no object '" + id_of(a[0]) + "'");
  const auto& s = c.world.object(o);
  std::vector<std::pair<double, Pose>> found;
  for (const auto& loc : c.world.model().locations) {
    if (loc.kind != "parking") continue;
    Pose p = s.pose;
    p.translation() = loc.center.translation();
    p.translation().z() = loc.center.translation().z() - loc.size_m.z() / 2 +
                          (s.pose.linear().cwiseAbs() * s.spec->size_m).z() / 2;
    if (!c.world.blockers(o, p, true).empty()) continue;
    found.emplace_back((p.translation() - s.pose.translation()).norm(), p);
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  // The nearest few: no robot carries an obstacle across the hall, and a search that has to
  // try every place of a large cell for every robot would be slow for nothing.
  constexpr std::size_t kNearest = 8;
  Values out;
  for (std::size_t i = 0; i < found.size() && i < kNearest; ++i) out.emplace_back(found[i].second);
  return out;
}

core::Result<Values> location_of_kind(const Args& a, const EvalContext& c) {
  for (const auto& loc : c.world.model().locations) {
    if (loc.kind == id_of(a[0])) return one(loc.name);
  }
  return fail("the cell has no location of kind '" + id_of(a[0]) + "'");
}

core::Result<Values> location_at(const Args& a, const EvalContext& c) {
  if (!a[1].is_pose()) return fail("location_at needs a pose");
  const Eigen::Vector3d p = a[1].pose().translation();
  const core::LocationSpec* best = nullptr;
  double best_d = 0;
  for (const auto& loc : c.world.model().locations) {
    if (loc.kind != id_of(a[0])) continue;
    if (loc.contains(p)) return one(loc.name);
    const double d = (loc.center.translation() - p).norm();
    if (!best || d < best_d) best = &loc, best_d = d;
  }
  if (!best) return fail("the cell has no location of kind '" + id_of(a[0]) + "'");
  return one(best->name);
}

core::Result<Values> holder(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return fail("no object '" + id_of(a[0]) + "'");
  const auto h = c.world.holders(o);
  if (h.empty()) return one(Value());
  return one(c.world.robot(h.front()).spec->id);
}

core::Result<Values> holder_grip(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return fail("no object '" + id_of(a[0]) + "'");
  const auto h = c.world.holders(o);
  if (h.empty()) return one(Value());
  return one(c.world.robot(h.front()).grip_point);
}

core::Result<Values> other_holder(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return fail("no object '" + id_of(a[0]) + "'");
  if (!a[2].is_number() || a[2].number() < 1) return fail("other_holder needs an index from 1");
  const auto n = static_cast<std::size_t>(a[2].number());
  std::vector<int> others;
  for (int h : c.world.holders(o)) {
    if (c.world.robot(h).spec->id != id_of(a[1])) others.push_back(h);
  }
  if (n > others.size()) return one(Value());
  return one(c.world.robot(others[n - 1]).spec->id);
}

core::Result<Values> held_grip(const Args& a, const EvalContext& c) {
  if (a[0].is_none()) return one(Value());
  const int r = robot_arg(a[0], c);
  if (r < 0) return fail("no robot '" + id_of(a[0]) + "'");
  const auto& rs = c.world.robot(r);
  if (rs.holding < 0) return one(Value());
  return one(rs.grip_point);
}

core::Result<Values> is_held(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return fail("no object '" + id_of(a[0]) + "'");
  return one(!c.world.holders(o).empty());
}

core::Result<Values> not_held_by(const Args& a, const EvalContext& c) {
  const int r = robot_arg(a[0], c);
  const int o = object_arg(a[1], c);
  if (r < 0 || o < 0) return fail("not_held_by needs a robot and an object");
  return one(c.world.robot(r).holding != o);
}

core::Result<Values> composite_of(const Args& a, const EvalContext&) {
  return one(core::composite_id(id_of(a[0]), id_of(a[1])));
}

core::Result<Values> task_object(const Args& a, const EvalContext& c) {
  if (!a[0].is_number()) return fail("task_object needs an index");
  const auto i = static_cast<std::size_t>(a[0].number());
  if (i >= c.task.objects.size()) {
    return fail(c.task.action + " has " + std::to_string(c.task.objects.size()) + " object(s)");
  }
  return one(c.task.objects[i]);
}

}  // namespace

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

std::optional<Eigen::Vector3d> weld_point(const Projection& w, int a, int b) {
  const auto& oa = w.object(a);
  const auto& ob = w.object(b);
  std::optional<Eigen::Vector3d> best;
  double best_d = kWeldContactM;
  for (const auto& s1 : oa.spec->welding_spots) {
    for (const auto& s2 : ob.spec->welding_spots) {
      const Eigen::Vector3d p1 = oa.pose * s1.position;
      const Eigen::Vector3d p2 = ob.pose * s2.position;
      const double d = (p1 - p2).norm();
      if (d <= best_d) {
        best_d = d;
        best = (p1 + p2) / 2;
      }
    }
  }
  return best;
}

void Library::add(ConstraintDef c) {
  auto name = c.name;
  constraints_.insert_or_assign(std::move(name), std::move(c));
}
void Library::add(FunctionDef f) {
  auto name = f.name;
  functions_.insert_or_assign(std::move(name), std::move(f));
}
const ConstraintDef* Library::constraint(const std::string& name) const {
  auto it = constraints_.find(name);
  return it == constraints_.end() ? nullptr : &it->second;
}
const FunctionDef* Library::function(const std::string& name) const {
  auto it = functions_.find(name);
  return it == functions_.end() ? nullptr : &it->second;
}
std::vector<std::string> Library::constraint_names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : constraints_) out.push_back(k);
  return out;
}
std::vector<std::string> Library::function_names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : functions_) out.push_back(k);
  return out;
}

const Library& Library::standard() {
  static const Library lib = [] {
    Library l;
    // Constraints an answer of the operator can make hold: a robot made available again, or
    // the cell changed by hand (an object moved, a wireframe dragged where it belongs).
    const std::set<std::string> by_robot{"IsAgentAvailable"};
    const std::set<std::string> by_hand{"IsActualPositionBlocked", "IsGoalPositionBlocked",
                                        "IsObjectMovable",         "IsPallet_InPosition",
                                        "IsPalletBlocked",         "Aligned",
                                        "Object1Object2_Matching"};
    auto c = [&](std::string name, std::vector<std::string> params, std::string doc, auto fn) {
      ConstraintDef d{std::move(name), std::move(params), std::move(doc), fn};
      if (by_robot.count(d.name)) d.fix = ConstraintDef::Fix::kRobotAvailable;
      if (by_hand.count(d.name)) d.fix = ConstraintDef::Fix::kByHand;
      l.add(std::move(d));
    };
    // Unary (thesis 5.3-5.5)
    c("IsAgentAvailable", {"robot"}, "the robot is available and not reserved by a pattern above",
      agent_available);
    c("IsActualPositionBlocked", {"object"}, "holds when nothing stands on or in the object",
      actual_position_free);
    c("IsGoalPositionBlocked", {"object", "goal"},
      "holds when the object's box at the goal overlaps nothing", goal_position_free);
    c("IsObjectMovable", {"object"}, "the object is not part of the cell (a pallet)",
      object_movable);
    for (const char* n : {"IsObj_1_InPosition", "IsObj_2_InPosition", "IsObjInPosition"}) {
      c(n, {"object"}, "the solid object is at its wireframe (1 cm, 0.05 rad)", obj_in_position);
    }
    c("IsCompound_Safe", {"object"}, "the object is a composite welded from two or more parts",
      compound_safe);
    c("IsPallet_InPosition", {"goal", "location"}, "the goal lies on the pallet location",
      pallet_in_position);
    c("IsPalletBlocked", {"object", "location"}, "holds when no other object is on the pallet",
      pallet_free);
    // Binary: moving (table 5-5) and placing on the pallet (table 5-9)
    c("AgentActualPos_WithinReach", {"robot", "object", "grip_point"},
      "inverse kinematics reaches the grip point, and the approach above it, where the object is",
      reach_actual);
    c("AgentGoalPos_WithinReach", {"robot", "object", "goal", "grip_point"},
      "inverse kinematics reaches the grip point, and the approach, with the object at the goal",
      reach_goal);
    c("AgentPallet_WithinReach", {"robot", "object", "goal", "grip_point"},
      "as AgentGoalPos_WithinReach, the goal being on the pallet", reach_goal);
    c("AgentGoalPos_Clear", {"robot", "object", "goal", "grip_point"},
      "the tool at the goal keeps 0.2 m from every other robot's tool (where the projection has "
      "it)",
      goal_clear);
    c("AgentObject_Suitable", {"robot", "object"},
      "the object's mass is within the robot's payload", can_carry);
    c("AgentCompound_CanCarry", {"robot", "object"},
      "the composite's mass (its parts') is within the payload", can_carry);
    c("AgentCompound_Safe", {"robot", "tool", "object"},
      "the composite's longest side is within what the tool carries", compound_fits_tool);
    c("AgentEndEffector_Attached", {"robot", "tool_kind"}, "the robot has a tool of that kind",
      has_tool_kind);
    c("EndEffectorAgent_Attached", {"tool", "robot"}, "the tool is mounted on the robot",
      tool_mounted);
    c("EndEffectorObject_Occupied", {"robot", "object"},
      "holds when the robot's gripper holds nothing else", tool_free);
    c("GripPointHeld_Kept", {"robot", "object", "grip_point"},
      "a robot that already holds the object keeps the grip point it holds it at", keeps_grip);
    c("EndEffectorGripPoint_Suitable", {"robot", "tool", "object", "grip_point"},
      "the grip point admits the tool's kind", tool_suits_grip);
    for (const char* n : {"GripPointEndEffector_AllowedPoint", "GripPointEndEffector_Suitable"}) {
      c(n, {"object", "grip_point", "robot"}, "no other robot holds the object at that grip point",
        grip_point_unused);
    }
    c("GripPointObject_AllowedPoint", {"object", "grip_point"}, "the object has that grip point",
      grip_point_of);
    // Binary: welding (table 5-6)
    for (const char* n : {"AgentWeldingSpots_1_WithinReach", "AgentWeldingSpots_2_WithinReach"}) {
      c(n, {"robot", "object"},
        "the torch reaches every welding spot of the object where it will be, from above",
        reach_spots);
    }
    for (const char* n : {"AgentWeldingSpots_1_Suitable", "AgentWeldingSpots_2_Suitable"}) {
      c(n, {"robot", "tool", "object"},
        "the torch does every welding process the object's spots need", spots_suitable);
    }
    c("Aligned", {"object", "object"}, "a welding spot of one is within 1 cm of one of the other",
      spots_aligned);
    for (const char* n :
         {"Object1Set_Welding_Spots_1_Allowed", "Object2Set_Welding_Spots_2_Allowed"}) {
      c(n, {"object"}, "the object has welding spots", has_spots);
    }
    c("Object1Object2_Matching", {"object", "object"},
      "two different objects sharing a welding process", objects_match);

    auto f = [&](std::string name, std::vector<std::string> params, std::string doc, bool set,
                 auto fn) {
      l.add(FunctionDef{std::move(name), std::move(params), std::move(doc), set, fn});
    };
    f("robots_with", {"capability"}, "robots with the capability, not reserved, in scenario order",
      true, robots_with);
    f("tools_of", {"robot", "tool_kind"}, "the robot's tools of that kind", true, tools_of);
    f("grip_points", {"object"}, "the object's grip points", true, grip_points);
    f("free_places", {"object"},
      "the 8 nearest parking locations where the object fits, nearest first", true, free_places);
    f("welding_spots", {"object"}, "the object's welding spots (one set)", false, welding_spots);
    f("solid_pose", {"object"}, "where the solid object is", false, solid_pose);
    f("wireframe_pose", {"object"}, "where the operator put its wireframe", false, wireframe_pose);
    f("blocker_on", {"object"}, "the first object standing on the object", false, blocker_on);
    f("blocker_at", {"object", "goal"}, "the first object in the way of the object at the goal",
      false, blocker_at);
    f("blocker_in", {"object", "location"}, "the first other object in the location", false,
      blocker_in);
    f("location_of_kind", {"kind"}, "the first location of that kind", false, location_of_kind);
    f("location_at", {"kind", "pose"},
      "the location of that kind the pose lies in, else the nearest", false, location_at);
    f("holder", {"object"}, "the first robot holding the object (none if nobody)", false, holder);
    f("holder_grip", {"object"}, "the grip point the first holder holds the object at", false,
      holder_grip);
    f("other_holder", {"object", "robot", "index"},
      "the index-th (from 1) robot other than the robot that holds the object (none if fewer)",
      false, other_holder);
    f("held_grip", {"robot"},
      "the grip point the robot holds its object at (none if it holds "
      "nothing)",
      false, held_grip);
    f("is_held", {"object"}, "whether a robot holds the object", false, is_held);
    f("not_held_by", {"robot", "object"}, "true unless the robot already holds the object", false,
      not_held_by);
    f("composite_of", {"object", "object"}, "the id a weld gives the composite", false,
      composite_of);
    f("task_object", {"index"}, "the task description's objects, from 0", false, task_object);
    return l;
  }();
  return lib;
}

}  // namespace mrs::planner
