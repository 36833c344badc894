#include "first_answer.hpp"

#include <algorithm>
#include <map>
#include <variant>

#include "plan_steps.hpp"

namespace mrs::planner {
namespace {

std::string render(const std::string& name, const std::vector<Value>& args) {
  std::string out = name + "(";
  for (std::size_t i = 0; i < args.size(); ++i) out += (i ? ", " : "") + args[i].to_string();
  return out + ")";
}

/// State shared by the frames of one search.
struct Run {
  const engine::Net& net;
  Trace tr;
  std::vector<ExplanationEntry> explanation;
  int invocations = 0;
  const Pins* pins = nullptr;      ///< choices fixed in advance (a plan the search found, a test's)
  Pins chosen;                     ///< of each frame that finished: its variables' values
  std::vector<std::string> chain;  // "pattern.Constraint" of the repairs in progress
  std::vector<std::size_t> active;  // invocation hashes of the frames in progress
  bool explain = true;              // write the explanation (alternatives' searches do not)

  [[nodiscard]] EvalContext ctx() const { return net.context(tr.world, explain); }
};

using Outcome = std::variant<PlanNode, UserRequest>;

/// The constraint checks one frame makes before it gives up.
constexpr int kMaxChecks = 20000;

/// One pattern being planned: its variables' values and candidates, its constraints checked in
/// order, its repairs' sub-plans.
class Frame {
 public:
  Frame(Run& run, const Pattern& p, engine::Inputs inputs, int level, std::string cause,
        std::string key)
      : run_(run),
        p_(p),
        inputs_(std::move(inputs)),
        level_(level),
        order_(++run.invocations),
        cause_(std::move(cause)),
        key_(std::move(key)) {}

  Outcome solve() {
    if (auto fail = assign_all()) return *fail;
    // Reserve the robots this pattern needs while its repairs are planned.
    for (int v : p_.reserve) {
      const int r = engine::reservable(values_[static_cast<std::size_t>(v)], run_.tr.world);
      if (r >= 0) reserved_.push_back(r);
    }
    held_at_.assign(p_.constraints.size(), -1);
    while (!out_ && ci_ < p_.constraints.size()) check();
    if (out_) return std::move(*out_);
    return finish();
  }

 private:
  std::optional<UserRequest> assign_all() {
    const auto n = p_.variables.size();
    values_.assign(n, Value());
    cands_.assign(n, {});
    idx_.assign(n, 0);
    var_changed_at_.assign(n, 0);
    furthest_.assign(n, {-1, {}});
    for (std::size_t i = 0; i < n; ++i) {
      if (auto fail = assign(static_cast<int>(i))) return fail;
    }
    return std::nullopt;
  }

  /// A constraint that held, on variables that have not changed since, in a world no repair has
  /// changed since, still holds: after a reassignment it is not checked again.
  [[nodiscard]] bool still_holds(std::size_t k) const {
    if (held_at_[k] < 0 || held_at_[k] < world_changed_at_) return false;
    const auto& reads = p_.constraints[k].reads;
    return std::none_of(reads.begin(), reads.end(), [&](int v) {
      return var_changed_at_[static_cast<std::size_t>(v)] > held_at_[k];
    });
  }

  /// Checks the constraint at `ci_`: on to the next when it holds, else its rule.
  void check() {
    if (still_holds(ci_)) {
      ++ci_;
      return;
    }
    const auto& c = p_.constraints[ci_];
    if (++checks_ > kMaxChecks) {
      out_ = request(
          c, {}, "",
          "the search checked " + std::to_string(kMaxChecks) + " constraints without a plan");
      return;
    }
    Args args;
    if (auto why = engine::Net::arguments(c, values_, run_.ctx(), args)) {
      out_ = request(c, {}, "", "cannot evaluate " + c.name + ": " + *why);
      return;
    }
    Check check = c.def->check(args, run_.ctx());
    ExplanationEntry e{p_.name,
                       level_,
                       run_.explain ? render(c.name, args) : c.name,
                       check.holds,
                       run_.explain ? check.detail : std::string(),
                       "",
                       ""};
    if (!check.holds && run_.net.bypassed(c)) {
      e.rule = "bypass";
      e.solution = run_.net.task().bypassed_by.empty()
                       ? "bypassed by the operator"
                       : "bypassed by " + run_.net.task().bypassed_by;
      check.holds = true;
    }
    if (check.holds) {
      run_.explanation.push_back(std::move(e));
      held_at_[ci_] = ++stamp_;
      ++ci_;
      repaired_ = -1;
      return;
    }
    held_at_[ci_] = -1;
    // For each choice in hand, the check that got furthest while it was made: what a
    // candidate is rejected for when it runs out (not merely the last check it failed).
    for (std::size_t v = 0; v < furthest_.size(); ++v) {
      if (cands_[v].size() > 1 && static_cast<long>(ci_) >= furthest_[v].first)
        furthest_[v] = {static_cast<long>(ci_), check.detail};
    }
    switch (c.rule.kind) {
      case Rule::Kind::kReassign:
        return reassign(c, check, std::move(e));
      case Rule::Kind::kInvoke:
        return repair(c, check, std::move(e));
      case Rule::Kind::kAskUser:
        e.rule = "ask_user";
        e.solution = "handed to the operator";
        run_.explanation.push_back(std::move(e));
        out_ = request(c, check.objects, "", message(c.rule.message, check));
        return;
    }
  }

