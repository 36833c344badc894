#include "mrs/planner/validate.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <sstream>

#include "causal.hpp"

namespace mrs::planner {
namespace {

std::string where(const Eigen::Isometry3d& p) {
  std::ostringstream out;
  out.precision(3);
  out << std::fixed << "[" << p.translation().x() << ", " << p.translation().y() << ", "
      << p.translation().z() << "]";
  return out.str();
}

std::string name(const PlanStep& s) {
  const auto& p = s.primitive;
  std::string out = s.id.str() + " (" + to_string(p.kind) + " by " + s.robot.str();
  if (p.kind == StepKind::kMoveTo && !p.object.empty()) out += " carrying " + p.object.str();
  if (p.kind != StepKind::kMoveTo && !p.object.empty()) out += " of " + p.object.str();
  return out + ")";
}

/// The `after` relation's transitive closure, as bit rows: before[i] has bit j when step j comes
/// before step i in every order the plan allows.
class Order {
 public:
  explicit Order(std::size_t n) : n_(n), words_((n + 63) / 64), bits_(n * words_, 0) {}
  [[nodiscard]] bool before(std::size_t j, std::size_t i) const {
    return (bits_[i * words_ + j / 64] >> (j % 64)) & 1U;
  }
  void set(std::size_t j, std::size_t i) {
    bits_[i * words_ + j / 64] |= std::uint64_t{1} << (j % 64);
  }
  void merge(std::size_t from, std::size_t into) {
    for (std::size_t w = 0; w < words_; ++w) bits_[into * words_ + w] |= bits_[from * words_ + w];
  }
  [[nodiscard]] std::size_t size() const noexcept { return n_; }

 private:
  std::size_t n_, words_;
  std::vector<std::uint64_t> bits_;
};

/// One object's states along the listed order: the state before its first change, then after
/// each change, with the steps that made them.
struct History {
  std::vector<std::size_t> writers;
  std::vector<causal::State> states;  // states[k]: after k changes
};

/// What the listed order gave each step.
struct Planned {
  causal::Touch touch;
  std::vector<std::pair<int, std::size_t>> version;  // object -> changes before this step
};

/// The checks of `validate`, in the order they report: the `after` relation (unknown steps, a
/// cycle), the listed order replayed (a robot named, a robot's steps in order), an object's
/// changes in order, then per step the objects where it expects them and a carried object's
/// goal clear of the others.
class Validation {
 public:
  Validation(const Plan& plan, const Projection& start)
      : plan_(plan), start_(start), n_(plan.steps.size()), order_(n_), w_(start) {}

  PlanValidation check() {
    link_steps();
    if (!sort_steps()) {
      fault({{}, "an order", {}, {}, {}, "the steps wait for each other in a cycle"});
      return std::move(out_);
    }
    close_order();
    if (!replay()) return std::move(out_);
    check_change_order();
    for (std::size_t i = 0; i < n_; ++i) {
      check_needs_at(i);
      if (planned_[i].touch.carried >= 0) check_goal_clear(i);
    }
    return std::move(out_);
  }

 private:
  void fault(PlanFault f) { out_.faults.push_back(std::move(f)); }

  // The `after` lists as predecessor and successor indices; an unknown step is a fault.
  void link_steps() {
    std::map<core::StepId, std::size_t> index;
    for (std::size_t i = 0; i < n_; ++i) index.emplace(plan_.steps[i].id, i);
    preds_.resize(n_);
    succs_.resize(n_);
    for (std::size_t i = 0; i < n_; ++i) {
      for (const auto& a : plan_.steps[i].after) {
        auto it = index.find(a);
        if (it == index.end()) {
          fault({plan_.steps[i].id,
                 "waits for " + a.str(),
                 {},
                 {},
                 {},
                 name(plan_.steps[i]) + " waits for " + a.str() +
                     ", which is not a step of the plan"});
          continue;
        }
        preds_[i].push_back(it->second);
        succs_[it->second].push_back(i);
      }
    }
  }

  // The order: Kahn's topological sort of the `after` relation (listed order among the ready).
  // False if the steps wait for each other in a cycle.
  bool sort_steps() {
    std::vector<std::size_t> missing(n_);
    for (std::size_t i = 0; i < n_; ++i) missing[i] = preds_[i].size();
    std::vector<std::size_t> ready;
    for (std::size_t i = n_; i-- > 0;) {
      if (missing[i] == 0) ready.push_back(i);
    }
    while (!ready.empty()) {
      auto best = std::min_element(ready.begin(), ready.end());
      const std::size_t i = *best;
      ready.erase(best);
      topo_.push_back(i);
      for (std::size_t j : succs_[i]) {
        if (--missing[j] == 0) ready.push_back(j);
      }
    }
    return topo_.size() == n_;
  }

