#include "mrs/planner/solver.hpp"

#include "arms.hpp"
#include "causal.hpp"
#include "mrs/planner/validate.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <string_view>
#include <variant>

namespace mrs::planner {
namespace {

using core::Error;
using core::Failure;

std::string render(const std::string& name, const std::vector<Value>& args) {
  std::string out = name + "(";
  for (std::size_t i = 0; i < args.size(); ++i) out += (i ? ", " : "") + args[i].to_string();
  return out + ")";
}

/// What a search has built so far: the projection with the effects of the steps planned, the
/// steps, and the last step of each robot and object (what a new step waits for).
/// A search branches by copying it: the steps are shared, and the maps are flat (a handful of
/// short ids).
struct Trace {
  /// id -> the id of its last step, in the order they first acted.
  class Last {
   public:
    [[nodiscard]] const std::string* find(const std::string& id) const {
      for (const auto& [k, v] : entries_) {
        if (k == id) return &v;
      }
      return nullptr;
    }
    void set(const std::string& id, const std::string& step) {
      for (auto& [k, v] : entries_) {
        if (k == id) {
          v = step;
          return;
        }
      }
      entries_.emplace_back(id, step);
    }

   private:
    std::vector<std::pair<std::string, std::string>> entries_;
  };
  Projection world;
  std::vector<std::shared_ptr<const PlanStep>> steps;
  std::vector<std::shared_ptr<const causal::Effect>> effects;
  Last last_of_robot;
  Last last_of_object;

  [[nodiscard]] const PlanStep& step(std::size_t i) const { return *steps[i]; }
  [[nodiscard]] std::vector<PlanStep> copy_steps() const {
    std::vector<PlanStep> out;
    out.reserve(steps.size());
    for (const auto& x : steps) out.push_back(*x);
    return out;
  }
};

/// The steps a repair (a child pattern invoked for constraint `cause`) emitted.
struct ChildRange {
  std::string cause;
  std::size_t begin, end;
};

/// State shared by the frames of one search.
struct Run {
  const PatternSet& patterns;
  const core::Kinematics& kin;
  const TaskView& task;
  const SolverOptions& options;
  Trace tr;
  std::vector<ExplanationEntry> explanation;
  int invocations = 0;
  const Pins* pins = nullptr;      ///< choices fixed in advance (a plan the search found, a test's)
  Pins chosen;                     ///< of each frame that finished: its variables' values
  std::vector<std::string> chain;  // "pattern.Constraint" of the repairs in progress
  std::vector<std::string> active;  // signatures of the frames in progress
  bool explain = true;              // write the explanation (alternatives' searches do not)

  EvalContext ctx() const { return EvalContext{tr.world, kin, task, explain}; }
};

using causal::step_index;

/// Steps of the children ranges that nothing else in their range waits for.
std::vector<std::string> sinks(const Trace& tr, const std::vector<ChildRange>& ranges,
                               const std::string& cause) {
  std::vector<std::string> out;
  std::vector<char> waited;
  for (const auto& r : ranges) {
    if (!cause.empty() && r.cause != cause) continue;
    waited.assign(r.end - r.begin, 0);
    for (std::size_t i = r.begin; i < r.end; ++i) {
      for (const auto& a : tr.step(i).after) {
        const std::size_t j = step_index(a);
        if (j >= r.begin && j < r.end) waited[j - r.begin] = 1;
      }
    }
    for (std::size_t i = r.begin; i < r.end; ++i) {
      if (!waited[i - r.begin]) out.push_back(tr.step(i).id);
    }
  }
  return out;
}

/// Instantiates the step templates (all expressions against the world before any step), then
/// applies them to the projection in order.
std::optional<std::string> emit_steps(const Pattern& p, int level, const std::vector<Value>& values,
                                      const std::vector<ChildRange>& ranges,
                                      const core::Kinematics& kin, const TaskView& task,
                                      bool explain, Trace& tr, std::vector<std::string>& emitted) {
  struct Ready {
    const StepTemplate* t;
    PlanStep step;
    int robot;
    int object;
  };
  std::vector<Ready> ready;
  ready.reserve(p.steps.size());
  const EvalContext ctx{tr.world, kin, task, explain};
  auto one = [&](const Expr& e) -> core::Result<Value> {
    if (e.kind == Expr::Kind::kVariable) return values.at(static_cast<std::size_t>(e.variable));
    if (e.kind == Expr::Kind::kLiteral) return e.literal;
    auto v = evaluate(e, values, ctx);
    if (!v) return Failure{v.error()};
    if (v->size() != 1) return Failure{Error{e.text + " is a set"}};
    return std::move(v->front());
  };
  auto fail = [&](const StepTemplate& t, const std::string& why) -> std::optional<std::string> {
    return std::string("cannot make step ") + to_string(t.kind) +
           (t.label.empty() ? "" : " '" + t.label + "'") + ": " + why;
  };
  for (const auto& t : p.steps) {
    if (t.when) {
      auto w = one(*t.when);
      if (!w) return fail(t, w.error().message);
      if (!w->is_bool()) return fail(t, "'when' is not true or false");
      if (!w->flag()) continue;
    }
    auto robot = one(t.robot);
    if (!robot) return fail(t, robot.error().message);
    if (robot->is_none()) continue;  // e.g. holder() of an object nobody holds
    Ready r{&t, {}, tr.world.robot_index(robot->is_id() ? robot->id() : ""), -1};
    if (r.robot < 0) return fail(t, "'" + robot->to_string() + "' is not a robot");
    r.step.robot = robot->id();
    r.step.kind = t.kind;
    r.step.pattern = p.name;
    r.step.level = level;
    r.step.duration_s = t.duration_s;
    auto object_of = [&](const Expr& e, std::string& id) -> std::optional<std::string> {
      auto o = one(e);
      if (!o) return fail(t, o.error().message);
      if (!o->is_id() || tr.world.object_index(o->id()) < 0)
        return fail(t, "'" + o->to_string() + "' is not an object");
      id = o->id();
      return std::nullopt;
    };
    switch (t.kind) {
      case StepKind::kMoveTo: {
        if (t.home) {
          r.step.target = tr.world.robot(r.robot).spec->home_tool_pose;
          break;
        }
        std::string obj;
        if (auto f = object_of(t.object, obj)) return f;
        const int o = tr.world.object_index(obj);
        if (t.weld_point) {
          std::string other;
          if (auto f = object_of(t.other, other)) return f;
          auto spot = weld_point(tr.world, o, tr.world.object_index(other));
          if (!spot)
            return fail(t, "the welding spots of " + obj + " and " + other + " do not meet");
          r.step.target = torch_pose(*spot, t.approach);
          r.step.target_of = {obj, other};
        } else {
          auto at = one(t.at);
          auto grip = one(t.grip);
          if (!at || !grip) return fail(t, (!at ? at.error() : grip.error()).message);
          if (!at->is_pose()) return fail(t, "'at' is not a pose");
          const auto* g = grip->is_id() ? tr.world.grip_point(o, grip->id()) : nullptr;
          if (!g) return fail(t, "no grip point " + grip->to_string() + " on " + obj);
          r.step.target = grip_tool_pose(at->pose(), *g, t.approach);
          r.step.target_of = {obj};
        }
        break;
      }
      case StepKind::kGrasp: {
        if (auto f = object_of(t.object, r.step.object)) return f;
        r.object = tr.world.object_index(r.step.object);
        break;
      }
      case StepKind::kRelease:
        break;
      case StepKind::kHold:
        break;
      case StepKind::kWeld:
        if (auto f = object_of(t.object, r.step.object)) return f;
        if (auto f = object_of(t.other, r.step.other)) return f;
        {
          auto c = one(t.composite);
          if (!c || !c->is_id()) return fail(t, "the composite needs an id");
          r.step.composite = c->id();
        }
        break;
    }
    ready.push_back(std::move(r));
  }
  // The grip point a grasp uses: the pattern's ?grip_point, if it has one.
  const int gp = p.variable("?grip_point");
  std::vector<std::pair<const std::string*, std::string>> labelled;  // label -> step id
  std::string previous;
  bool first = true;
  // Causes some step waits for explicitly ("*": all of them).
  std::vector<std::string_view> claimed;
  for (const auto& t : p.steps) {
    if (!t.after) continue;
    for (const auto& a : *t.after) {
      if (a == "repairs") claimed.emplace_back("*");
      if (a.rfind("repairs:", 0) == 0) claimed.emplace_back(std::string_view(a).substr(8));
    }
  }
  const auto is_claimed = [&](std::string_view cause) {
    return std::find(claimed.begin(), claimed.end(), cause) != claimed.end();
  };
  std::vector<char> seen;  // scratch of `precedes`
  for (auto& r : ready) {
    PlanStep& s = r.step;
    s.id = "s" + std::to_string(tr.steps.size() + 1);
    auto add = [&](const std::string& id) {
      if (!id.empty() && std::find(s.after.begin(), s.after.end(), id) == s.after.end())
        s.after.push_back(id);
    };
    if (r.t->after) {
      for (const auto& a : *r.t->after) {
        if (a == "repairs") {
          for (const auto& x : sinks(tr, ranges, "")) add(x);
        } else if (a.rfind("repairs:", 0) == 0) {
          for (const auto& x : sinks(tr, ranges, a.substr(8))) add(x);
        } else {
          for (const auto& [label, id] : labelled) {
            if (*label == a) add(id);
          }
        }
      }
    } else {
      add(previous);
    }
    if (first && !is_claimed("*")) {
      for (const auto& range : ranges) {
        if (is_claimed(range.cause)) continue;
        for (const auto& x : sinks(tr, ranges, range.cause)) add(x);
      }
    }
    first = false;
    // A robot does one thing at a time; an object is worked on in order.
    if (const auto* last = tr.last_of_robot.find(s.robot)) add(*last);
    const auto& rs = tr.world.robot(r.robot);
    if (s.kind == StepKind::kRelease && rs.holding >= 0)
      s.object = tr.world.object(rs.holding).spec->id;
    if (s.kind == StepKind::kMoveTo && rs.holding >= 0)
      s.object = tr.world.object(rs.holding).spec->id;
    for (const auto* o : {&s.object, &s.other}) {
      if (o->empty()) continue;
      if (const auto* last = tr.last_of_object.find(*o); last && !tr.steps.empty()) {
        // Moves of a held object are ordered by its holder already.
        if (s.kind != StepKind::kMoveTo) add(*last);
      }
    }
    // What it needs of the steps of other robots and patterns.
    const causal::Touch touched = causal::touch(s, tr.world);
    causal::waits(tr.effects, tr.world, s, touched, [&](std::size_t i) {
      const std::string& id = tr.step(i).id;
      if (std::find(s.after.begin(), s.after.end(), id) != s.after.end()) return;
      const auto after_of = [&](std::size_t j) -> const std::vector<std::string>& {
        return tr.step(j).after;
      };
      if (!causal::precedes(i, s.after, tr.steps.size(), after_of, seen)) s.after.push_back(id);
    });
    // Estimated timing.
    double start = 0;
    for (const auto& a : s.after) {
      if (const std::size_t j = step_index(a); j < tr.steps.size())
        start = std::max(start, tr.step(j).end_s);
    }
    double duration = s.duration_s;
    if (s.kind == StepKind::kMoveTo) {
      duration = kin.travel_time_s(s.robot, rs.tool, s.target);
      if (!std::isfinite(duration)) {
        return fail(
            *r.t, s.robot + " cannot reach the target of this move " + Value(s.target).to_string());
      }
    }
    s.start_s = start;
    s.end_s = start + duration;
    // Effects on the projection.
    auto effect = std::make_shared<causal::Effect>();
    effect->touch = touched;
    for (const int o : touched.changes)
      effect->changes.push_back({o, causal::state_of(tr.world, o), {}});
    switch (s.kind) {
      case StepKind::kMoveTo:
        tr.world.move_tool(r.robot, s.target);
        break;
      case StepKind::kGrasp:
        s.grip_point = gp >= 0 ? values[static_cast<std::size_t>(gp)].to_string() : "";
        tr.world.grasp(r.robot, r.object, s.grip_point);
        break;
      case StepKind::kRelease:
        tr.world.release(r.robot);
        break;
      case StepKind::kHold:
        break;
      case StepKind::kWeld:
        effect->touch.made = tr.world.weld(tr.world.object_index(s.object),
                                           tr.world.object_index(s.other), s.composite);
        effect->changes.push_back({effect->touch.made, {}, {}});
        break;
    }
    for (auto& c : effect->changes) c.after = causal::state_of(tr.world, c.object);
    tr.effects.push_back(std::move(effect));
    tr.last_of_robot.set(s.robot, s.id);
    for (const auto* o : {&s.object, &s.other, &s.composite}) {
      if (!o->empty()) tr.last_of_object.set(*o, s.id);
    }
    if (!r.t->label.empty()) {
      auto it = std::find_if(labelled.begin(), labelled.end(),
                             [&](const auto& l) { return *l.first == r.t->label; });
      if (it == labelled.end()) {
        labelled.emplace_back(&r.t->label, s.id);
      } else {
        it->second = s.id;
      }
    }
    previous = s.id;
    emitted.push_back(s.id);
    tr.steps.push_back(std::make_shared<const PlanStep>(std::move(s)));
  }
  return std::nullopt;
}

/// Keeps of `cands` only the value `pins` fixes for variable `var` of frame `key`, if it fixes one.
void pin(const Pins& pins, const std::string& key, const std::string& var,
         std::vector<Value>& cands) {
  const auto frame = pins.find(key);
  if (frame == pins.end()) return;
  const auto value = frame->second.find(var);
  if (value == frame->second.end()) return;
  std::erase_if(cands, [&](const Value& c) { return c.to_string() != value->second; });
}

using Inputs = std::vector<std::pair<std::string, std::vector<Value>>>;

/// A pattern with its inputs, to tell a rule cycle (the same invocation while it is still being
/// planned): ids as they are, poses and numbers to the micrometre.
std::string invocation_key(const std::string& pattern, const Inputs& inputs) {
  std::string out = pattern;
  const auto number = [&](double x) { out += std::to_string(std::llround(x * 1e6)) + ","; };
  for (const auto& [name, values] : inputs) {
    out += " " + name + "=";
    for (const auto& v : values) {
      if (v.is_id()) {
        out += v.id();
      } else if (v.is_pose()) {
        for (int i = 0; i < 3; ++i) number(v.pose().translation()[i]);
        const Eigen::Quaterniond q(v.pose().linear());
        for (int i = 0; i < 4; ++i) number(q.coeffs()[i]);
      } else if (v.is_number()) {
        number(v.number());
      } else {
        out += v.to_string();
      }
      out += ";";
    }
  }
  return out;
}

using Outcome = std::variant<PlanNode, UserRequest>;

class Frame {
 public:
  Frame(Run& run, const Pattern& p, std::vector<std::pair<std::string, std::vector<Value>>> inputs,
        int level, std::string cause, std::string key)
      : run_(run), p_(p), inputs_(std::move(inputs)), level_(level), key_(std::move(key)) {
    node_.pattern = p.name;
    node_.level = level;
    node_.order = ++run.invocations;
    node_.cause = std::move(cause);
  }

