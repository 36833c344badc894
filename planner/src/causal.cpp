#include "causal.hpp"

#include <algorithm>
#include <charconv>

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
  switch (s.primitive.kind) {
    case StepKind::kMoveTo:
      // Where the target was computed from: those objects must still stand there.
      for (const auto& id : s.target_of) {
        const int o = before.object_index(id);
        if (o >= 0 && o != rs.holding) add(t.needs_at, o);
      }
      if (rs.holding >= 0) {
        t.carried = rs.holding;
        t.carried_to = s.primitive.target * rs.grasp;
        add(t.changes, rs.holding);
      }
      break;
    case StepKind::kGrasp: {
      const int o = before.object_index(s.primitive.object);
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
      const int a = before.object_index(s.primitive.object),
                b = before.object_index(s.primitive.other);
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
  switch (s.primitive.kind) {
    case StepKind::kMoveTo:
      w.move_tool(r, s.primitive.target);
      break;
    case StepKind::kGrasp:
      if (const int o = w.object_index(s.primitive.object); o >= 0) w.grasp(r, o, s.grip_point);
      break;
    case StepKind::kRelease:
      w.release(r);
      break;
    case StepKind::kHold:
      break;
    case StepKind::kWeld: {
      const int a = w.object_index(s.primitive.object), b = w.object_index(s.primitive.other);
      if (a >= 0 && b >= 0) return w.weld(a, b, s.primitive.composite.str());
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

const Effect::Change* Effect::change_of(int object) const {
  for (const auto& c : changes) {
    if (c.object == object) return &c;
  }
  return nullptr;
}

bool Effect::needs(int object) const {
  return std::find(touch.needs_at.begin(), touch.needs_at.end(), object) != touch.needs_at.end();
}

std::size_t step_index(const core::StepId& id) {
  const std::string& text = id.str();
  std::size_t n = 0;
  if (text.size() < 2 || text[0] != 's') return std::string::npos;
  const auto [end, ec] = std::from_chars(text.data() + 1, text.data() + text.size(), n);
  if (ec != std::errc() || end != text.data() + text.size() || n == 0) return std::string::npos;
  return n - 1;
}

bool precedes(std::size_t i, const std::vector<core::StepId>& after, std::size_t n,
              const std::function<const std::vector<core::StepId>&(std::size_t)>& after_of,
              std::vector<char>& seen) {
  seen.assign(n, 0);
  std::vector<std::size_t> todo;
  for (const auto& a : after) todo.push_back(step_index(a));
  while (!todo.empty()) {
    const std::size_t j = todo.back();
    todo.pop_back();
    if (j >= n || seen[j]) continue;
    if (j == i) return true;
    seen[j] = 1;
    if (j < i) continue;  // steps wait only for steps before them
    for (const auto& a : after_of(j)) todo.push_back(step_index(a));
  }
  return false;
}

void waits(const Effects& effects, const Projection& world, const PlanStep& s, const Touch& t,
           const std::function<void(std::size_t)>& wait) {
  const std::size_t n = effects.size();
  // A change waits for the object's last change; a change of where it is (or whether it
  // exists) also for every step since its last such change that needed it there.
  for (const int o : t.changes) {
    const bool moves = o == t.carried || s.primitive.kind == StepKind::kWeld;
    bool last = false;
    for (std::size_t i = n; i-- > 0;) {
      const auto& e = *effects[i];
      const auto* c = e.change_of(o);
      if (c != nullptr) {
        if (!last || moves) wait(i);
        last = true;
        if (!same_place(c->before, c->after)) break;
      } else if (moves && e.needs(o)) {
        wait(i);
      }
      if (last && !moves) break;
    }
  }
  // A need of an object where it stands waits for the step that put it there.
  for (const int o : t.needs_at) {
    for (std::size_t i = n; i-- > 0;) {
      const auto* c = effects[i]->change_of(o);
      if (c != nullptr && !same_place(c->before, c->after)) {
        wait(i);
        break;
      }
    }
  }
  // Where a carried object comes, every other object must be clear of it in every order: wait
  // for the step that took each one last away from there.
  if (t.carried >= 0) {
    const auto& mover = *world.object(t.carried).spec;
    std::vector<int> done{t.carried};
    for (std::size_t k = n; k-- > 0;) {
      for (const auto& first : effects[k]->changes) {
        const int x = first.object;
        if (std::find(done.begin(), done.end(), x) != done.end()) continue;
        done.push_back(x);
        const auto& spec = *world.object(x).spec;
        for (std::size_t i = k + 1; i-- > 0;) {
          const auto* c = effects[i]->change_of(x);
          if (c == nullptr) continue;
          if (c->before.exists && Projection::overlap(mover, t.carried_to, spec, c->before.pose)) {
            wait(i);
            break;
          }
        }
      }
    }
  }
}

Projection order(std::vector<PlanStep>& steps, const Projection& start) {
  Projection w = start;
  Effects effects;
  std::vector<char> seen;
  const auto after_of = [&](std::size_t j) -> const std::vector<core::StepId>& {
    return steps[j].after;
  };
  for (std::size_t k = 0; k < steps.size(); ++k) {
    auto& s = steps[k];
    auto e = std::make_shared<Effect>();
    e->touch = touch(s, w);
    waits(effects, w, s, e->touch, [&](std::size_t i) {
      const core::StepId& id = steps[i].id;
      if (std::find(s.after.begin(), s.after.end(), id) != s.after.end()) return;
      if (!precedes(i, s.after, k, after_of, seen)) s.after.push_back(id);
    });
    for (const int o : e->touch.changes) e->changes.push_back({o, state_of(w, o), {}});
    e->touch.made = apply(s, w);
    if (e->touch.made >= 0) e->changes.push_back({e->touch.made, {}, {}});
    for (auto& c : e->changes) c.after = state_of(w, c.object);
    effects.push_back(std::move(e));
  }
  return w;
}

}  // namespace mrs::planner::causal
