// The standard constraints on the cell as the projection has it: robots, objects, pallets,
// tools and grip points.
#include "builtin.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace mrs::planner::builtin {
namespace {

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

}  // namespace

/// Objects in the way of grasping `o` where it is: overlapping it or resting on its top.
std::vector<int> on_top_of(const Projection& w, int o) {
  const auto& s = w.object(o);
  Pose probe = s.pose;
  probe.translation().z() += 0.02;  // a box raised 2 cm finds what stands on it
  auto out = w.blockers(o, probe, true);
  std::erase_if(out, [&](int b) { return w.object(b).spec->fixed; });
  return out;
}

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

}  // namespace mrs::planner::builtin