  Outcome solve() {
    const auto n = p_.variables.size();
    values_.assign(n, Value());
    cands_.assign(n, {});
    idx_.assign(n, 0);
    var_changed_at_.assign(n, 0);
    furthest_.assign(n, {-1, {}});
    for (std::size_t i = 0; i < n; ++i) {
      if (auto fail = assign(static_cast<int>(i))) return *fail;
    }
    // Reserve the robots this pattern needs while its repairs are planned.
    std::vector<int> reserved;
    for (int v : p_.reserve) {
      const auto& val = values_[static_cast<std::size_t>(v)];
      const int r = val.is_id() ? run_.tr.world.robot_index(val.id()) : -1;
      if (r >= 0 && !run_.tr.world.robot(r).reserved) reserved.push_back(r);
    }
    std::optional<Outcome> out;
    std::size_t ci = 0;
    int checks = 0;
    int repaired = -1;  // the constraint whose repair just ran
    // A constraint that held, on variables that have not changed since, in a world no repair has
    // changed since, still holds: after a reassignment it is not checked again.
    std::vector<long> held_at(p_.constraints.size(), -1);
    auto still_holds = [&](std::size_t k) {
      if (held_at[k] < 0 || held_at[k] < world_changed_at_) return false;
      const auto& reads = p_.constraints[k].reads;
      return std::none_of(reads.begin(), reads.end(), [&](int v) {
        return var_changed_at_[static_cast<std::size_t>(v)] > held_at[k];
      });
    };
    while (!out && ci < p_.constraints.size()) {
      if (still_holds(ci)) {
        ++ci;
        continue;
      }
      if (++checks > 20000) {
        out = request(p_.constraints[ci], {}, "",
                      "the search checked 20000 constraints without a plan");
        break;
      }
      const auto& c = p_.constraints[ci];
      auto args = arguments(c);
      if (!args) {
        out = request(c, {}, "", "cannot evaluate " + c.name + ": " + args.error().message);
        break;
      }
      Check check = c.def->check(*args, run_.ctx());
      ExplanationEntry e{p_.name,
                         level_,
                         run_.explain ? render(c.name, *args) : c.name,
                         check.holds,
                         run_.explain ? check.detail : std::string(),
                         "",
                         ""};
      if (!check.holds && c.bypassable &&
          (run_.options.bypass.count(c.name) || run_.task.bypass.count(c.name))) {
        e.rule = "bypass";
        e.solution = run_.task.bypassed_by.empty() ? "bypassed by the operator"
                                                   : "bypassed by " + run_.task.bypassed_by;
        check.holds = true;
      }
      if (check.holds) {
        run_.explanation.push_back(std::move(e));
        held_at[ci] = ++stamp_;
        ++ci;
        repaired = -1;
        continue;
      }
      held_at[ci] = -1;
      // For each choice in hand, the check that got furthest while it was made: what a
      // candidate is rejected for when it runs out (not merely the last check it failed).
      for (std::size_t v = 0; v < furthest_.size(); ++v) {
        if (cands_[v].size() > 1 && static_cast<long>(ci) >= furthest_[v].first)
          furthest_[v] = {static_cast<long>(ci), check.detail};
      }
      switch (c.rule.kind) {
        case Rule::Kind::kReassign: {
          e.rule = "reassign";
          for (int v : c.rule.reassign)
            e.rule += " " + p_.variables[static_cast<std::size_t>(v)].name;
          const std::string rejected = check.detail;
          auto next = advance(c.rule.reassign, rejected, ci);
          if (!next) {
            e.solution = "no candidate left";
            run_.explanation.push_back(std::move(e));
            out = exhausted(c, check);
            break;
          }
          if (auto fail = std::get_if<UserRequest>(&*next)) {
            run_.explanation.push_back(std::move(e));
            out = *fail;
            break;
          }
          e.solution = std::get<std::string>(*next);
          run_.explanation.push_back(std::move(e));
          ci = 0;  // check again from the top what the new values may change
          repaired = -1;
          break;
        }
        case Rule::Kind::kInvoke: {
          e.rule = "invoke " + c.rule.pattern;
          if (repaired == static_cast<int>(ci)) {
            e.solution = "the repair did not make it hold";
            run_.explanation.push_back(std::move(e));
            out = request(
                c, check.objects, "",
                c.name + " still does not hold after " + c.rule.pattern + ": " + check.detail);
            break;
          }
          const std::size_t at = run_.explanation.size();
          run_.explanation.push_back(std::move(e));
          for (int r : reserved) run_.tr.world.set_reserved(r, true);
          auto sub = invoke(c, check);
          for (int r : reserved) run_.tr.world.set_reserved(r, false);
          if (auto fail = std::get_if<UserRequest>(&sub)) {
            run_.explanation[at].solution = c.rule.pattern + " could not be planned";
            out = *fail;
            break;
          }
          auto& child = std::get<PlanNode>(sub);
          run_.explanation[at].solution = c.rule.pattern + " planned at level " +
                                          std::to_string(child.level) + " (order " +
                                          std::to_string(child.order) + ")";
          node_.children.push_back(std::move(child));
          child_ranges_.push_back({c.name, sub_begin_, run_.tr.steps.size()});
          repaired = static_cast<int>(ci);
          world_changed_at_ = ++stamp_;
          break;
        }
        case Rule::Kind::kAskUser: {
          e.rule = "ask_user";
          e.solution = "handed to the operator";
          run_.explanation.push_back(std::move(e));
          out = request(c, check.objects, "", message(c.rule.message, check));
          break;
        }
      }
    }
    if (out) return *out;
    for (std::size_t i = 0; i < p_.variables.size(); ++i) {
      node_.bindings.emplace_back(p_.variables[i].name, values_[i].to_string());
      if (p_.variables[i].source != VariableDecl::Source::kValue)
        run_.chosen[key_][p_.variables[i].name] = values_[i].to_string();
    }
    if (auto fail = emit()) return *fail;
    return std::move(node_);
  }

