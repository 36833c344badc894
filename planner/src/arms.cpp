#include "arms.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>

namespace mrs::planner {
namespace {

/// A stretch of one robot's time line: a motion (`from` != `to`, the step `move`), or standing
/// at `from` between two motions. `start` is the step whose start (a motion) or end (standing
/// after it) begins the stretch, -1 for the start of the plan; `end` the step whose end (a
/// motion) or start (standing before it) ends it, -1 for after the plan.
struct Stretch {
  int robot = -1;
  Pose from = Pose::Identity();
  Pose to = Pose::Identity();
  int start = -1;
  int end = -1;
  int move = -1;
  bool as_found = false;  ///< where the robot stands before the plan moves it (or never does)
  std::shared_ptr<const core::ArmSweep> sweep;  ///< the arm along it (the kinematics' samples)
};

/// Which steps come before which, under the `after` lists (transitively).
class AfterOrder {
 public:
  explicit AfterOrder(std::size_t n) : n_(n), words_((n + 63) / 64), before_(n * words_, 0) {}

  /// Recomputes from the after lists; false if they have a cycle.
  bool build(const std::vector<PlanStep>& steps, const std::map<core::StepId, int>& index) {
    std::fill(before_.begin(), before_.end(), 0);
    std::vector<std::vector<int>> preds(n_);
    std::vector<int> waiting(n_, 0);
    std::vector<std::vector<int>> succ(n_);
    for (std::size_t j = 0; j < n_; ++j) {
      for (const auto& a : steps[j].after) {
        const auto it = index.find(a);
        if (it == index.end()) continue;
        succ[static_cast<std::size_t>(it->second)].push_back(static_cast<int>(j));
        ++waiting[j];
      }
    }
    std::vector<int> ready;
    for (std::size_t j = 0; j < n_; ++j)
      if (waiting[j] == 0) ready.push_back(static_cast<int>(j));
    std::size_t done = 0;
    while (!ready.empty()) {
      const int i = ready.back();
      ready.pop_back();
      ++done;
      for (const int j : succ[static_cast<std::size_t>(i)]) {
        // Everything before i, and i, is before j.
        auto* bj = row(j);
        const auto* bi = row(i);
        for (std::size_t w = 0; w < words_; ++w) bj[w] |= bi[w];
        bj[static_cast<std::size_t>(i) / 64] |= std::uint64_t{1} << (static_cast<unsigned>(i) % 64);
        if (--waiting[static_cast<std::size_t>(j)] == 0) ready.push_back(j);
      }
    }
    return done == n_;
  }
  /// Whether step `i` ends before step `j` starts.
  [[nodiscard]] bool precedes(int i, int j) const {
    return (row(j)[static_cast<std::size_t>(i) / 64] >> (static_cast<unsigned>(i) % 64)) & 1U;
  }

