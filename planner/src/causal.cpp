#include "causal.hpp"

#include <algorithm>

namespace mrs::planner::causal {
namespace {

void add(std::vector<int>& v, int i) {
  if (i >= 0 && std::find(v.begin(), v.end(), i) == v.end()) v.push_back(i);
}

}  // namespace

Touch touch(const PlanStep& s, const Projection& before) {
  Touch t;
  t.robot = before.robot_index(s.robot);
  if (t.robot < 0) return t;
  const auto& rs = before.robot(t.robot);
  switch (s.kind) {
    case StepKind::kMoveTo:
      // Where the target was computed from: those objects must still stand there.
      for (const auto& id : s.target_of) {
        const int o = before.object_index(id);
        if (o >= 0 && o != rs.holding) add(t.needs_at, o);
      }
      if (rs.holding >= 0) {
        t.carried = rs.holding;
        t.carried_to = s.target * rs.grasp;
        add(t.changes, rs.holding);
      }
      break;
    case StepKind::kGrasp: {
      const int o = before.object_index(s.object);
      add(t.needs_at, o);
      add(t.changes, o);
      break;
    }
    case StepKind::kRelease:
      add(t.changes, rs.holding);
      break;
    case StepKind::kHold:
      break;
    case StepKind::kWeld: {
      const int a = before.object_index(s.object), b = before.object_index(s.other);
      add(t.needs_at, a);
      add(t.needs_at, b);
      add(t.changes, a);
      add(t.changes, b);
      break;
    }
  }
  return t;
}

int apply(const PlanStep& s, Projection& w) {
  const int r = w.robot_index(s.robot);
  if (r < 0) return -1;
  switch (s.kind) {
    case StepKind::kMoveTo:
      w.move_tool(r, s.target);
      break;
    case StepKind::kGrasp:
      if (const int o = w.object_index(s.object); o >= 0) w.grasp(r, o, s.grip_point);
      break;
    case StepKind::kRelease:
      w.release(r);
      break;
    case StepKind::kHold:
      break;
    case StepKind::kWeld: {
      const int a = w.object_index(s.object), b = w.object_index(s.other);
      if (a >= 0 && b >= 0) return w.weld(a, b, s.composite);
      break;
    }
  }
  return -1;
}

State state_of(const Projection& w, int object) {
  State st;
  if (object < 0 || object >= w.object_count()) return st;
  const auto& o = w.object(object);
  st.pose = o.pose;
  st.exists = o.exists;
  st.holders = w.holders(object);
  return st;
}

bool same_place(const State& a, const State& b) {
  return a.exists && b.exists && a.pose.isApprox(b.pose, 1e-9) &&
         (a.pose.translation() - b.pose.translation()).norm() < 1e-9;
}

}  // namespace mrs::planner::causal