  /// The reassign rule: the next candidates, and every constraint from the top again.
  void reassign(const ConstraintUse& c, const Check& check, ExplanationEntry e) {
    e.rule = "reassign";
    for (int v : c.rule.reassign) e.rule += " " + p_.variables[static_cast<std::size_t>(v)].name;
    auto next = advance(c.rule.reassign, check.detail, ci_);
    if (!next) {
      e.solution = "no candidate left";
      run_.explanation.push_back(std::move(e));
      out_ = exhausted(c, check);
      return;
    }
    if (auto fail = std::get_if<UserRequest>(&*next)) {
      run_.explanation.push_back(std::move(e));
      out_ = std::move(*fail);
      return;
    }
    e.solution = std::get<std::string>(*next);
    run_.explanation.push_back(std::move(e));
    ci_ = 0;  // check again from the top what the new values may change
    repaired_ = -1;
  }

  /// The invoke rule: the sub-pattern planned (this pattern's robots reserved meanwhile), then
  /// the same constraint checked again.
  void repair(const ConstraintUse& c, const Check& check, ExplanationEntry e) {
    e.rule = "invoke " + c.rule.pattern;
    if (repaired_ == static_cast<int>(ci_)) {
      e.solution = "the repair did not make it hold";
      run_.explanation.push_back(std::move(e));
      out_ = request(c, check.objects, "",
                     c.name + " still does not hold after " + c.rule.pattern + ": " + check.detail);
      return;
    }
    const std::size_t at = run_.explanation.size();
    run_.explanation.push_back(std::move(e));
    for (int r : reserved_) run_.tr.world.set_reserved(r, true);
    auto sub = invoke(c, check);
    for (int r : reserved_) run_.tr.world.set_reserved(r, false);
    if (auto fail = std::get_if<UserRequest>(&sub)) {
      run_.explanation[at].solution = c.rule.pattern + " could not be planned";
      out_ = std::move(*fail);
      return;
    }
    auto& child = std::get<PlanNode>(sub);
    run_.explanation[at].solution = c.rule.pattern + " planned at level " +
                                    std::to_string(child.level) + " (order " +
                                    std::to_string(child.order) + ")";
    children_.push_back(std::move(child));
    child_ranges_.push_back({c.name, sub_begin_, run_.tr.steps.size()});
    repaired_ = static_cast<int>(ci_);
    world_changed_at_ = ++stamp_;
  }

  /// Every constraint holds: the choices recorded, the steps emitted, the node made.
  Outcome finish() {
    for (std::size_t i = 0; i < p_.variables.size(); ++i) {
      if (engine::is_choice(p_.variables[i]))
        run_.chosen[key_][p_.variables[i].name] = values_[i].to_string();
    }
    std::vector<core::StepId> steps;
    if (auto e = emit_steps(p_, level_, values_, child_ranges_, run_.net.kinematics(),
                            run_.net.task(), run_.explain, run_.tr, steps)) {
      return variable_request("", std::move(*e));
    }
    PlanNode node = engine::node_of(p_, level_, order_, cause_, values_, std::move(steps));
    node.children = std::move(children_);
    return node;
  }