 private:
  std::uint64_t* row(int j) { return before_.data() + static_cast<std::size_t>(j) * words_; }
  [[nodiscard]] const std::uint64_t* row(int j) const {
    return before_.data() + static_cast<std::size_t>(j) * words_;
  }
  std::size_t n_, words_;
  std::vector<std::uint64_t> before_;  // row j: the steps before j
};

class Clearer {
 public:
  Clearer(std::vector<PlanStep>& steps, const Projection& world, const core::Kinematics& kin,
          const std::set<std::pair<std::string, std::string>>& keep_apart, bool geometry)
      : steps_(steps),
        world_(world),
        kin_(kin),
        keep_apart_(keep_apart),
        geometry_(geometry),
        order_(steps.size()) {
    for (std::size_t i = 0; i < steps_.size(); ++i) index_[steps_[i].id] = static_cast<int>(i);
    // Each robot's time line: standing, moving, standing, ...
    const auto& robots = world_.robots();
    std::vector<int> last_move(robots.size(), -1);
    std::vector<Pose> at(robots.size());
    for (std::size_t r = 0; r < robots.size(); ++r) at[r] = robots[r].tool;
    for (std::size_t i = 0; i < steps_.size(); ++i) {
      const auto& s = steps_[i];
      if (s.primitive.kind != StepKind::kMoveTo) continue;
      const int r = world_.robot_index(s.robot);
      if (r < 0) continue;
      const auto ru = static_cast<std::size_t>(r);
      const int k = static_cast<int>(i);
      stretches_.push_back({r, at[ru], at[ru], last_move[ru], k, -1, last_move[ru] < 0});
      stretches_.push_back({r, at[ru], s.primitive.target, k, k, k, false});
      at[ru] = s.primitive.target;
      last_move[ru] = k;
    }
    for (std::size_t r = 0; r < robots.size(); ++r) {
      const int last = last_move[r];
      stretches_.push_back({static_cast<int>(r), at[r], at[r], last, -1, -1, last < 0});
    }
    // Grouped by robot, each robot's in time order (stable: emission order within a robot).
    std::stable_sort(stretches_.begin(), stretches_.end(),
                     [](const Stretch& a, const Stretch& b) { return a.robot < b.robot; });
    // Two robots the plan does not move stand as they are: only pairs with a robot that moves.
    for (std::size_t r = 0; r < robots.size(); ++r) {
      for (std::size_t q = r + 1; q < robots.size(); ++q) {
        if (last_move[r] < 0 && last_move[q] < 0) continue;
        const auto& a = robots[r].spec->id;
        const auto& b = robots[q].spec->id;
        if (apart(a, b) || (geometry_ && kin_.arms_may_meet(a, b)))
          pairs_.emplace_back(static_cast<int>(r), static_cast<int>(q));
      }
    }
    if (geometry_) {
      std::vector<bool> involved(robots.size(), false);
      for (const auto& [a, b] : pairs_) {
        involved[static_cast<std::size_t>(a)] = true;
        involved[static_cast<std::size_t>(b)] = true;
      }
      for (auto& s : stretches_) {
        if (involved[static_cast<std::size_t>(s.robot)])
          s.sweep =
              kin_.arm_sweep(robots[static_cast<std::size_t>(s.robot)].spec->id, s.from, s.to);
      }
    }
    auto begin = stretches_.begin();
    for (std::size_t r = 0; r < robots.size(); ++r) {
      auto end = std::find_if(begin, stretches_.end(),
                              [&](const Stretch& s) { return s.robot != static_cast<int>(r); });
      ranges_.emplace_back(static_cast<std::size_t>(begin - stretches_.begin()),
                           static_cast<std::size_t>(end - stretches_.begin()));
      begin = end;
    }
  }

  ArmsCleared clear() {
    ArmsCleared out;
    if (pairs_.empty()) return out;
    if (!order_.build(steps_, index_)) {
      out.failure = "the plan's steps wait for each other in a cycle";
      return out;
    }
    std::string first;
    solve(0, first);
    if (best_) {
      // The cheapest orderings found, applied to the steps as the search left them (as given).
      for (const auto& o : best_->added) {
        const auto it = index_.find(o.step);
        if (it != index_.end())
          steps_[static_cast<std::size_t>(it->second)].after.push_back(o.waits_for);
      }
      reschedule(steps_);
      out.added = std::move(best_->added);
    } else if (!stuck_.empty()) {
      out.failure = stuck_ + ", in every order of their motions";
    } else {
      out.failure = first + "; no " + std::to_string(kMaxDepth) +
                    " orderings of the motions keep the arms apart";
    }
    out.checks = checks_;
    return out;
  }

 private:
  struct Conflict {
    const Stretch* a;
    const Stretch* b;
    core::ArmContact contact;
    bool touched = false;  // the two touched in execution
  };

  [[nodiscard]] bool apart(const std::string& a, const std::string& b) const {
    return keep_apart_.count(std::minmax(a, b)) > 0;
  }

