#include "branch_and_bound.hpp"

#include <algorithm>

namespace mrs::planner {
namespace {

std::string fmt_seconds(double s) {
  std::string out = std::to_string(s);
  while (out.size() > 1 && out.back() == '0') out.pop_back();
  if (!out.empty() && out.back() == '.') out.pop_back();
  return out + " s";
}

}  // namespace

PlanNode BranchAndBound::Found::tree() const {
  std::vector<const Chosen*> all;
  for (const Chosen* c = frames.get(); c; c = c->next.get()) all.push_back(c);
  std::sort(all.begin(), all.end(),
            [](const Chosen* a, const Chosen* b) { return a->order < b->order; });
  // Depth first: a frame's children are the later frames one level down whose key
  // extends its own, up to the next frame at its level or above.
  std::size_t at = 0;
  auto build = [&](auto&& self) -> PlanNode {
    const Chosen& c = *all[at++];
    PlanNode n =
        engine::node_of(*c.pattern, c.level, c.order, c.cause ? *c.cause : "", c.all, c.steps);
    while (at < all.size() && all[at]->level > c.level && all[at]->key.rfind(c.key + "/", 0) == 0)
      n.children.push_back(self(self));
    return n;
  };
  return all.empty() ? PlanNode{} : build(build);
}

BranchAndBound::BranchAndBound(const engine::Net& net, std::size_t keep) : net_(net), keep_(keep) {
  if (net_.options().max_seconds > 0) {
    deadline_ = std::chrono::steady_clock::now() +
                std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                    std::chrono::duration<double>(net_.options().max_seconds));
  }
}

void BranchAndBound::search(const Pattern& root, const engine::Inputs& inputs,
                            const Projection& world) {
  State st{Trace{world, {}, {}, {}}, {}, nullptr, 0, 0};
  auto in = std::make_shared<engine::Inputs>(inputs);
  st.active.push_back(engine::invocation_hash(root.name, *in));
  Branch f = start(root, std::move(in), 1, root.name, st);
  const Cont leaf = [this, &root, &world](State& s) { this->leaf(root, world, s); };
  check_from(f, 0, -1, st, leaf);
  report_.exhausted = !stopped_;
}