 private:
  /// Computes variable `i` (its candidates, first not excluded) from the current values.
  std::optional<UserRequest> assign(int i) {
    const auto& v = p_.variables[static_cast<std::size_t>(i)];
    std::vector<Value> cands;
    if (v.source == VariableDecl::Source::kInput) {
      auto it = std::find_if(inputs_.begin(), inputs_.end(),
                             [&](const auto& kv) { return kv.first == v.name; });
      if (it != inputs_.end()) {
        cands = it->second;
      } else if (v.fallback) {
        cands = {*v.fallback};
      } else {
        return variable_request(v.name, "input " + v.name + " is not bound");
      }
    } else {
      auto r = evaluate(v.expr, values_, run_.ctx());
      if (!r)
        return variable_request(v.name, v.name + " = " + v.expr.text + ": " + r.error().message);
      cands = std::move(*r);
    }
    if (run_.pins) pin(*run_.pins, key_, v.name, cands);
    if (cands.empty()) {
      return variable_request(
          v.name, "no candidate for " + v.name + " (" +
                      (v.source == VariableDecl::Source::kInput ? "input" : v.expr.text) +
                      " gives none)");
    }
    cands_[static_cast<std::size_t>(i)] = std::move(cands);
    idx_[static_cast<std::size_t>(i)] = 0;
    values_[static_cast<std::size_t>(i)] = cands_[static_cast<std::size_t>(i)].front();
    var_changed_at_[static_cast<std::size_t>(i)] = ++stamp_;
    return std::nullopt;
  }

  /// Advances the variables of a reassign rule like an odometer (the first listed turns
  /// fastest); recomputes the variables that depend on what changed. Returns what it did, a
  /// request if a dependent variable has no candidate, or nothing when every one ran out.
  std::optional<std::variant<std::string, UserRequest>> advance(const std::vector<int>& vars,
                                                                const std::string& why,
                                                                std::size_t by) {
    for (std::size_t k = 0; k < vars.size(); ++k) {
      const auto v = static_cast<std::size_t>(vars[k]);
      auto& far = furthest_[v];
      const bool further = far.first > static_cast<long>(by);
      rejected_[v].push_back(values_[v].to_string() + ": " + (further ? far.second : why));
      rejected_by_[v].push_back(further ? static_cast<std::size_t>(far.first) : by);
      far = {-1, {}};
      if (idx_[v] + 1 < cands_[v].size()) {
        ++idx_[v];
        values_[v] = cands_[v][idx_[v]];
        var_changed_at_[v] = ++stamp_;
        std::vector<int> changed = {vars[k]};
        for (std::size_t j = 0; j < k; ++j) {  // the faster ones start over
          const auto w = static_cast<std::size_t>(vars[j]);
          idx_[w] = 0;
          values_[w] = cands_[w].front();
          var_changed_at_[w] = ++stamp_;
          furthest_[w] = {-1, {}};
          changed.push_back(vars[j]);
        }
        if (auto fail = recompute(changed)) return *fail;
        return p_.variables[v].name + " := " + values_[v].to_string();
      }
    }
    return std::nullopt;
  }

  std::optional<UserRequest> recompute(std::vector<int>& changed) {
    for (std::size_t i = 0; i < p_.variables.size(); ++i) {
      const auto& d = p_.variables[i].depends_on;
      const bool hit = std::any_of(d.begin(), d.end(), [&](int x) {
        return std::find(changed.begin(), changed.end(), x) != changed.end();
      });
      if (!hit) continue;
      if (auto fail = assign(static_cast<int>(i))) return fail;
      changed.push_back(static_cast<int>(i));
    }
    return std::nullopt;
  }

  core::Result<Args> arguments(const ConstraintUse& c) {
    Args args;
    args.reserve(c.args.size());
    for (const auto& a : c.args) {
      // Most arguments are variables or literals: no evaluation, no allocation.
      if (a.kind == Expr::Kind::kVariable) {
        args.push_back(values_[static_cast<std::size_t>(a.variable)]);
        continue;
      }
      if (a.kind == Expr::Kind::kLiteral) {
        args.push_back(a.literal);
        continue;
      }
      auto v = evaluate(a, values_, run_.ctx());
      if (!v) return Failure{v.error()};
      if (v->size() != 1) return Failure{Error{a.text + " is a set"}};
      args.push_back(std::move(v->front()));
    }
    return args;
  }

  Outcome invoke(const ConstraintUse& c, const Check& check) {
    const auto* target = run_.patterns.find(c.rule.pattern);
    Inputs inputs;
    for (const auto& [name, e] : c.rule.bind) {
      auto v = evaluate(e, values_, run_.ctx());
      if (!v)
        return request(c, check.objects, "",
                       "cannot bind " + name + " for " + c.rule.pattern + ": " + v.error().message);
      inputs.emplace_back(name, std::move(*v));
    }
    const std::string signature = invocation_key(c.rule.pattern, inputs);
    if (std::find(run_.active.begin(), run_.active.end(), signature) != run_.active.end()) {
      return request(c, check.objects, "",
                     "rule cycle: " + c.name + " invokes " + c.rule.pattern +
                         " with the same bindings as a pattern still being planned");
    }
    if (level_ + 1 > run_.options.max_depth) {
      return request(c, check.objects, "",
                     "the depth limit (" + std::to_string(run_.options.max_depth) +
                         " levels) was reached repairing " + c.name);
    }
    if (run_.invocations >= run_.options.max_invocations) {
      return request(
          c, check.objects, "",
          "the search invoked " + std::to_string(run_.invocations) + " patterns without a plan");
    }
    run_.chain.push_back(p_.name + "." + c.name);
    struct Pop {
      Run& r;
      ~Pop() { r.chain.pop_back(); }
    } pop{run_};
    run_.active.push_back(signature);
    sub_begin_ = run_.tr.steps.size();
    Frame child(run_, *target, std::move(inputs), level_ + 1, c.name,
                key_ + "/" + c.name + ">" + c.rule.pattern);
    auto out = child.solve();
    run_.active.pop_back();
    return out;
  }

  std::string message(const std::string& tmpl, const Check& check) const {
    std::string out = tmpl.empty() ? check.detail : tmpl;
    for (std::size_t i = 0; i < p_.variables.size(); ++i) {
      const std::string token = "{" + p_.variables[i].name + "}";
      for (auto pos = out.find(token); pos != std::string::npos; pos = out.find(token, pos)) {
        out.replace(pos, token.size(), values_[i].to_string());
      }
    }
    if (!tmpl.empty() && !check.detail.empty()) out += " (" + check.detail + ")";
    return out;
  }