  [[nodiscard]] bool ends_before(const Stretch& x, const Stretch& y) const {
    return x.end >= 0 && y.start >= 0 && order_.precedes(x.end, y.start);
  }

  std::optional<Conflict> find_conflict() {
    const auto& robots = world_.robots();
    for (const auto& [ra, rb] : pairs_) {
      const auto& ida = robots[static_cast<std::size_t>(ra)].spec->id;
      const auto& idb = robots[static_cast<std::size_t>(rb)].spec->id;
      const bool touched = apart(ida, idb);
      const auto [a0, a1] = ranges_[static_cast<std::size_t>(ra)];
      const auto [b0, b1] = ranges_[static_cast<std::size_t>(rb)];
      for (std::size_t i = a0; i < a1; ++i) {
        const Stretch& x = stretches_[i];
        for (std::size_t j = b0; j < b1; ++j) {
          const Stretch& y = stretches_[j];
          if (x.as_found && y.as_found) continue;  // the cell as it stands is not the plan's doing
          if (ends_before(x, y) || ends_before(y, x)) continue;
          if (touched && x.move >= 0 && y.move >= 0)
            return Conflict{&x, &y, core::ArmContact{"arm", "arm", 0.0}, true};
          if (!geometry_ || !x.sweep || !y.sweep) continue;
          ++checks_;
          auto c = kin_.arms_meet(*x.sweep, *y.sweep);
          if (c) return Conflict{&x, &y, std::move(*c)};
        }
      }
    }
    return std::nullopt;
  }

  [[nodiscard]] std::string describe(const Stretch& s) const {
    const auto& id = world_.robot(s.robot).spec->id;
    const auto step = [&](int i) -> const std::string& {
      return steps_[static_cast<std::size_t>(i)].id.str();
    };
    if (s.move >= 0) return id + " moving (" + step(s.move) + ")";
    if (s.end < 0 && s.start < 0) return id + " standing where it is";
    if (s.end < 0) return id + " where its last move leaves it";
    if (s.start < 0) return id + " standing before its first move (" + step(s.end) + ")";
    return id + " standing between " + step(s.start) + " and " + step(s.end);
  }

  [[nodiscard]] std::string explain(const Conflict& c) const {
    if (c.touched)
      return fmt::format("{} and {} touched executing this task ({}; {})",
                         world_.robot(c.a->robot).spec->id, world_.robot(c.b->robot).spec->id,
                         describe(*c.a), describe(*c.b));
    return fmt::format("{}'s {} would come {:.1f} cm from {}'s {} ({}; {})",
                       world_.robot(c.a->robot).spec->id, c.contact.link, c.contact.gap_m * 100,
                       world_.robot(c.b->robot).spec->id, c.contact.other_link, describe(*c.a),
                       describe(*c.b));
  }

  [[nodiscard]] double makespan() const {
    double m = 0;
    for (const auto& s : steps_) m = std::max(m, s.end_s);
    return m;
  }