  /// Computes variable `i` (its candidates, first not excluded) from the current values.
  std::optional<UserRequest> assign(int i) {
    const auto k = static_cast<std::size_t>(i);
    auto cands = run_.net.candidates(p_, k, inputs_, values_, run_.ctx(), run_.pins, key_);
    if (!cands) return variable_request(p_.variables[k].name, cands.error().message);
    cands_[k] = std::move(*cands);
    idx_[k] = 0;
    values_[k] = cands_[k].front();
    var_changed_at_[k] = ++stamp_;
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

  /// Plans `c`'s repair: its pattern, bound by its rule, as a child frame.
  Outcome invoke(const ConstraintUse& c, const Check& check) {
    auto inputs = engine::Net::bindings(c, values_, run_.ctx());
    if (!inputs) return request(c, check.objects, "", inputs.error().message);
    const std::size_t signature = engine::invocation_hash(c.rule.pattern, *inputs);
    if (auto why = run_.net.refusal(c, signature, run_.active, level_))
      return request(c, check.objects, "", std::move(*why));
    if (run_.invocations >= run_.net.options().max_invocations) {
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
    Frame child(run_, run_.net.target(c), std::move(*inputs), level_ + 1, c.name,
                engine::child_key(key_, c));
    auto out = child.solve();
    run_.active.pop_back();
    return out;
  }

  [[nodiscard]] std::string message(const std::string& tmpl, const Check& check) const {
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

  [[nodiscard]] UserRequest request(const ConstraintUse& c, std::vector<std::string> objects,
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

  [[nodiscard]] UserRequest variable_request(const std::string& var, std::string msg) const {
    UserRequest u;
    u.pattern = p_.name;
    u.level = level_;
    u.variable = var;
    u.message = std::move(msg);
    u.chain = run_.chain;
    return u;
  }

  /// The constraint that decided when the candidates of `c`'s reassignment ran out: of the
  /// checks that rejected each candidate, the one that got furthest through the pattern (the
  /// last in order); ties go to the later candidate. But a check the operator's answer can fix
  /// leads: a robot marked unavailable, then a change by hand, then a bypassable constraint,
  /// before what no answer fixes (reach). Sets `lead` to the candidate whose reason comes first.
  const ConstraintUse* decided(const ConstraintUse& c, int outer, std::size_t& lead) const {
    if (outer < 0) return &c;
    std::size_t best = 0;
    bool any = false;
    const auto found = rejected_by_.find(static_cast<std::size_t>(outer));
    if (found == rejected_by_.end()) return &c;
    const auto& by_of = found->second;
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
    return any ? &p_.constraints[best] : &c;
  }
  static int rank(const ConstraintUse& u) {
    if (u.def && u.def->fix == ConstraintDef::Fix::kRobotAvailable) return 0;
    if (u.def && u.def->fix == ConstraintDef::Fix::kByHand) return 1;
    return u.bypassable ? 2 : 3;
  }

  /// The request when no candidate of `c`'s reassignment is left.
  UserRequest exhausted(const ConstraintUse& c, const Check& check) {
    const int outer = c.rule.reassign.empty() ? -1 : c.rule.reassign.back();
    std::string var = outer >= 0 ? p_.variables[static_cast<std::size_t>(outer)].name : "";
    std::size_t lead = 0;
    const ConstraintUse* decider = decided(c, outer, lead);
    const bool fixable = outer >= 0 && rank(*decider) < 3;
    std::string msg =
        decider == &c
            ? p_.name + " finds no value of " + var + " for which " + c.name + " holds"
            : p_.name + " finds no value of " + var + " that passes every check; " +
                  (fixable ? "what an answer can fix: " : "the furthest any got: ") + decider->name;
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
    return request(*decider, std::move(objects), std::move(var), std::move(msg));
  }

  Run& run_;
  const Pattern& p_;
  engine::Inputs inputs_;
  int level_;
  int order_;  // of invocation over the whole search
  std::string cause_;
  std::string key_;
  std::vector<PlanNode> children_;
  std::vector<Value> values_;
  std::vector<std::vector<Value>> cands_;
  std::vector<std::size_t> idx_;
  std::map<std::size_t, std::vector<std::string>> rejected_;
  std::map<std::size_t, std::vector<std::size_t>> rejected_by_;  // the constraint, by position
  std::vector<ChildRange> child_ranges_;
  std::size_t sub_begin_ = 0;
  std::vector<int> reserved_;   // robots reserved while the repairs are planned
  std::optional<Outcome> out_;  // how the frame ended, once it has
  std::size_t ci_ = 0;          // the constraint being checked
  int checks_ = 0;
  int repaired_ = -1;          // the constraint whose repair just ran
  std::vector<long> held_at_;  // stamp of each constraint's last hold, or -1
  long stamp_ = 0;             // counts checks, value changes and repairs
  long world_changed_at_ = 0;  // stamp of the last repair
  std::vector<long> var_changed_at_;
  /// Per variable: the position and detail of the furthest check that failed since its value
  /// was last set.
  std::vector<std::pair<long, std::string>> furthest_;
};

}  // namespace

FirstAnswer first_answer(const engine::Net& net, const Pattern& root, const Invocation& call,
                         const Projection& world, const Pins& pins, bool explain) {
  Run run{net, Trace{world, {}, {}, {}}, {}, 0, &pins, {}, {}, {}, explain};
  engine::Inputs inputs = call.inputs;
  run.active.push_back(engine::invocation_hash(call.pattern, inputs));
  Frame frame(run, root, std::move(inputs), 1, "", call.pattern);
  auto out = frame.solve();
  FirstAnswer answer;
  Plan& p = answer.plan;
  p.action = net.task().action;
  p.pattern = call.pattern;
  p.explanation = std::move(run.explanation);
  p.invocations = run.invocations;
  if (auto* u = std::get_if<UserRequest>(&out)) {
    p.status = Plan::Status::kNeedsUser;
    p.user_request = std::move(*u);
    p.tree.pattern = call.pattern;
  } else {
    p.status = Plan::Status::kPlanned;
    p.tree = std::move(std::get<PlanNode>(out));
    p.steps = run.tr.copy_steps();
  }
  finish_times(p);
  answer.chosen = std::move(run.chosen);
  return answer;
}

}  // namespace mrs::planner