  UserRequest request(const ConstraintUse& c, std::vector<std::string> objects,
                      std::string variable, std::string msg) const {
    UserRequest u;
    u.pattern = p_.name;
    u.level = level_;
    u.constraint = c.name;
    u.variable = std::move(variable);
    u.objects = std::move(objects);
    u.message = std::move(msg);
    u.bypassable = c.bypassable;
    u.chain = run_.chain;
    u.chain.push_back(p_.name + "." + c.name);
    return u;
  }

  UserRequest variable_request(const std::string& var, std::string msg) const {
    UserRequest u;
    u.pattern = p_.name;
    u.level = level_;
    u.variable = var;
    u.message = std::move(msg);
    u.chain = run_.chain;
    return u;
  }

  UserRequest exhausted(const ConstraintUse& c, const Check& check) {
    const int outer = c.rule.reassign.empty() ? -1 : c.rule.reassign.back();
    std::string var = outer >= 0 ? p_.variables[static_cast<std::size_t>(outer)].name : "";
    // The constraint that decided: of the checks that rejected each candidate, the one that
    // got furthest through the pattern (the last in order); ties go to the later candidate.
    // But a check the operator's answer can fix leads: a robot marked unavailable, then a
    // change by hand, then a bypassable constraint, before what no answer fixes (reach).
    const ConstraintUse* decided = &c;
    std::size_t lead = 0;  // the candidate whose reason comes first
    bool fixable = false;
    if (outer >= 0) {
      const auto rank = [](const ConstraintUse& u) {
        if (u.def && u.def->fix == ConstraintDef::Fix::kRobotAvailable) return 0;
        if (u.def && u.def->fix == ConstraintDef::Fix::kByHand) return 1;
        return u.bypassable ? 2 : 3;
      };
      std::size_t best = 0;
      bool any = false;
      const auto& by_of = rejected_by_[static_cast<std::size_t>(outer)];
      for (std::size_t k = 0; k < by_of.size(); ++k) {
        const auto by = by_of[k];
        if (by >= p_.constraints.size()) continue;
        const auto& u = p_.constraints[by];
        if (!any || rank(u) < rank(p_.constraints[best]) ||
            (rank(u) == rank(p_.constraints[best]) && by >= best)) {
          best = by;
          lead = k;
          any = true;
        }
      }
      if (any) decided = &p_.constraints[best];
      fixable = rank(*decided) < 3;
    }
    std::string msg =
        decided == &c
            ? p_.name + " finds no value of " + var + " for which " + c.name + " holds"
            : p_.name + " finds no value of " + var + " that passes every check; " +
                  (fixable ? "what an answer can fix: " : "the furthest any got: ") + decided->name;
    if (outer >= 0) {
      msg += ": ";
      const auto& rej = rejected_[static_cast<std::size_t>(outer)];
      if (lead < rej.size()) msg += rej[lead];
      for (std::size_t i = 0; i < rej.size(); ++i) {
        if (i != lead) msg += (msg.back() == ' ' ? "" : "; ") + rej[i];
      }
    }
    auto objects = check.objects;
    if (outer >= 0) {
      for (const auto& v : cands_[static_cast<std::size_t>(outer)]) {
        if (v.is_id() && std::find(objects.begin(), objects.end(), v.id()) == objects.end())
          objects.push_back(v.id());
      }
    }
    return request(*decided, std::move(objects), std::move(var), std::move(msg));
  }

  std::optional<UserRequest> emit() {
    if (auto e = emit_steps(p_, level_, values_, child_ranges_, run_.kin, run_.task, run_.explain,
                            run_.tr, node_.steps)) {
      return variable_request("", std::move(*e));
    }
    return std::nullopt;
  }

  Run& run_;
  const Pattern& p_;
  std::vector<std::pair<std::string, std::vector<Value>>> inputs_;
  int level_;
  std::string key_;
  PlanNode node_;
  std::vector<Value> values_;
  std::vector<std::vector<Value>> cands_;
  std::vector<std::size_t> idx_;
  std::map<std::size_t, std::vector<std::string>> rejected_;
  std::map<std::size_t, std::vector<std::size_t>> rejected_by_;  // the constraint, by position
  std::vector<ChildRange> child_ranges_;
  std::size_t sub_begin_ = 0;
  long stamp_ = 0;             // counts checks, value changes and repairs
  long world_changed_at_ = 0;  // stamp of the last repair
  std::vector<long> var_changed_at_;
  /// Per variable: the position and detail of the furthest check that failed since its value
  /// was last set.
  std::vector<std::pair<long, std::string>> furthest_;
};

/// What makes two plans the same plan: each step's robot, kind, object and target (to the mm).
void sign(std::string& out, const PlanStep& s) {
  out += s.robot;
  out += ':';
  out += to_string(s.kind);
  out += ':';
  out += s.object;
  for (int i = 0; i < 3; ++i) {
    out += ':';
    out += std::to_string(std::lround(s.target.translation()[i] * 1000));
  }
  out += '|';
}

/// The branch-and-bound search over every joint choice (docs/patterns.md, "Backtracking and the
/// best plans"). It walks the frames as the thesis's search does: the constraints in their
/// order, a repair's sub-pattern planned on the projection before its constraint is checked
/// again, the steps emitted when every constraint holds. What differs: a variable with
/// candidates is a choice point, taken when a constraint (or a repair, or the steps) first
/// reads it, and a constraint that fails with no repair ends the branch where the thesis would
/// reassign. A sub-plan's solutions are continued one at a time (continuation passing), so a
/// constraint that fails later goes back to every earlier choice, in sibling and parent
/// sub-plans alike, with their effects on the projection undone (each branch has its own copy).
/// The partial schedule's makespan only grows as steps are added: it is the bound. A plan it
/// finds is its bindings (`Pins`), its steps and its frames: the best is rebuilt by the thesis's
/// search with the bindings fixed (which writes its explanation), the others are made from the
/// steps and frames as found (the same plan: PlanSearchTest.AnAlternativeIsThePlanItsChoicesMake).
class Explorer {
  struct Chosen;

 public:
  struct Found {
    double makespan_s = 0;
    Pins pins;
    std::string signature;
    /// The orderings the arm check added to it (applied again to the rebuilt plan).
    std::vector<ArmsCleared::Ordering> orderings;
    /// The plan itself, as the thesis's search would rebuild it from `pins` (without the
    /// explanation): its steps (orderings added) and its frames.
    std::vector<PlanStep> steps;
    std::shared_ptr<const Chosen> frames;
    int invocations = 0;

    /// The plan tree of `frames`: each frame under the one its key extends, in invocation order.
    [[nodiscard]] PlanNode tree() const {
      std::vector<const Chosen*> all;
      for (const Chosen* c = frames.get(); c; c = c->next.get()) all.push_back(c);
      std::sort(all.begin(), all.end(),
                [](const Chosen* a, const Chosen* b) { return a->order < b->order; });
      auto node = [](const Chosen& c) {
        PlanNode n;
        n.pattern = c.pattern->name;
        n.level = c.level;
        n.order = c.order;
        n.cause = c.cause ? *c.cause : "";
        for (std::size_t i = 0; i < c.all.size(); ++i)
          n.bindings.emplace_back(c.pattern->variables[i].name, c.all[i].to_string());
        n.steps = c.steps;
        return n;
      };
      // Depth first: a frame's children are the later frames one level down whose key
      // extends its own, up to the next frame at its level or above.
      std::size_t at = 0;
      auto build = [&](auto&& self) -> PlanNode {
        const Chosen& c = *all[at++];
        PlanNode n = node(c);
        while (at < all.size() && all[at]->level > c.level &&
               all[at]->key.rfind(c.key + "/", 0) == 0)
          n.children.push_back(self(self));
        return n;
      };
      return all.empty() ? PlanNode{} : build(build);
    }
  };

  Explorer(const PatternSet& patterns, const core::Kinematics& kin, const TaskView& task,
           const SolverOptions& options, std::size_t keep)
      : patterns_(patterns), kin_(kin), task_(task), options_(options), keep_(keep) {
    if (options_.max_seconds > 0) {
      deadline_ = std::chrono::steady_clock::now() +
                  std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(options_.max_seconds));
    }
  }

  /// A plan found before the search (the thesis's first answer): it counts, and bounds.
  void seed(Found f) { offer(std::move(f)); }

