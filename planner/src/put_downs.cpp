#include "put_downs.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <set>

#include "arms.hpp"
#include "causal.hpp"
#include "plan_steps.hpp"

namespace mrs::planner {

using causal::step_index;

bool belongs_to(const Projection& w, int object, const TaskView& task) {
  const auto& spec = *w.object(object).spec;
  for (const auto& t : task.objects) {
    if (spec.id == t) return true;
    if (std::find(spec.parts.begin(), spec.parts.end(), t) != spec.parts.end()) return true;
  }
  return false;
}

void after_put_downs(Plan& plan, const std::vector<Plan>& put_downs, const Projection& world) {
  std::vector<PlanStep> steps;
  std::vector<core::StepId> ends;  // the put-downs' steps nothing of theirs waits for
  for (const auto& d : put_downs) {
    const std::size_t base = steps.size();
    std::map<core::StepId, core::StepId> id;
    for (const auto& s : d.steps)
      id[s.id] = core::StepId{"s" + std::to_string(steps.size() + 1 + id.size())};
    std::set<core::StepId> waited;
    for (auto s : d.steps) {
      s.id = id.at(s.id);
      for (auto& a : s.after) a = id.at(a);
      waited.insert(s.after.begin(), s.after.end());
      steps.push_back(std::move(s));
    }
    for (std::size_t i = base; i < steps.size(); ++i) {
      if (!waited.count(steps[i].id)) ends.push_back(steps[i].id);
    }
  }
  const std::size_t shift = steps.size();
  auto renamed = [&](const core::StepId& x) {
    const std::size_t i = step_index(x);
    return i == std::string::npos ? x : core::StepId{"s" + std::to_string(i + 1 + shift)};
  };
  for (auto s : plan.steps) {
    s.id = renamed(s.id);
    for (auto& a : s.after) a = renamed(a);
    if (s.after.empty()) s.after = ends;
    steps.push_back(std::move(s));
  }
  std::function<void(PlanNode&)> rename_tree = [&](PlanNode& n) {
    for (auto& x : n.steps) x = renamed(x);
    for (auto& c : n.children) rename_tree(c);
  };
  rename_tree(plan.tree);
  int order = 0;
  std::function<void(const PlanNode&)> last_order = [&](const PlanNode& n) {
    order = std::max(order, n.order);
    for (const auto& c : n.children) last_order(c);
  };
  last_order(plan.tree);
  std::size_t at = 0;
  for (const auto& d : put_downs) {
    PlanNode n = d.tree;
    std::function<void(PlanNode&, int)> relevel = [&](PlanNode& x, int level) {
      x.level = level;
      x.order = ++order;
      for (auto& id : x.steps) id = core::StepId{"s" + std::to_string(step_index(id) + 1 + at)};
      for (auto& c : x.children) relevel(c, level + 1);
    };
    relevel(n, plan.tree.level + 1);
    n.cause = "Put_Down";
    at += d.steps.size();
    plan.tree.children.insert(
        plan.tree.children.begin() + static_cast<std::ptrdiff_t>(&d - put_downs.data()),
        std::move(n));
  }
  (void)causal::order(steps, world);
  reschedule(steps);
  plan.steps = std::move(steps);
  finish_times(plan);
}

}  // namespace mrs::planner