  // The `after` relation's transitive closure, built in topological order.
  void close_order() {
    for (std::size_t i : topo_) {
      for (std::size_t j : preds_[i]) {
        order_.set(j, i);
        order_.merge(j, i);
      }
    }
  }

  // The listed order, replayed on the projection: what each step was planned against. False if
  // a step names no robot of the cell.
  bool replay() {
    planned_.resize(n_);
    std::map<core::RobotId, std::size_t> last_of_robot;
    for (std::size_t i = 0; i < n_; ++i) {
      const auto& s = plan_.steps[i];
      auto& p = planned_[i];
      p.touch = causal::touch(s, w_);
      if (p.touch.robot < 0) {
        fault({s.id, "a robot", {}, {}, {}, name(s) + " names no robot of the cell"});
        return false;
      }
      if (auto it = last_of_robot.find(s.robot); it != last_of_robot.end()) {
        check_robot_order(it->second, i);
      }
      last_of_robot[s.robot] = i;
      record_versions(p);
      record_changes(s, i, p);
    }
    return true;
  }

  // A robot does one thing at a time: its steps are ordered as listed (`before` first, then `i`).
  void check_robot_order(std::size_t before, std::size_t i) {
    ++out_.preconditions;
    if (order_.before(before, i)) return;
    const auto& s = plan_.steps[i];
    const auto& prev = plan_.steps[before];
    fault({s.id,
           s.robot.str() + " done with " + prev.id.str(),
           prev.id,
           {},
           {},
           name(s) + " does not wait for " + name(prev) + ": a robot does one thing at a time"});
  }

  // For every object the step touches: the state before its first change, and the step's
  // version of it (how many changes come before the step).
  void record_versions(Planned& p) {
    for (const int o : p.touch.changes) {
      auto& h = history_of(o);
      p.version.emplace_back(o, h.writers.size());
    }
    for (const int o : p.touch.needs_at) {
      auto& h = history_of(o);
      if (std::none_of(p.version.begin(), p.version.end(), [&](auto& v) { return v.first == o; }))
        p.version.emplace_back(o, h.writers.size());
    }
  }
  History& history_of(int o) {
    auto& h = history_[o];
    if (h.states.empty()) h.states.push_back(causal::state_of(w_, o));
    return h;
  }

  // Step `i` applied to the projection: the states it leaves the objects it changes in.
  void record_changes(const PlanStep& s, std::size_t i, Planned& p) {
    p.touch.made = causal::apply(s, w_);
    auto changed = p.touch.changes;
    if (p.touch.made >= 0) {
      auto& h = history_[p.touch.made];
      h.states.push_back({});  // before the weld it does not exist
      changed.push_back(p.touch.made);
    }
    for (const int o : changed) {
      auto& h = history_[o];
      h.writers.push_back(i);
      h.states.push_back(causal::state_of(w_, o));
    }
  }

  // The object's changes, one after another as listed.
  void check_change_order() {
    for (const auto& [o, h] : history_) {
      for (std::size_t k = 1; k < h.writers.size(); ++k) {
        ++out_.preconditions;
        const auto a = h.writers[k - 1], b = h.writers[k];
        if (order_.before(a, b)) continue;
        const std::string id = w_.object(o).spec->id;
        fault({plan_.steps[b].id,
               id + " as " + plan_.steps[a].id.str() + " leaves it",
               plan_.steps[a].id,
               {},
               {},
               name(plan_.steps[b]) + " and " + name(plan_.steps[a]) + " both change " + id +
                   " and " + plan_.steps[b].id.str() + " does not wait for " +
                   plan_.steps[a].id.str()});
      }
    }
  }

  // The states of `h` that step `i` may see in some order: [lo, hi] (indices into states).
  [[nodiscard]] std::pair<std::size_t, std::size_t> seen_by(const History& h, std::size_t i) const {
    std::size_t lo = 0, hi = 0;
    for (std::size_t k = 0; k < h.writers.size(); ++k) {
      const std::size_t wr = h.writers[k];
      if (wr == i) break;  // its own change: it sees the state before
      if (order_.before(wr, i)) lo = k + 1;
      if (!order_.before(i, wr)) hi = k + 1;
    }
    return std::pair{lo, std::max(lo, hi)};
  }