  void run(const Pattern& root,
           const std::vector<std::pair<std::string, std::vector<Value>>>& inputs,
           const Projection& world) {
    State st{Trace{world, {}, {}, {}}, {}, nullptr, 0, 0};
    auto in = std::make_shared<Inputs>(inputs.begin(), inputs.end());
    st.active.push_back(std::hash<std::string>{}(invocation_key(root.name, *in)));
    Branch f = start(root, std::move(in), 1, root.name, st);
    const Cont leaf = [this, &root, &world](State& s) {
      ++report_.plans;
      if (!promising(s.makespan_s)) return;
      // A plan the list has (the first answer, found again) is not checked again: orderings
      // change no signature.
      std::string sig;
      for (const auto& x : s.tr.steps) sign(sig, *x);
      if (listed(sig)) return;
      // The arms along the plan: orderings make it longer, or no order keeps them apart.
      ArmsCleared cleared;
      double makespan = s.makespan_s;
      std::vector<PlanStep> steps = s.tr.copy_steps();
      if (options_.check_arms || !task_.keep_apart.empty()) {
        cleared = clear_arms(steps, world, kin_, task_.keep_apart, options_.check_arms);
        report_.arm_checks += cleared.checks;
        if (cleared.failure) {
          dead_at(&root, kArms, s.progress + 1);  // a whole plan: furthest of all
          return;
        }
        for (const auto& x : steps) makespan = std::max(makespan, x.end_s);
        if (!promising(makespan)) return;
      }
      Pins pins;
      for (const Chosen* c = s.chosen.get(); c; c = c->next.get()) {
        auto& frame = pins[c->key];
        for (const auto& [var, value] : c->values) frame.emplace(var, value.to_string());
      }
      offer(Found{makespan, std::move(pins), std::move(sig), std::move(cleared.added),
                  std::move(steps), s.chosen, s.frames});
    };
    check_from(f, 0, -1, st, leaf);
    report_.exhausted = !stopped_;
  }

  [[nodiscard]] const std::vector<Found>& found() const noexcept { return found_; }
  [[nodiscard]] SearchReport report() const {
    SearchReport r = report_;
    const auto name = [](const DeadEnd& d) { return d.first->name + "." + *d.second; };
    for (const auto& [at, n] : dead_ends_) r.dead_ends[name(at)] += n;
    if (decided_.first) r.decided = name(decided_);
    return r;
  }

 private:
  /// The values of a frame that finished, on a list shared by the branches that go on from it.
  struct Chosen {
    std::string key;
    std::vector<std::pair<std::string, Value>> values;
    std::shared_ptr<const Chosen> next;
    // The frame as a node of the plan tree (the thesis's search makes the same node from the
    // same choices: Found::tree).
    const Pattern* pattern = nullptr;
    int level = 1;
    int order = 1;
    const std::string* cause = nullptr;  // the parent's constraint; null for the root
    std::vector<Value> all;              // every variable's value, in the pattern's order
    std::vector<std::string> steps;      // the ids of the steps it emitted itself
  };
  /// What one branch has built: it is copied where the search branches.
  struct State {
    Trace tr;
    /// Hashes of the invocation keys of the frames in progress (rule cycles): cheap to copy.
    std::vector<std::size_t> active;
    std::shared_ptr<const Chosen> chosen;
    long progress = 0;  // constraints that held on the way here
    double makespan_s = 0;
    int frames = 1;  // frames started on the way here (the root is 1): their order
  };
  /// One pattern being planned, on one branch.
  struct Branch {
    const Pattern* p = nullptr;
    int level = 1;
    std::string key;
    std::shared_ptr<const Inputs> inputs;
    std::shared_ptr<const Projection> begin;  // the world as the frame began: variables' values
    int order = 1;
    const std::string* cause = nullptr;
    std::vector<Value> values;
    std::vector<char> state;  // kUnset, kOne (values[i]) or kDomain (domain[i])
    std::vector<std::vector<Value>> domain;
    std::vector<ChildRange> ranges;
  };
  using Cont = std::function<void(State&)>;
  using Then = std::function<void(Branch&, State&)>;

  Branch start(const Pattern& p, std::shared_ptr<const Inputs> inputs, int level, std::string key,
               const State& st) const {
    Branch f;
    f.p = &p;
    f.level = level;
    f.key = std::move(key);
    f.inputs = std::move(inputs);
    f.begin = std::make_shared<const Projection>(st.tr.world);
    f.values.assign(p.variables.size(), Value());
    f.state.assign(p.variables.size(), 0);
    f.domain.assign(p.variables.size(), {});
    return f;
  }

  bool stop() {
    if (stopped_) return true;
    if (options_.progress && options_.progress_every > 0 && report_.nodes >= next_progress_) {
      next_progress_ = report_.nodes + options_.progress_every;
      if (report_.nodes > 0) options_.progress(task_, report_);
    }
    if (report_.nodes >= options_.max_nodes) {
      stopped_ = true;
      report_.stopped_by = "the node budget (" + std::to_string(options_.max_nodes) + " nodes)";
    } else if (deadline_ && (report_.nodes & 63) == 0 &&
               std::chrono::steady_clock::now() > *deadline_) {
      stopped_ = true;
      report_.stopped_by = "the time cap (" + fmt_seconds(options_.max_seconds) + ")";
    }
    return stopped_;
  }
  static std::string fmt_seconds(double s) {
    std::string out = std::to_string(s);
    while (out.size() > 1 && out.back() == '0') out.pop_back();
    if (!out.empty() && out.back() == '.') out.pop_back();
    return out + " s";
  }

  /// A branch ended at `what` (a constraint's or a variable's name, or kSteps: both live as
  /// long as the patterns). Counted by address; named in report().
  void dead(const Branch& f, const std::string& what, const State& st) {
    dead_at(f.p, what, st.progress);
  }
  void dead_at(const Pattern* p, const std::string& what, long progress) {
    const DeadEnd at{p, &what};
    ++dead_ends_[at];
    if (progress > furthest_ || !decided_.first) {
      furthest_ = progress;
      decided_ = at;
    }
  }
  static inline const std::string kSteps = "steps";
  static inline const std::string kArms = "ArmsClear";

  /// Whether a branch whose schedule already takes `makespan_s` can still make the list.
  [[nodiscard]] bool promising(double makespan_s) const {
    return found_.size() < keep_ || makespan_s < found_.back().makespan_s - 1e-9;
  }

  [[nodiscard]] bool listed(const std::string& signature) const {
    return std::any_of(found_.begin(), found_.end(),
                       [&](const Found& g) { return g.signature == signature; });
  }

  void offer(Found f) {
    if (listed(f.signature)) return;  // the same plan by another way
    if (!promising(f.makespan_s)) return;
    auto at = std::upper_bound(found_.begin(), found_.end(), f.makespan_s,
                               [](double m, const Found& g) { return m < g.makespan_s - 1e-9; });
    found_.insert(at, std::move(f));
    if (found_.size() > keep_) found_.pop_back();
  }

  enum : char { kUnset = 0, kOne = 1, kDomain = 2 };

  /// Computes variable `i`'s candidates (its dependencies fixed first); one candidate is its
  /// value, several its domain, none a dead end.
  void candidates_of(Branch& f, int i, State& st, const Then& then) {
    const auto k = static_cast<std::size_t>(i);
    const auto& v = f.p->variables[k];
    for (int d : v.depends_on) {
      if (f.state[static_cast<std::size_t>(d)] != kOne) {
        choose_value(f, d, st, [&](Branch& g, State& s) { candidates_of(g, i, s, then); });
        return;
      }
    }
    std::vector<Value> cands;
    if (v.source == VariableDecl::Source::kInput) {
      auto it = std::find_if(f.inputs->begin(), f.inputs->end(),
                             [&](const auto& kv) { return kv.first == v.name; });
      if (it != f.inputs->end()) {
        cands = it->second;
      } else if (v.fallback) {
        cands = {*v.fallback};
      }
    } else {
      const EvalContext ctx{*f.begin, kin_, task_, false};
      if (auto r = evaluate(v.expr, f.values, ctx)) cands = std::move(*r);
    }
    if (!options_.pins.empty()) pin(options_.pins, f.key, v.name, cands);
    if (cands.empty()) {
      dead(f, v.name, st);
      return;
    }
    if (cands.size() == 1) {
      f.values[k] = std::move(cands.front());
      f.state[k] = kOne;
    } else {
      f.domain[k] = std::move(cands);
      f.state[k] = kDomain;
    }
    then(f, st);
  }

  /// Gives variable `i` one value: `then` is called for each value of its domain, each with
  /// its own copy of the frame and the state (the choice point).
  void choose_value(Branch& f, int i, State& st, const Then& then) {
    const auto k = static_cast<std::size_t>(i);
    if (f.state[k] == kUnset) {
      candidates_of(f, i, st, [&](Branch& g, State& s) { choose_value(g, i, s, then); });
      return;
    }
    if (f.state[k] == kOne) {
      then(f, st);
      return;
    }
    const auto domain = std::move(f.domain[k]);
    f.domain[k].clear();
    f.state[k] = kOne;
    for (std::size_t n = 0; n < domain.size(); ++n) {
      if (stop()) return;
      ++report_.nodes;
      if (n + 1 == domain.size()) {  // the last takes the frame and the state as they are
        f.values[k] = domain[n];
        then(f, st);
        return;
      }
      Branch g = f;
      State s = st;
      g.values[k] = domain[n];
      then(g, s);
    }
  }

  /// The first variable of `vars` that is not `wanted` yet (unset, or not one value), or -1.
  [[nodiscard]] static int lacking(const Branch& f, const std::vector<int>& vars, char wanted) {
    for (int v : vars) {
      const char s = f.state[static_cast<std::size_t>(v)];
      if (s == kUnset || (wanted == kOne && s != kOne)) return v;
    }
    return -1;
  }