  // Branch and bound over the conflicts, one ordering at a time, the cheaper order first: the
  // set of orderings that clears every conflict with the least makespan (best_). An ordering
  // only delays steps, so a branch already as long as the best so far is cut.
  void solve(int depth, std::string& first) {
    if (++nodes_ > kMaxNodes) return;
    if (best_ && makespan() >= best_->makespan - 1e-9) return;
    auto c = find_conflict();
    if (!c) {
      best_ = Best{makespan(), added_};
      return;
    }
    if (depth == 0) first = explain(*c);
    if (depth >= kMaxDepth) return;
    // x before y: y's start waits for x's end.
    struct Option {
      int step;
      int waits_for;
      double makespan;
    };
    std::vector<Option> options;
    for (const auto& [x, y] : {std::pair{c->a, c->b}, std::pair{c->b, c->a}}) {
      if (x->end < 0 || y->start < 0 || order_.precedes(y->start, x->end)) continue;
      auto& s = steps_[static_cast<std::size_t>(y->start)];
      s.after.push_back(steps_[static_cast<std::size_t>(x->end)].id);
      const auto saved = times();
      reschedule(steps_);
      options.push_back({y->start, x->end, makespan()});
      restore(saved);
      s.after.pop_back();
    }
    std::stable_sort(options.begin(), options.end(),
                     [](const Option& a, const Option& b) { return a.makespan < b.makespan; });
    const std::string why = explain(*c);
    // The first conflict no ordering can solve says best why the plan fails.
    if (options.empty() && stuck_.empty()) stuck_ = why;
    for (const auto& o : options) {
      auto& s = steps_[static_cast<std::size_t>(o.step)];
      s.after.push_back(steps_[static_cast<std::size_t>(o.waits_for)].id);
      const auto saved = times();
      reschedule(steps_);
      order_.build(steps_, index_);
      added_.push_back({s.id, steps_[static_cast<std::size_t>(o.waits_for)].id, why});
      solve(depth + 1, first);
      added_.pop_back();
      s.after.pop_back();
      restore(saved);
      order_.build(steps_, index_);
    }
  }

  [[nodiscard]] std::vector<std::pair<double, double>> times() const {
    std::vector<std::pair<double, double>> out;
    out.reserve(steps_.size());
    for (const auto& s : steps_) out.emplace_back(s.start_s, s.end_s);
    return out;
  }
  void restore(const std::vector<std::pair<double, double>>& t) {
    for (std::size_t i = 0; i < steps_.size(); ++i) {
      steps_[i].start_s = t[i].first;
      steps_[i].end_s = t[i].second;
    }
  }

  // Orderings per plan, and plans checked, before the clearing gives up.
  static constexpr int kMaxDepth = 32;
  static constexpr long kMaxNodes = 256;

  std::vector<PlanStep>& steps_;
  const Projection& world_;
  const core::Kinematics& kin_;
  const std::set<std::pair<std::string, std::string>>& keep_apart_;
  bool geometry_;
  std::map<core::StepId, int> index_;
  AfterOrder order_;
  std::vector<Stretch> stretches_;
  std::vector<std::pair<std::size_t, std::size_t>> ranges_;  // per robot, into stretches_
  std::vector<std::pair<int, int>> pairs_;                   // robots whose arms may meet
  std::vector<ArmsCleared::Ordering> added_;
  struct Best {
    double makespan;
    std::vector<ArmsCleared::Ordering> added;
  };
  std::optional<Best> best_;
  long checks_ = 0;
  long nodes_ = 0;
  std::string stuck_;
};

}  // namespace

void reschedule(std::vector<PlanStep>& steps) {
  std::map<core::StepId, std::size_t> index;
  for (std::size_t i = 0; i < steps.size(); ++i) index[steps[i].id] = i;
  std::vector<int> state(steps.size(), 0);  // 0 not yet, 1 in progress, 2 done
  // Depth first from each step: its start is the latest end of what it waits for.
  auto visit = [&](auto&& self, std::size_t i) -> void {
    if (state[i] != 0) return;
    state[i] = 1;
    double start = 0;
    for (const auto& a : steps[i].after) {
      const auto it = index.find(a);
      if (it == index.end()) continue;
      self(self, it->second);
      start = std::max(start, steps[it->second].end_s);
    }
    const double duration = steps[i].end_s - steps[i].start_s;
    steps[i].start_s = start;
    steps[i].end_s = start + duration;
    state[i] = 2;
  };
  for (std::size_t i = 0; i < steps.size(); ++i) visit(visit, i);
}

ArmsCleared clear_arms(std::vector<PlanStep>& steps, const Projection& world,
                       const core::Kinematics& kin,
                       const std::set<std::pair<std::string, std::string>>& keep_apart,
                       bool geometry) {
  return Clearer(steps, world, kin, keep_apart, geometry).clear();
}

}  // namespace mrs::planner