  // An order the plan allows in which step `i` sees state `v` of `h`: the steps before `i` and
  // (for v > 0) those up to the change that made `v`, then `i`, then the rest.
  [[nodiscard]] std::vector<core::StepId> witness(const History& h, std::size_t i,
                                                  std::size_t v) const {
    std::vector<char> first(n_, 0);
    for (std::size_t j = 0; j < n_; ++j) {
      if (order_.before(j, i)) first[j] = 1;
      if (v > 0 && (j == h.writers[v - 1] || order_.before(j, h.writers[v - 1]))) first[j] = 1;
    }
    std::vector<core::StepId> ids;
    for (std::size_t j : topo_) {
      if (first[j]) ids.push_back(plan_.steps[j].id);
    }
    ids.push_back(plan_.steps[i].id);
    for (std::size_t j : topo_) {
      if (!first[j] && j != i) ids.push_back(plan_.steps[j].id);
    }
    return ids;
  }

  // A state `v` of `h` that fails step `i`'s need, reported with the step that would fix it.
  // `fine(k)`: whether state k gives the step what it needs.
  template <typename Fine>
  void report(const History& h, std::size_t i, std::size_t e, std::size_t v,
              const std::string& need, const std::string& what, const Fine& fine) {
    PlanFault f;
    f.step = plan_.steps[i].id;
    f.precondition = need;
    f.witness = witness(h, i, v);
    if (v < e) {
      // The producer: the change from which on every state up to the planned one is fine.
      std::size_t j = e;
      while (j > v + 1 && fine(j - 1)) --j;
      const auto& producer = plan_.steps[h.writers[j - 1]];
      f.producer = producer.id;
      f.message = name(plan_.steps[i]) + " needs " + need + ": it does not wait for " +
                  name(producer) + ", and before that " + what;
    } else {
      f.threat = plan_.steps[h.writers[v - 1]].id;
      f.message = name(plan_.steps[i]) + " needs " + need + ": " +
                  name(plan_.steps[h.writers[v - 1]]) + " may come first, and then " + what;
    }
    fault(std::move(f));
  }

  // Objects where step `i` expects them.
  void check_needs_at(std::size_t i) {
    const auto& p = planned_[i];
    const auto version = [&](int o) {
      for (const auto& [x, e] : p.version) {
        if (x == o) return e;
      }
      return std::size_t{0};
    };
    for (const int o : p.touch.needs_at) {
      ++out_.preconditions;
      const auto& h = history_.at(o);
      const std::size_t e = version(o);
      const auto& expected = h.states[e];
      const std::string id = w_.object(o).spec->id;
      const std::string need = id + " at " + where(expected.pose);
      const auto [lo, hi] = seen_by(h, i);
      const auto fine = [&](std::size_t k) { return causal::same_place(h.states[k], expected); };
      for (std::size_t v = lo; v <= hi; ++v) {
        if (fine(v)) continue;
        report(
            h, i, e, v, need,
            h.states[v].exists ? id + " is at " + where(h.states[v].pose) : id + " does not exist",
            fine);
        break;
      }
    }
  }

  // Where step `i`'s carried object comes, every other object clear of it.
  void check_goal_clear(std::size_t i) {
    const int carried = planned_[i].touch.carried;
    for (int x = 0; x < w_.object_count(); ++x) {
      if (x == carried) continue;
      auto it = history_.find(x);
      if (it == history_.end()) {
        check_clear_of_unchanged(i, x);
      } else {
        check_clear_of_changed(i, x, it->second);
      }
    }
  }

  // Object `x`, which no step changes, clear of step `i`'s carried object where the plan
  // started it.
  void check_clear_of_unchanged(std::size_t i, int x) {
    const auto& t = planned_[i].touch;
    const auto& mover = *w_.object(t.carried).spec;
    const auto& spec = *w_.object(x).spec;
    const auto& st = start_.object_count() > x ? start_.object(x) : w_.object(x);
    if (x < start_.object_count() && st.exists &&
        Projection::overlap(mover, t.carried_to, spec, st.pose)) {
      ++out_.preconditions;
      fault({plan_.steps[i].id,
             spec.id + " clear of " + mover.id + " at " + where(t.carried_to),
             {},
             {},
             {},
             name(plan_.steps[i]) + " brings " + mover.id + " to " + where(t.carried_to) +
                 ", where " + spec.id + " stands"});
    }
  }