  /// Whether constraint `c` holds with the frame's values (a domain variable's value set to
  /// the candidate being tried).
  bool holds(const Branch& f, const ConstraintUse& c, const State& st) {
    ++report_.nodes;
    const EvalContext ctx{st.tr.world, kin_, task_, false};
    Args& args = scratch_;  // reused: a check allocates no argument list
    args.clear();
    for (const auto& a : c.args) {
      if (a.kind == Expr::Kind::kVariable) {
        args.push_back(f.values[static_cast<std::size_t>(a.variable)]);
        continue;
      }
      if (a.kind == Expr::Kind::kLiteral) {
        args.push_back(a.literal);
        continue;
      }
      auto x = evaluate(a, f.values, ctx);
      if (!x || x->size() != 1) return false;
      args.push_back(std::move(x->front()));
    }
    const Check check = c.def->check(args, ctx);
    if (check.holds) return true;
    if (c.bypassable && (options_.bypass.count(c.name) || task_.bypass.count(c.name))) return true;
    if (!check.proven) ++report_.unproven;
    return false;
  }

  /// Checks frame `f`'s constraints from `ci` on; `repaired` is the constraint whose repair
  /// just ran. `k` continues the frame above once this one has emitted its steps.
  ///
  /// A variable with several candidates stays a domain while the constraints that read it
  /// (and nothing else) only narrow it: checked at the same point of the search with the same
  /// world, each candidate gets the answer its own branch would get, and what happens in between
  /// (a repair's sub-plan) is planned once for all of them. It becomes a choice point when a
  /// repair, the reserved robots, a second domain in the same constraint or the steps need its
  /// value.
  void check_from(Branch& f, std::size_t ci, int repaired, State& st, const Cont& k) {
    const Pattern& p = *f.p;
    while (true) {
      if (stop()) return;
      if (ci == p.constraints.size()) {
        finish(f, st, k);
        return;
      }
      const auto& c = p.constraints[ci];
      const auto again = [&, ci, repaired](Branch& g, State& s) {
        check_from(g, ci, repaired, s, k);
      };
      if (int v = lacking(f, c.reads, kDomain); v >= 0) {
        candidates_of(f, v, st, again);
        return;
      }
      // The domains this constraint reads: a repair needs one value of each; of several, all
      // but the largest become choices.
      int narrow = -1;
      for (int v : c.reads) {
        if (f.state[static_cast<std::size_t>(v)] != kDomain) continue;
        if (narrow < 0) {
          narrow = v;
          continue;
        }
        const auto size = [&](int x) { return f.domain[static_cast<std::size_t>(x)].size(); };
        choose_value(f, size(v) < size(narrow) ? v : narrow, st, again);
        return;
      }
      if (narrow >= 0 && c.rule.kind == Rule::Kind::kInvoke) {
        choose_value(f, narrow, st, again);
        return;
      }
      if (narrow >= 0) {
        const auto n = static_cast<std::size_t>(narrow);
        std::vector<Value> kept;
        for (auto& candidate : f.domain[n]) {
          f.values[n] = candidate;
          if (holds(f, c, st)) {
            kept.push_back(std::move(candidate));
          } else {
            dead(f, c.name, st);
          }
        }
        if (kept.empty()) return;
        if (kept.size() == 1) {
          f.values[n] = std::move(kept.front());
          f.domain[n].clear();
          f.state[n] = kOne;
        } else {
          f.domain[n] = std::move(kept);
        }
      } else if (!holds(f, c, st)) {
        if (c.rule.kind != Rule::Kind::kInvoke || repaired == static_cast<int>(ci)) {
          dead(f, c.name, st);
          return;
        }
        invoke(f, ci, st, k);
        return;
      }
      ++st.progress;
      ++ci;
      repaired = -1;
    }
  }

  void invoke(Branch& f, std::size_t ci, State& st, const Cont& k) {
    const Pattern& p = *f.p;
    const auto& c = p.constraints[ci];
    // The repair's inputs, and the robots this pattern reserves while it is planned.
    const auto again = [&, ci](Branch& g, State& s) { check_from(g, ci, -1, s, k); };
    if (int v = lacking(f, c.rule.reads, kOne); v >= 0) {
      choose_value(f, v, st, again);
      return;
    }
    if (int v = lacking(f, p.reserve, kDomain); v >= 0) {
      candidates_of(f, v, st, again);
      return;
    }
    const auto* target = patterns_.find(c.rule.pattern);
    auto inputs = std::make_shared<Inputs>();
    const EvalContext ctx{st.tr.world, kin_, task_, false};
    for (const auto& [name, e] : c.rule.bind) {
      auto v = evaluate(e, f.values, ctx);
      if (!v) {
        dead(f, c.name, st);
        return;
      }
      inputs->emplace_back(name, std::move(*v));
    }
    const std::size_t signature = std::hash<std::string>{}(invocation_key(c.rule.pattern, *inputs));
    if (std::find(st.active.begin(), st.active.end(), signature) != st.active.end() ||
        f.level + 1 > options_.max_depth) {
      dead(f, c.name, st);
      return;
    }
    // A reserved robot takes no part in the sub-plans. One still to choose (a domain) is not
    // reserved while they are planned; afterwards, the robots they used leave its domain.
    std::vector<int> reserved, deferred;
    for (int v : p.reserve) {
      if (f.state[static_cast<std::size_t>(v)] == kDomain) {
        deferred.push_back(v);
        continue;
      }
      const auto& val = f.values[static_cast<std::size_t>(v)];
      const int r = val.is_id() ? st.tr.world.robot_index(val.id()) : -1;
      if (r >= 0 && !st.tr.world.robot(r).reserved) {
        st.tr.world.set_reserved(r, true);
        reserved.push_back(r);
      }
    }
    st.active.push_back(signature);
    const std::size_t begin = st.tr.steps.size();
    Branch child = start(*target, std::move(inputs), f.level + 1,
                         f.key + "/" + c.name + ">" + c.rule.pattern, st);
    child.order = ++st.frames;
    child.cause = &c.name;
    const Cont back = [&, ci, begin, reserved, deferred](State& s) {
      for (int r : reserved) s.tr.world.set_reserved(r, false);
      s.active.pop_back();
      Branch g = f;
      for (int v : deferred) {
        auto& d = g.domain[static_cast<std::size_t>(v)];
        std::erase_if(d, [&](const Value& robot) {
          return std::any_of(
              s.tr.steps.begin() + static_cast<std::ptrdiff_t>(begin), s.tr.steps.end(),
              [&](const auto& x) { return robot.is_id() && x->robot == robot.id(); });
        });
        if (d.empty()) {
          dead(g, p.variables[static_cast<std::size_t>(v)].name, s);
          return;
        }
      }
      g.ranges.push_back({c.name, begin, s.tr.steps.size()});
      check_from(g, ci, static_cast<int>(ci), s, k);
    };
    check_from(child, 0, -1, st, back);
  }

  /// Every variable gets one value, then the steps are emitted and the frame above goes on.
  void finish(Branch& f, State& st, const Cont& k) {
    for (std::size_t i = 0; i < f.p->variables.size(); ++i) {
      if (f.state[i] == kOne) continue;
      choose_value(f, static_cast<int>(i), st, [&](Branch& g, State& s) { finish(g, s, k); });
      return;
    }
    const std::size_t before = st.tr.steps.size();
    std::vector<std::string> emitted;
    if (auto e =
            emit_steps(*f.p, f.level, f.values, f.ranges, kin_, task_, false, st.tr, emitted)) {
      dead(f, kSteps, st);
      return;
    }
    for (std::size_t i = before; i < st.tr.steps.size(); ++i)
      st.makespan_s = std::max(st.makespan_s, st.tr.step(i).end_s);
    if (!promising(st.makespan_s)) return;  // bound: this branch cannot beat the list
    auto chosen = std::make_shared<Chosen>();
    chosen->key = f.key;
    for (std::size_t i = 0; i < f.p->variables.size(); ++i) {
      if (f.p->variables[i].source != VariableDecl::Source::kValue)
        chosen->values.emplace_back(f.p->variables[i].name, f.values[i]);
    }
    chosen->pattern = f.p;
    chosen->level = f.level;
    chosen->order = f.order;
    chosen->cause = f.cause;
    chosen->all = f.values;
    chosen->steps = std::move(emitted);
    chosen->next = std::move(st.chosen);
    st.chosen = std::move(chosen);
    k(st);
  }

