// The standard functions: what patterns compute from the cell (robots, tools, grip points,
// places, blockers, holders) to bind their variables.
#include "builtin.hpp"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

namespace mrs::planner::builtin {
namespace {

using core::Error;
using core::Failure;
using Values = std::vector<Value>;

core::Result<Values> one(Value v) { return Values{std::move(v)}; }
core::Result<Values> fail(std::string m) { return Failure{Error{std::move(m)}}; }

core::Result<Values> first_id(const Projection& w, const std::vector<int>& objects,
                              const std::string& what) {
  for (int o : objects) {
    if (!w.object(o).spec->fixed) return one(w.object(o).spec->id);
  }
  return fail("nothing movable " + what);
}

}  // namespace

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

}  // namespace mrs::planner::builtin