  // Object `x`, with history `h`, clear of step `i`'s carried object in every order.
  void check_clear_of_changed(std::size_t i, int x, const History& h) {
    const auto& t = planned_[i].touch;
    const auto& mover = *w_.object(t.carried).spec;
    const auto& spec = *w_.object(x).spec;
    const std::size_t e = [&] {
      std::size_t k = 0;
      while (k < h.writers.size() && h.writers[k] < i) ++k;
      return k;
    }();
    const auto [lo, hi] = seen_by(h, i);
    ++out_.preconditions;
    const auto fine = [&](std::size_t k) {
      const auto& st = h.states[k];
      return !st.exists || !Projection::overlap(mover, t.carried_to, spec, st.pose);
    };
    for (std::size_t v = lo; v <= hi; ++v) {
      const auto& st = h.states[v];
      if (fine(v)) continue;
      const std::string need = spec.id + " clear of " + mover.id + " at " + where(t.carried_to);
      if (v == e) {
        fault({plan_.steps[i].id,
               need,
               {},
               {},
               {},
               name(plan_.steps[i]) + " brings " + mover.id + " to " + where(t.carried_to) +
                   ", where " + spec.id + " stands in the plan's own order"});
      } else {
        report(h, i, e, v, need, spec.id + " stands at " + where(st.pose), fine);
      }
      break;
    }
  }

  const Plan& plan_;
  const Projection& start_;
  std::size_t n_;
  PlanValidation out_;
  std::vector<std::vector<std::size_t>> preds_, succs_;
  std::vector<std::size_t> topo_;
  Order order_;
  Projection w_;  // the start, then as the listed order leaves it
  std::vector<Planned> planned_;
  std::map<int, History> history_;
};

}  // namespace

PlanValidation validate(const Plan& plan, const Projection& start) {
  return Validation(plan, start).check();
}

std::string replay_fault(const Plan& plan, const Projection& start,
                         const std::vector<core::StepId>& order) {
  // What each step was planned against: the listed order replayed.
  struct Expect {
    int robot = -1;
    Eigen::Isometry3d tool;
    std::string holding;
    std::vector<std::pair<std::string, causal::State>> at;  // object -> state it must be in
    std::vector<std::string> blockers;                      // of the carried object at its goal
  };
  auto id_of = [](const Projection& w, int o) {
    return o >= 0 ? w.object(o).spec->id : std::string();
  };
  auto expect = [&](const PlanStep& s, const Projection& w) {
    Expect e;
    const auto t = causal::touch(s, w);
    e.robot = t.robot;
    if (t.robot < 0) return e;
    e.tool = w.robot(t.robot).tool;
    e.holding = id_of(w, w.robot(t.robot).holding);
    for (const int o : t.needs_at) e.at.emplace_back(id_of(w, o), causal::state_of(w, o));
    for (const int o : t.changes) e.at.emplace_back(id_of(w, o), causal::state_of(w, o));
    if (t.carried >= 0) {
      for (const int b : w.blockers(t.carried, t.carried_to, true))
        e.blockers.push_back(id_of(w, b));
      std::sort(e.blockers.begin(), e.blockers.end());
    }
    return e;
  };
  std::map<core::StepId, std::pair<const PlanStep*, Expect>> planned;
  {
    Projection w = start;
    for (const auto& s : plan.steps) {
      planned.emplace(s.id, std::pair{&s, expect(s, w)});
      causal::apply(s, w);
    }
  }
  Projection w = start;
  for (const auto& id : order) {
    auto it = planned.find(id);
    if (it == planned.end()) return id.str() + " is not a step of the plan";
    const auto& [s, want] = it->second;
    const Expect got = expect(*s, w);
    const std::string who =
        s->id.str() + " (" + to_string(s->primitive.kind) + " by " + s->robot.str() + ")";
    if (got.robot < 0) return who + ": no such robot";
    if (!got.tool.isApprox(want.tool, 1e-9) ||
        (got.tool.translation() - want.tool.translation()).norm() > 1e-9)
      return who + ": the robot's tool is not where it was planned";
    // Whether it holds something (what it holds is the object checks': a weld makes a held part
    // a held composite, and a hold goes on across it).
    if (got.holding.empty() != want.holding.empty())
      return who + ": the robot holds '" + got.holding + "', planned '" + want.holding + "'";
    for (const auto& [o, st] : want.at) {
      const int x = w.object_index(o);
      const auto now = causal::state_of(w, x);
      if (x < 0 || !causal::same_place(now, st))
        return who + ": " + o + " is not where it was planned";
      std::vector<std::string> a, b;
      for (int r : now.holders) a.push_back(w.robot(r).spec->id);
      for (int r : st.holders) b.push_back(w.robot(r).spec->id);
      if (a != b) return who + ": " + o + " is not held as it was planned";
    }
    if (got.blockers != want.blockers) {
      std::string in_way;
      for (const auto& b : got.blockers) {
        if (!std::binary_search(want.blockers.begin(), want.blockers.end(), b))
          in_way += (in_way.empty() ? "" : ", ") + b;
      }
      return who + ": the carried object's goal is not clear" +
             (in_way.empty() ? "" : " (" + in_way + " in the way)");
    }
    causal::apply(*s, w);
  }
  return "";
}

}  // namespace mrs::planner