  const PatternSet& patterns_;
  const core::Kinematics& kin_;
  const TaskView& task_;
  const SolverOptions& options_;
  std::size_t keep_;
  std::optional<std::chrono::steady_clock::time_point> deadline_;
  bool stopped_ = false;
  Args scratch_;
  using DeadEnd = std::pair<const Pattern*, const std::string*>;
  std::map<DeadEnd, long> dead_ends_;
  DeadEnd decided_{nullptr, nullptr};
  long next_progress_ = 0;
  long furthest_ = -1;
  SearchReport report_;
  std::vector<Found> found_;
};

/// The explanation's entry for an ordering the arm check added.
ExplanationEntry ordering_entry(const std::string& pattern, ArmsCleared::Ordering o) {
  ExplanationEntry e;
  e.pattern = pattern;
  e.constraint = "ArmsClear";
  e.holds = true;
  e.detail = std::move(o.why);
  e.rule = "order";
  e.solution = o.step + " waits for " + o.waits_for;
  return e;
}

/// Sequential and critical-path times of the estimated schedule.
void finish_times(Plan& p) {
  p.makespan_s = 0;
  p.sequential_s = 0;
  for (const auto& s : p.steps) {
    p.makespan_s = std::max(p.makespan_s, s.end_s);
    p.sequential_s += s.end_s - s.start_s;
  }
}

/// The joint values each move is planned with (the configurations the arms were checked in):
/// the executing robot is sent them.
void with_joints(Plan& p, const core::Kinematics& kin) {
  for (auto& s : p.steps) {
    if (s.kind != StepKind::kMoveTo) continue;
    if (auto q = kin.joints(s.robot, s.target)) s.joints = std::move(*q);
  }
}

/// Runs the plan validator on a plan: marks it, or counts it in `report` (and logs why).
bool validated(Plan& p, const Projection& world, SearchReport& report) {
  if (p.status != Plan::Status::kPlanned) return true;
  const auto v = validate(p, world);
  if (v.ok()) {
    p.validated = true;
    return true;
  }
  if (report.invalid++ == 0) report.invalid_fault = v.faults.front().message;
  for (const auto& f : v.faults) spdlog::error("plan validation (a planner bug): {}", f.message);
  return false;
}

std::string signature(const Plan& p) {
  std::string out;
  for (const auto& s : p.steps) sign(out, s);
  return out;
}

}  // namespace

std::optional<std::string> keep_motions_apart(
    Plan& plan, const std::set<std::pair<std::string, std::string>>& keep_apart) {
  if (keep_apart.empty() || plan.steps.empty()) return std::nullopt;
  // Only the robots' time lines matter (no geometry): a cell of the plan's robots.
  auto model = std::make_shared<core::WorkcellModel>();
  for (const auto& s : plan.steps) {
    const bool known = std::any_of(model->robots.begin(), model->robots.end(),
                                   [&](const core::RobotSpec& r) { return r.id == s.robot; });
    if (known) continue;
    core::RobotSpec r;
    r.id = s.robot;
    model->robots.push_back(std::move(r));
  }
  struct NoGeometry final : core::Kinematics {
    bool reachable(const std::string&, const Eigen::Isometry3d&) const override { return false; }
    double travel_time_s(const std::string&, const Eigen::Isometry3d&,
                         const Eigen::Isometry3d&) const override {
      return std::numeric_limits<double>::infinity();
    }
  } none;
  auto steps = plan.steps;
  const Projection world(model);
  auto cleared = clear_arms(steps, world, none, keep_apart, false);
  if (cleared.failure) return cleared.failure;
  plan.steps = std::move(steps);
  for (auto& o : cleared.added)
    plan.explanation.push_back(ordering_entry(plan.pattern, std::move(o)));
  finish_times(plan);
  return std::nullopt;
}

const char* to_string(Plan::Status s) noexcept {
  switch (s) {
    case Plan::Status::kPlanned:
      return "planned";
    case Plan::Status::kNeedsUser:
      return "needs_user";
    case Plan::Status::kFailed:
      return "failed";
  }
  return "?";
}

core::Result<Invocation> dispatch(const PatternSet& patterns, const TaskView& task,
                                  const Projection& world, const core::Kinematics& kin) {
  const int first = task.objects.empty() ? -1 : world.object_index(task.objects.front());
  for (const auto& rule : patterns.dispatch()) {
    if (rule.task != task.action) continue;
    if (!rule.kind.empty() && (first < 0 || world.object(first).spec->kind != rule.kind)) continue;
    if (!rule.destination.empty()) {
      if (first < 0) continue;
      const auto goal = world.object(first).wireframe.translation();
      const bool in = std::any_of(world.model().locations.begin(), world.model().locations.end(),
                                  [&](const core::LocationSpec& l) {
                                    return l.kind == rule.destination && l.contains(goal);
                                  });
      if (!in) continue;
    }
    Invocation call{rule.pattern, {}};
    const EvalContext ctx{world, kin, task};
    for (const auto& [name, e] : rule.bind) {
      auto v = evaluate(e, {}, ctx);
      if (!v)
        return Failure{Error{"dispatching " + task.action + " to " + rule.pattern + ": " + name +
                             " = " + e.text + ": " + v.error().message}};
      if (v->empty()) return Failure{Error{name + " = " + e.text + " is empty"}};
      call.inputs.emplace_back(name, std::move(*v));
    }
    return call;
  }
  std::string objects;
  for (const auto& o : task.objects) objects += (objects.empty() ? "" : ", ") + o;
  return Failure{Error{"no dispatch rule for " + task.action + " of " +
                       (objects.empty() ? "nothing" : objects)}};
}

Solver::Solver(const PatternSet& patterns, const core::Kinematics& kinematics,
               SolverOptions options)
    : patterns_(patterns), kinematics_(kinematics), options_(std::move(options)) {}