/// A whole plan: offered, unless it is listed already or cannot make the list.
void BranchAndBound::leaf(const Pattern& root, const Projection& world, State& s) {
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
  const auto& options = net_.options();
  if (options.check_arms || !net_.task().keep_apart.empty()) {
    cleared =
        clear_arms(steps, world, net_.kinematics(), net_.task().keep_apart, options.check_arms);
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
  offer(Found{makespan, std::move(pins), std::move(sig), std::move(cleared.added), std::move(steps),
              s.chosen, s.frames});
}

SearchReport BranchAndBound::report() const {
  SearchReport r = report_;
  const auto name = [](const DeadEnd& d) { return d.first->name + "." + *d.second; };
  for (const auto& [at, n] : dead_ends_) r.dead_ends[name(at)] += n;
  if (decided_.first) r.decided = name(decided_);
  return r;
}

BranchAndBound::Branch BranchAndBound::start(const Pattern& p,
                                             std::shared_ptr<const engine::Inputs> inputs,
                                             int level, std::string key, const State& st) const {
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

bool BranchAndBound::stop() {
  if (stopped_) return true;
  const auto& options = net_.options();
  if (options.progress && options.progress_every > 0 && report_.nodes >= next_progress_) {
    next_progress_ = report_.nodes + options.progress_every;
    if (report_.nodes > 0) options.progress(net_.task(), report_);
  }
  if (report_.nodes >= options.max_nodes) {
    stopped_ = true;
    report_.stopped_by = "the node budget (" + std::to_string(options.max_nodes) + " nodes)";
  } else if (deadline_ && (report_.nodes & 63) == 0 &&
             std::chrono::steady_clock::now() > *deadline_) {
    stopped_ = true;
    report_.stopped_by = "the time cap (" + fmt_seconds(options.max_seconds) + ")";
  }
  return stopped_;
}

/// A branch ended at `what` (a constraint's or a variable's name, or kSteps: both live as
/// long as the patterns). Counted by address; named in report().
void BranchAndBound::dead(const Branch& f, const std::string& what, const State& st) {
  dead_at(f.p, what, st.progress);
}

void BranchAndBound::dead_at(const Pattern* p, const std::string& what, long progress) {
  const DeadEnd at{p, &what};
  ++dead_ends_[at];
  if (progress > furthest_ || !decided_.first) {
    furthest_ = progress;
    decided_ = at;
  }
}

/// Whether a branch whose schedule already takes `makespan_s` can still make the list.
bool BranchAndBound::promising(double makespan_s) const {
  return found_.size() < keep_ || makespan_s < found_.back().makespan_s - 1e-9;
}

bool BranchAndBound::listed(const std::string& signature) const {
  return std::any_of(found_.begin(), found_.end(),
                     [&](const Found& g) { return g.signature == signature; });
}

void BranchAndBound::offer(Found f) {
  if (listed(f.signature)) return;  // the same plan by another way
  if (!promising(f.makespan_s)) return;
  auto at = std::upper_bound(found_.begin(), found_.end(), f.makespan_s,
                             [](double m, const Found& g) { return m < g.makespan_s - 1e-9; });
  found_.insert(at, std::move(f));
  if (found_.size() > keep_) found_.pop_back();
}

/// Computes variable `i`'s candidates (its dependencies fixed first); one candidate is its
/// value, several its domain, none a dead end.
void BranchAndBound::candidates_of(Branch& f, int i, State& st, const Then& then) {
  const auto k = static_cast<std::size_t>(i);
  const auto& v = f.p->variables[k];
  for (int d : v.depends_on) {
    if (f.state[static_cast<std::size_t>(d)] != kOne) {
      choose_value(f, d, st, [&](Branch& g, State& s) { candidates_of(g, i, s, then); });
      return;
    }
  }
  const auto& pins = net_.options().pins;
  auto cands = net_.candidates(*f.p, k, *f.inputs, f.values, net_.context(*f.begin, false),
                               pins.empty() ? nullptr : &pins, f.key);
  if (!cands) {
    dead(f, v.name, st);
    return;
  }
  if (cands->size() == 1) {
    f.values[k] = std::move(cands->front());
    f.state[k] = kOne;
  } else {
    f.domain[k] = std::move(*cands);
    f.state[k] = kDomain;
  }
  then(f, st);
}

/// Gives variable `i` one value: `then` is called for each value of its domain, each with
/// its own copy of the frame and the state (the choice point).
void BranchAndBound::choose_value(Branch& f, int i, State& st, const Then& then) {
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
int BranchAndBound::lacking(const Branch& f, const std::vector<int>& vars, char wanted) {
  for (int v : vars) {
    const char s = f.state[static_cast<std::size_t>(v)];
    if (s == kUnset || (wanted == kOne && s != kOne)) return v;
  }
  return -1;
}

/// Whether constraint `c` holds with the frame's values (a domain variable's value set to
/// the candidate being tried).
bool BranchAndBound::holds(const Branch& f, const ConstraintUse& c, const State& st) {
  ++report_.nodes;
  const EvalContext ctx = net_.context(st.tr.world, false);
  // Reused: a check allocates no argument list.
  if (engine::Net::arguments(c, f.values, ctx, scratch_)) return false;
  const Check check = c.def->check(scratch_, ctx);
  if (check.holds) return true;
  if (net_.bypassed(c)) return true;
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
void BranchAndBound::check_from(Branch& f, std::size_t ci, int repaired, State& st, const Cont& k) {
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
    int domain = -1;
    for (int v : c.reads) {
      if (f.state[static_cast<std::size_t>(v)] != kDomain) continue;
      if (domain < 0) {
        domain = v;
        continue;
      }
      const auto size = [&](int x) { return f.domain[static_cast<std::size_t>(x)].size(); };
      choose_value(f, size(v) < size(domain) ? v : domain, st, again);
      return;
    }
    if (domain >= 0 && c.rule.kind == Rule::Kind::kInvoke) {
      choose_value(f, domain, st, again);
      return;
    }
    if (domain >= 0) {
      if (!narrow(f, domain, c, st)) return;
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

/// Keeps of the domain of `v` the candidates for which `c` holds; false when none is left.
bool BranchAndBound::narrow(Branch& f, int v, const ConstraintUse& c, const State& st) {
  const auto n = static_cast<std::size_t>(v);
  std::vector<Value> kept;
  for (auto& candidate : f.domain[n]) {
    f.values[n] = candidate;
    if (holds(f, c, st)) {
      kept.push_back(std::move(candidate));
    } else {
      dead(f, c.name, st);
    }
  }
  if (kept.empty()) return false;
  if (kept.size() == 1) {
    f.values[n] = std::move(kept.front());
    f.domain[n].clear();
    f.state[n] = kOne;
  } else {
    f.domain[n] = std::move(kept);
  }
  return true;
}

/// Plans the repair of constraint `ci` as a child frame; each of its solutions continues this
/// frame at the same constraint.
void BranchAndBound::invoke(Branch& f, std::size_t ci, State& st, const Cont& k) {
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
  auto inputs = engine::Net::bindings(c, f.values, net_.context(st.tr.world, false));
  if (!inputs) {
    dead(f, c.name, st);
    return;
  }
  const std::size_t signature = engine::invocation_hash(c.rule.pattern, *inputs);
  if (net_.refusal(c, signature, st.active, f.level)) {
    dead(f, c.name, st);
    return;
  }
  std::vector<int> reserved, deferred;
  reserve(f, st, reserved, deferred);
  st.active.push_back(signature);
  const std::size_t begin = st.tr.steps.size();
  Branch child = start(net_.target(c), std::make_shared<const engine::Inputs>(std::move(*inputs)),
                       f.level + 1, engine::child_key(f.key, c), st);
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
            [&](const auto& x) { return robot.is_id() && x->robot.str() == robot.id(); });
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

/// A reserved robot takes no part in the sub-plans. One still to choose (a domain) is not
/// reserved while they are planned (`deferred`); afterwards, the robots they used leave its
/// domain.
void BranchAndBound::reserve(const Branch& f, State& st, std::vector<int>& reserved,
                             std::vector<int>& deferred) const {
  for (int v : f.p->reserve) {
    if (f.state[static_cast<std::size_t>(v)] == kDomain) {
      deferred.push_back(v);
      continue;
    }
    const int r = engine::reservable(f.values[static_cast<std::size_t>(v)], st.tr.world);
    if (r >= 0) {
      st.tr.world.set_reserved(r, true);
      reserved.push_back(r);
    }
  }
}

/// Every variable gets one value, then the steps are emitted and the frame above goes on.
void BranchAndBound::finish(Branch& f, State& st, const Cont& k) {
  for (std::size_t i = 0; i < f.p->variables.size(); ++i) {
    if (f.state[i] == kOne) continue;
    choose_value(f, static_cast<int>(i), st, [&](Branch& g, State& s) { finish(g, s, k); });
    return;
  }
  const std::size_t before = st.tr.steps.size();
  std::vector<core::StepId> emitted;
  if (emit_steps(*f.p, f.level, f.values, f.ranges, net_.kinematics(), net_.task(), false, st.tr,
                 emitted)) {
    dead(f, kSteps, st);
    return;
  }
  for (std::size_t i = before; i < st.tr.steps.size(); ++i)
    st.makespan_s = std::max(st.makespan_s, st.tr.step(i).end_s);
  if (!promising(st.makespan_s)) return;  // bound: this branch cannot beat the list
  auto chosen = std::make_shared<Chosen>();
  chosen->key = f.key;
  for (std::size_t i = 0; i < f.p->variables.size(); ++i) {
    if (engine::is_choice(f.p->variables[i]))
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

}  // namespace mrs::planner
