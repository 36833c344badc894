#include "mrs/planner/solver.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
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

/// State shared by the frames of one search.
struct Run {
  const PatternSet& patterns;
  const core::Kinematics& kin;
  const TaskView& task;
  const SolverOptions& options;
  Projection world;
  std::vector<PlanStep> steps;
  std::vector<ExplanationEntry> explanation;
  int invocations = 0;
  /// node key -> values a variable must not take ("?var=value"), for alternatives.
  std::map<std::string, std::set<std::string>> exclusions;
  /// (node key, variable, value) of every indirect choice made, for alternatives.
  std::vector<std::tuple<std::string, std::string, std::string>> choices;
  std::vector<std::string> chain;   // "pattern.Constraint" of the repairs in progress
  std::vector<std::string> active;  // signatures of the frames in progress
  std::map<std::string, std::string> last_of_robot;
  std::map<std::string, std::string> last_of_object;
  bool explain = true;  // write the explanation (alternatives' searches do not)

  EvalContext ctx() const { return EvalContext{world, kin, task, explain}; }
};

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
    for (std::size_t i = 0; i < n; ++i) {
      if (auto fail = assign(static_cast<int>(i))) return *fail;
    }
    // Reserve the robots this pattern needs while its repairs are planned.
    std::vector<int> reserved;
    for (int v : p_.reserve) {
      const auto& val = values_[static_cast<std::size_t>(v)];
      const int r = val.is_id() ? run_.world.robot_index(val.id()) : -1;
      if (r >= 0 && !run_.world.robot(r).reserved) reserved.push_back(r);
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
          for (int r : reserved) run_.world.set_reserved(r, true);
          auto sub = invoke(c, check);
          for (int r : reserved) run_.world.set_reserved(r, false);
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
          child_ranges_.push_back({c.name, sub_begin_, run_.steps.size()});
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
      if (cands_[i].size() > 1)
        run_.choices.emplace_back(key_, p_.variables[i].name, values_[i].to_string());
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
    if (auto ex = run_.exclusions.find(key_); ex != run_.exclusions.end() && cands.size() > 1) {
      std::erase_if(cands, [&](const Value& c) {
        return ex->second.count(v.name + "=" + c.to_string()) > 0;
      });
    }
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
      rejected_[v].push_back(values_[v].to_string() + ": " + why);
      rejected_by_[v].push_back(by);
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
    std::vector<std::pair<std::string, std::vector<Value>>> inputs;
    std::string signature = c.rule.pattern;
    for (const auto& [name, e] : c.rule.bind) {
      auto v = evaluate(e, values_, run_.ctx());
      if (!v)
        return request(c, check.objects, "",
                       "cannot bind " + name + " for " + c.rule.pattern + ": " + v.error().message);
      std::string text;
      for (const auto& x : *v) text += x.to_string() + ";";
      signature += " " + name + "=" + text;
      inputs.emplace_back(name, std::move(*v));
    }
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
    sub_begin_ = run_.steps.size();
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
    const ConstraintUse* decided = &c;
    if (outer >= 0) {
      std::size_t furthest = 0;
      bool any = false;
      for (const auto by : rejected_by_[static_cast<std::size_t>(outer)]) {
        if (!any || by >= furthest) furthest = by, any = true;
      }
      if (any && furthest < p_.constraints.size()) decided = &p_.constraints[furthest];
    }
    std::string msg =
        decided == &c ? p_.name + " finds no value of " + var + " for which " + c.name + " holds"
                      : p_.name + " finds no value of " + var +
                            " that passes every check; the furthest any got: " + decided->name;
    if (outer >= 0) {
      msg += ": ";
      const auto& rej = rejected_[static_cast<std::size_t>(outer)];
      for (std::size_t i = 0; i < rej.size(); ++i) msg += (i ? "; " : "") + rej[i];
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

  /// Steps of the children ranges that nothing else in their range waits for.
  std::vector<std::string> sinks(const std::string& cause) const {
    std::vector<std::string> out;
    for (const auto& r : child_ranges_) {
      if (!cause.empty() && r.cause != cause) continue;
      std::set<std::string> waited;
      for (std::size_t i = r.begin; i < r.end; ++i) {
        for (const auto& a : run_.steps[i].after) waited.insert(a);
      }
      for (std::size_t i = r.begin; i < r.end; ++i) {
        if (!waited.count(run_.steps[i].id)) out.push_back(run_.steps[i].id);
      }
    }
    return out;
  }

  /// Instantiates the step templates (all expressions against the world before any step), then
  /// applies them to the projection in order.
  std::optional<UserRequest> emit() {
    struct Ready {
      const StepTemplate* t;
      PlanStep step;
      int robot;
      int object;
    };
    std::vector<Ready> ready;
    auto ctx = run_.ctx();
    auto one = [&](const Expr& e) -> core::Result<Value> {
      auto v = evaluate(e, values_, ctx);
      if (!v) return Failure{v.error()};
      if (v->size() != 1) return Failure{Error{e.text + " is a set"}};
      return std::move(v->front());
    };
    auto fail = [&](const StepTemplate& t, const std::string& why) {
      UserRequest u =
          variable_request("", std::string("cannot make step ") + to_string(t.kind) +
                                   (t.label.empty() ? "" : " '" + t.label + "'") + ": " + why);
      return u;
    };
    for (const auto& t : p_.steps) {
      if (t.when) {
        auto w = one(*t.when);
        if (!w) return fail(t, w.error().message);
        if (!w->is_bool()) return fail(t, "'when' is not true or false");
        if (!w->flag()) continue;
      }
      auto robot = one(t.robot);
      if (!robot) return fail(t, robot.error().message);
      if (robot->is_none()) continue;  // e.g. holder() of an object nobody holds
      Ready r{&t, {}, run_.world.robot_index(robot->is_id() ? robot->id() : ""), -1};
      if (r.robot < 0) return fail(t, "'" + robot->to_string() + "' is not a robot");
      r.step.robot = robot->id();
      r.step.kind = t.kind;
      r.step.pattern = p_.name;
      r.step.level = level_;
      r.step.duration_s = t.duration_s;
      auto object_of = [&](const Expr& e, std::string& id) -> std::optional<UserRequest> {
        auto o = one(e);
        if (!o) return fail(t, o.error().message);
        if (!o->is_id() || run_.world.object_index(o->id()) < 0)
          return fail(t, "'" + o->to_string() + "' is not an object");
        id = o->id();
        return std::nullopt;
      };
      switch (t.kind) {
        case StepKind::kMoveTo: {
          if (t.home) {
            r.step.target = run_.world.robot(r.robot).spec->home_tool_pose;
            break;
          }
          std::string obj;
          if (auto f = object_of(t.object, obj)) return f;
          const int o = run_.world.object_index(obj);
          if (t.weld_point) {
            std::string other;
            if (auto f = object_of(t.other, other)) return f;
            auto p = weld_point(run_.world, o, run_.world.object_index(other));
            if (!p)
              return fail(t, "the welding spots of " + obj + " and " + other + " do not meet");
            r.step.target = torch_pose(*p, t.approach);
          } else {
            auto at = one(t.at);
            auto grip = one(t.grip);
            if (!at || !grip) return fail(t, (!at ? at.error() : grip.error()).message);
            if (!at->is_pose()) return fail(t, "'at' is not a pose");
            const auto* g = grip->is_id() ? run_.world.grip_point(o, grip->id()) : nullptr;
            if (!g) return fail(t, "no grip point " + grip->to_string() + " on " + obj);
            r.step.target = grip_tool_pose(at->pose(), *g, t.approach);
          }
          break;
        }
        case StepKind::kGrasp: {
          if (auto f = object_of(t.object, r.step.object)) return f;
          r.object = run_.world.object_index(r.step.object);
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
    const int gp = p_.variable("?grip_point");
    std::map<std::string, std::string> labelled;  // label -> step id
    std::string previous;
    bool first = true;
    std::set<std::string> claimed;  // causes some step waits for explicitly
    for (const auto& t : p_.steps) {
      if (!t.after) continue;
      for (const auto& a : *t.after) {
        if (a == "repairs") claimed.insert("*");
        if (a.rfind("repairs:", 0) == 0) claimed.insert(a.substr(8));
      }
    }
    for (auto& r : ready) {
      PlanStep& s = r.step;
      s.id = "s" + std::to_string(run_.steps.size() + 1);
      auto add = [&](const std::string& id) {
        if (!id.empty() && std::find(s.after.begin(), s.after.end(), id) == s.after.end())
          s.after.push_back(id);
      };
      if (r.t->after) {
        for (const auto& a : *r.t->after) {
          if (a == "repairs") {
            for (const auto& x : sinks("")) add(x);
          } else if (a.rfind("repairs:", 0) == 0) {
            for (const auto& x : sinks(a.substr(8))) add(x);
          } else if (auto it = labelled.find(a); it != labelled.end()) {
            add(it->second);
          }
        }
      } else {
        add(previous);
      }
      if (first && !claimed.count("*")) {
        for (const auto& range : child_ranges_) {
          if (claimed.count(range.cause)) continue;
          for (const auto& x : sinks(range.cause)) add(x);
        }
      }
      first = false;
      // A robot does one thing at a time; an object is worked on in order.
      if (auto it = run_.last_of_robot.find(s.robot); it != run_.last_of_robot.end())
        add(it->second);
      const auto& rs = run_.world.robot(r.robot);
      if (s.kind == StepKind::kRelease && rs.holding >= 0)
        s.object = run_.world.object(rs.holding).spec->id;
      if (s.kind == StepKind::kMoveTo && rs.holding >= 0)
        s.object = run_.world.object(rs.holding).spec->id;
      for (const auto* o : {&s.object, &s.other}) {
        if (o->empty()) continue;
        if (auto it = run_.last_of_object.find(*o);
            it != run_.last_of_object.end() && !run_.steps.empty()) {
          // Moves of a held object are ordered by its holder already.
          if (s.kind != StepKind::kMoveTo) add(it->second);
        }
      }
      // Estimated timing.
      double start = 0;
      for (const auto& a : s.after) {
        const auto& prev = run_.steps[static_cast<std::size_t>(std::stoul(a.substr(1)) - 1)];
        start = std::max(start, prev.end_s);
      }
      double duration = s.duration_s;
      if (s.kind == StepKind::kMoveTo) {
        duration = run_.kin.travel_time_s(s.robot, rs.tool, s.target);
        if (!std::isfinite(duration)) {
          return fail(*r.t, s.robot + " cannot reach the target of this move " +
                                Value(s.target).to_string());
        }
      }
      s.start_s = start;
      s.end_s = start + duration;
      // Effects on the projection.
      switch (s.kind) {
        case StepKind::kMoveTo:
          run_.world.move_tool(r.robot, s.target);
          break;
        case StepKind::kGrasp:
          s.grip_point = gp >= 0 ? values_[static_cast<std::size_t>(gp)].to_string() : "";
          run_.world.grasp(r.robot, r.object, s.grip_point);
          break;
        case StepKind::kRelease:
          run_.world.release(r.robot);
          break;
        case StepKind::kHold:
          break;
        case StepKind::kWeld:
          run_.world.weld(run_.world.object_index(s.object), run_.world.object_index(s.other),
                          s.composite);
          break;
      }
      run_.last_of_robot[s.robot] = s.id;
      for (const auto* o : {&s.object, &s.other, &s.composite}) {
        if (!o->empty()) run_.last_of_object[*o] = s.id;
      }
      if (!r.t->label.empty()) labelled[r.t->label] = s.id;
      previous = s.id;
      node_.steps.push_back(s.id);
      run_.steps.push_back(std::move(s));
    }
    return std::nullopt;
  }

  struct ChildRange {
    std::string cause;
    std::size_t begin, end;
  };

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
};

/// Sequential and critical-path times of the estimated schedule.
void finish_times(Plan& p) {
  p.makespan_s = 0;
  p.sequential_s = 0;
  for (const auto& s : p.steps) {
    p.makespan_s = std::max(p.makespan_s, s.end_s);
    p.sequential_s += s.end_s - s.start_s;
  }
}

std::string signature(const Plan& p) {
  std::string out;
  for (const auto& s : p.steps) {
    out += s.robot + ":" + to_string(s.kind) + ":" + s.object + ":" + Value(s.target).to_string() +
           "|";
  }
  return out;
}

}  // namespace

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
      if (v->size() != 1) return Failure{Error{name + " = " + e.text + " is a set"}};
      call.inputs.emplace_back(name, std::move(v->front()));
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
  const auto* root = patterns_.find(call.pattern);
  Plan best;
  best.action = task.action;
  best.pattern = call.pattern;
  if (!root) {
    best.failure = "no pattern '" + call.pattern + "'";
    return best;
  }
  auto search = [&](std::map<std::string, std::set<std::string>> exclusions, Run*& keep,
                    std::vector<std::unique_ptr<Run>>& runs, bool explain) {
    runs.push_back(std::make_unique<Run>(Run{patterns_,
                                             kinematics_,
                                             task,
                                             options_,
                                             world,
                                             {},
                                             {},
                                             0,
                                             std::move(exclusions),
                                             {},
                                             {},
                                             {},
                                             {},
                                             {},
                                             explain}));
    Run& run = *runs.back();
    std::vector<std::pair<std::string, std::vector<Value>>> inputs;
    std::string signature = call.pattern;
    for (const auto& [n, v] : call.inputs) {
      inputs.emplace_back(n, std::vector<Value>{v});
      signature += " " + n + "=" + v.to_string() + ";";
    }
    run.active.push_back(signature);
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
      p.steps = std::move(run.steps);
    }
    finish_times(p);
    keep = &run;
    return p;
  };
  std::vector<std::unique_ptr<Run>> runs;
  Run* first_run = nullptr;
  Plan first = search({}, first_run, runs, true);
  if (first.status != Plan::Status::kPlanned || options_.alternatives <= 0) return first;

  // Alternatives: the same search with one choice of the first plan excluded at a time.
  std::vector<Plan> plans;
  int invocations = first.invocations;
  std::set<std::string> seen = {signature(first)};
  const auto choices = first_run->choices;
  plans.push_back(std::move(first));
  // Alternatives' searches write no explanation (it is most of their cost); the one that wins
  // is searched again with it.
  std::vector<std::map<std::string, std::set<std::string>>> excluded = {{}};
  int searches = 0;
  for (const auto& [key, var, value] : choices) {
    if (searches++ >= options_.max_alternative_searches) break;
    Run* r = nullptr;
    std::map<std::string, std::set<std::string>> ex = {{key, {var + "=" + value}}};
    Plan alt = search(ex, r, runs, false);
    invocations += alt.invocations;
    if (alt.status != Plan::Status::kPlanned || !seen.insert(signature(alt)).second) continue;
    plans.push_back(std::move(alt));
    excluded.push_back(std::move(ex));
  }
  std::vector<std::size_t> order(plans.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return plans[a].makespan_s < plans[b].makespan_s - 1e-9;
  });
  if (order.front() != 0) {
    Run* r = nullptr;
    Plan again = search(excluded[order.front()], r, runs, true);
    invocations += again.invocations;
    plans[order.front()].explanation = std::move(again.explanation);
  }
  std::vector<Plan> sorted;
  for (auto i : order) sorted.push_back(std::move(plans[i]));
  plans = std::move(sorted);
  best = std::move(plans.front());
  for (std::size_t i = 1; i < plans.size() && static_cast<int>(i) <= options_.alternatives; ++i) {
    best.alternatives.push_back(std::move(plans[i]));
  }
  best.invocations = invocations;
  return best;
}

Projection Solver::apply(const Plan& plan, const Projection& world) const {
  Projection w = world;
  for (const auto& s : plan.steps) {
    const int r = w.robot_index(s.robot);
    if (r < 0) continue;
    switch (s.kind) {
      case StepKind::kMoveTo:
        w.move_tool(r, s.target);
        break;
      case StepKind::kGrasp:
        w.grasp(r, w.object_index(s.object), s.grip_point);
        break;
      case StepKind::kRelease:
        w.release(r);
        break;
      case StepKind::kHold:
        break;
      case StepKind::kWeld:
        w.weld(w.object_index(s.object), w.object_index(s.other), s.composite);
        break;
    }
  }
  return w;
}

}  // namespace mrs::planner