namespace {

/// Whether `object` is one of the task's or made of one (a composite of a task's part).
bool belongs_to(const Projection& w, int object, const TaskView& task) {
  const auto& spec = *w.object(object).spec;
  for (const auto& t : task.objects) {
    if (spec.id == t) return true;
    if (std::find(spec.parts.begin(), spec.parts.end(), t) != spec.parts.end()) return true;
  }
  return false;
}

/// `plan` with the put-down plans' steps before its own: ids renumbered, the task's first steps
/// waiting for the put-downs' last (the task was planned on the cell as they leave it).
void after_put_downs(Plan& plan, const std::vector<Plan>& put_downs, const Projection& world) {
  std::vector<PlanStep> steps;
  std::vector<std::string> ends;  // the put-downs' steps nothing of theirs waits for
  for (const auto& d : put_downs) {
    const std::size_t base = steps.size();
    std::map<std::string, std::string> id;
    for (const auto& s : d.steps) id[s.id] = "s" + std::to_string(steps.size() + 1 + id.size());
    std::set<std::string> waited;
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
  auto renamed = [&](const std::string& x) {
    const std::size_t i = step_index(x);
    return i == std::string::npos ? x : "s" + std::to_string(i + 1 + shift);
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
      for (auto& id : x.steps) id = "s" + std::to_string(step_index(id) + 1 + at);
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

}  // namespace

Plan Solver::plan(const TaskView& task, const Projection& world) const {
  auto call = dispatch(patterns_, task, world, kinematics_);
  if (!call) {
    Plan p;
    p.action = task.action;
    p.status = Plan::Status::kFailed;
    p.failure = call.error().message;
    return p;
  }
  return plan(*call, task, world);
}

Plan Solver::plan(const Invocation& call, const TaskView& task, const Projection& world) const {
  // A robot that holds an object the task does not need (an obstacle it was carrying away when
  // the task was interrupted) puts it down first: dispatch's `Put_Down` rule, if there is one.
  std::vector<Plan> put_downs;
  std::vector<ExplanationEntry> why;
  Projection w = world;
  for (int r = 0; r < static_cast<int>(w.robots().size()); ++r) {
    const auto& rs = w.robot(r);
    if (rs.holding < 0 || !rs.spec->available || belongs_to(w, rs.holding, task)) continue;
    const std::string held = w.object(rs.holding).spec->id;
    const TaskView put{"Put_Down", {held}, {}, {}, {}};
    auto put_call = dispatch(patterns_, put, w, kinematics_);
    if (!put_call) continue;  // no rule: the task is planned with the robot holding it
    SolverOptions o = options_;
    o.alternatives = 0;
    o.pins.clear();
    Plan d = Solver(patterns_, kinematics_, o).plan_call(*put_call, put, w);
    ExplanationEntry e;
    e.pattern = put_call->pattern;
    e.constraint = "Put_Down(" + held + ")";
    e.detail = rs.spec->id + " holds " + held + ", which " + task.action + " does not need";
    if (d.status != Plan::Status::kPlanned) {
      e.holds = false;
      e.rule = "invoke " + put_call->pattern;
      e.solution =
          "no plan puts it down: " + (d.user_request ? d.user_request->message : d.failure);
      why.push_back(std::move(e));
      continue;
    }
    e.holds = true;
    e.rule = "invoke " + put_call->pattern;
    e.solution = "put down first, in " + std::to_string(d.steps.size()) + " steps";
    why.push_back(std::move(e));
    w = apply(d, w);
    put_downs.push_back(std::move(d));
  }
  Plan p = plan_call(call, task, w);
  p.explanation.insert(p.explanation.begin(), why.begin(), why.end());
  if (put_downs.empty()) return p;
  // The put-downs' steps before the task's, in every plan offered; each validated again.
  auto merged = [&](Plan& x) {
    if (x.status != Plan::Status::kPlanned) return true;
    after_put_downs(x, put_downs, world);
    x.validated = false;
    return validated(x, world, p.search);
  };
  std::erase_if(p.alternatives, [&](Plan& a) { return !merged(a); });
  if (!merged(p)) {
    p.status = Plan::Status::kFailed;
    p.failure = "the plan failed validation (a planner bug): " + p.search.invalid_fault;
    p.steps.clear();
  }
  with_joints(p, kinematics_);
  for (auto& a : p.alternatives) with_joints(a, kinematics_);
  return p;
}

Plan Solver::plan_call(const Invocation& call, const TaskView& task,
                       const Projection& world) const {
  const auto* root = patterns_.find(call.pattern);
  if (!root) {
    Plan p;
    p.action = task.action;
    p.pattern = call.pattern;
    p.failure = "no pattern '" + call.pattern + "'";
    return p;
  }
  // The thesis's search: the candidates in their order, the rules as they are. With `pins`,
  // only the pinned values (a plan the branch-and-bound search found, rebuilt).
  auto search = [&](const Pins& pins, bool explain, Pins* chosen) {
    Run run{patterns_, kinematics_, task, options_, Trace{world, {}, {}, {}}, {}, 0, &pins,
            {},        {},          {},   explain};
    Inputs inputs;
    for (const auto& [n, v] : call.inputs) inputs.emplace_back(n, v);
    run.active.push_back(invocation_key(call.pattern, inputs));
    Frame frame(run, *root, std::move(inputs), 1, "", call.pattern);
    auto out = frame.solve();
    Plan p;
    p.action = task.action;
    p.pattern = call.pattern;
    p.explanation = std::move(run.explanation);
    p.invocations = run.invocations;
    if (auto* u = std::get_if<UserRequest>(&out)) {
      p.status = Plan::Status::kNeedsUser;
      p.user_request = *u;
      p.tree.pattern = call.pattern;
    } else {
      p.status = Plan::Status::kPlanned;
      p.tree = std::move(std::get<PlanNode>(out));
      p.steps = run.tr.copy_steps();
    }
    finish_times(p);
    if (chosen) *chosen = std::move(run.chosen);
    return p;
  };
  // The arms along a plan the search made: orderings where two would meet (explained), or the
  // operator's request when no order keeps them apart.
  long arm_checks = 0;
  const bool check_arms = options_.check_arms || !task.keep_apart.empty();
  // What the check found, written into the plan.
  auto cleared_as = [&](Plan& p, ArmsCleared cleared) {
    if (cleared.failure) {
      UserRequest u;
      u.pattern = call.pattern;
      u.constraint = "ArmsClear";
      u.objects = task.objects;
      u.message = "the arms would collide: " + *cleared.failure;
      ExplanationEntry e;
      e.pattern = call.pattern;
      e.constraint = "ArmsClear";
      e.holds = false;
      e.detail = *cleared.failure;
      e.rule = "ask_user";
      e.solution = "no order of the motions keeps the arms apart";
      p.explanation.push_back(std::move(e));
      p.status = Plan::Status::kNeedsUser;
      p.user_request = std::move(u);
      p.steps.clear();
      p.tree = PlanNode{};
      p.tree.pattern = call.pattern;
      finish_times(p);
      return;
    }
    for (auto& o : cleared.added)
      p.explanation.push_back(ordering_entry(call.pattern, std::move(o)));
    finish_times(p);
  };
  auto clear = [&](Plan& p) {
    if (p.status != Plan::Status::kPlanned || !check_arms) return;
    auto cleared = clear_arms(p.steps, world, kinematics_, task.keep_apart, options_.check_arms);
    arm_checks += cleared.checks;
    cleared_as(p, std::move(cleared));
  };
  // A plan the search found and checked, rebuilt: the orderings it found, without a second check.
  auto reorder = [&](Plan& p, std::vector<ArmsCleared::Ordering> orderings) {
    if (p.status != Plan::Status::kPlanned || !check_arms) return;
    auto find = [&](const std::string& id) {
      return std::find_if(p.steps.begin(), p.steps.end(),
                          [&](const PlanStep& x) { return x.id == id; });
    };
    for (const auto& o : orderings) {
      if (find(o.step) == p.steps.end() || find(o.waits_for) == p.steps.end())
        return clear(p);  // (not expected: the same steps)
    }
    for (const auto& o : orderings) find(o.step)->after.push_back(o.waits_for);
    reschedule(p.steps);
    ArmsCleared cleared;
    cleared.added = std::move(orderings);
    cleared_as(p, std::move(cleared));
  };
  Pins first_pins;
  Plan first = search(options_.pins, true, &first_pins);
  clear(first);
  if (!options_.backtrack) {
    first.search.arm_checks = arm_checks;
    with_joints(first, kinematics_);
    first.search.exhausted = false;  // nothing beyond the first answer was searched
    first.search.stopped_by = "backtracking off";
    if (first.status == Plan::Status::kPlanned && !validated(first, world, first.search)) {
      first.status = Plan::Status::kFailed;
      first.failure = "the plan failed validation (a planner bug): " + first.search.invalid_fault;
      first.steps.clear();
    }
    return first;
  }

  // Backtracking and the best plans: branch and bound over every joint choice, bounded by the
  // best `alternatives + 1` makespans so far; the first answer counts as found.
  const auto keep = static_cast<std::size_t>(std::max(0, options_.alternatives)) + 1;
  Explorer explorer(patterns_, kinematics_, task, options_, keep);
  const std::string first_signature = signature(first);
  if (first.status == Plan::Status::kPlanned)
    explorer.seed({first.makespan_s, first_pins, first_signature});
  explorer.run(*root, call.inputs, world);
  SearchReport report = explorer.report();

  std::vector<Plan> plans;
  bool best_is_first = false;
  const bool first_planned = first.status == Plan::Status::kPlanned;
  const int first_invocations = first.invocations;
  const double first_makespan_s = first.makespan_s;
  const std::string first_request =
      first.user_request ? first.user_request->message : first.failure;
  std::optional<std::size_t> first_at;
  for (const auto& f : explorer.found()) {
    if (first_planned && f.signature == first_signature) {
      best_is_first = plans.empty();
      first_at = plans.size();  // moved in below (found once: signatures are unique in the list)
      plans.emplace_back();
      continue;
    }
    if (!plans.empty()) {
      // An alternative: the plan as the search found and checked it (alternatives carry no
      // explanation, so there is nothing the thesis's search would add).
      Plan p;
      p.action = task.action;
      p.pattern = call.pattern;
      p.status = Plan::Status::kPlanned;
      p.tree = f.tree();
      p.steps = f.steps;
      p.invocations = f.invocations;
      finish_times(p);
      plans.push_back(std::move(p));
      continue;
    }
    // The best plan, with its explanation: the thesis's search with the choices fixed.
    Pins pins = f.pins;
    for (const auto& [key, vars] : options_.pins) {
      for (const auto& [var, value] : vars) pins[key][var] = value;
    }
    Plan p = search(pins, true, nullptr);
    if (p.status != Plan::Status::kPlanned) continue;  // (not expected: the same checks)
    if (signature(p) == f.signature) {
      reorder(p, f.orderings);
    } else {
      clear(p);  // (not expected: the pins make the plan the search found)
      if (p.status != Plan::Status::kPlanned) continue;
    }
    plans.push_back(std::move(p));
  }
  report.arm_checks += arm_checks;
  if (plans.empty()) {
    // No plan in the space searched: the first answer's request, and how far the search got.
    first.search = report;
    if (first.user_request) {
      std::string how =
          !report.exhausted ? "the search stopped at " + report.stopped_by + " without a plan"
          : report.unproven == 0
              ? "every choice was tried (" + std::to_string(report.nodes) + " search nodes)"
              : "no plan found within the inverse kinematics' budget: every choice was tried (" +
                    std::to_string(report.nodes) + " search nodes), but " +
                    std::to_string(report.unproven) +
                    " reach checks failed on poses the numerical solver found no configuration "
                    "for, which is not a proof";
      if (!report.decided.empty()) how += "; the check that got furthest: " + report.decided;
      first.user_request->message += " [" + how + "]";
    }
    return first;
  }
  if (first_at) plans[*first_at] = std::move(first);
  // Every plan is validated before it is offered; one that fails is a planner bug, dropped.
  std::erase_if(plans, [&](Plan& p) { return !validated(p, world, report); });
  if (plans.empty()) {
    Plan p;
    p.action = task.action;
    p.pattern = call.pattern;
    p.failure = "every plan found failed validation (a planner bug): " + report.invalid_fault;
    p.search = report;
    return p;
  }
  Plan best = std::move(plans.front());
  report.first_answer = best_is_first;
  best.invocations = first_invocations;
  if (!report.first_answer) {
    ExplanationEntry e;
    e.pattern = call.pattern;
    e.constraint = "search";
    e.holds = true;
    e.rule = "branch and bound";
    e.detail = first_planned ? "the first answer's estimated makespan was " +
                                   Value(first_makespan_s).to_string() + " s"
                             : "the first answer needed the operator: " + first_request;
    e.solution = "this plan, " + Value(best.makespan_s).to_string() + " s, found by searching " +
                 std::to_string(report.nodes) + " nodes";
    best.explanation.insert(best.explanation.begin(), std::move(e));
  }
  best.search = report;
  with_joints(best, kinematics_);
  for (std::size_t i = 1; i < plans.size(); ++i) {
    plans[i].explanation.clear();
    with_joints(plans[i], kinematics_);
    best.alternatives.push_back(std::move(plans[i]));
  }
  return best;
}

Projection Solver::apply(const Plan& plan, const Projection& world) const {
  Projection w = world;
  for (const auto& s : plan.steps) causal::apply(s, w);
  return w;
}

}  // namespace mrs::planner
