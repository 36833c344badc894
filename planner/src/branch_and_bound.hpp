#pragma once

// The branch-and-bound strategy over the constraint-net engine (docs/patterns.md, "Backtracking
// and the best plans"). It walks the frames as the thesis's search does: the constraints in their
// order, a repair's sub-pattern planned on the projection before its constraint is checked again,
// the steps emitted when every constraint holds. What differs: a variable with candidates is a
// choice point, taken when a constraint (or a repair, or the steps) first reads it, and a
// constraint that fails with no repair ends the branch where the thesis would reassign. A
// sub-plan's solutions are continued one at a time (continuation passing), so a constraint that
// fails later goes back to every earlier choice, in sibling and parent sub-plans alike, with
// their effects on the projection undone (each branch has its own copy). The partial schedule's
// makespan only grows as steps are added: it is the bound. A plan it finds is its bindings
// (`Pins`), its steps and its frames: the same plan the first-answer strategy makes with those
// bindings pinned (PlanStrategiesTest). Private to the planner.

#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "arms.hpp"
#include "engine.hpp"
#include "plan_steps.hpp"

namespace mrs::planner {

class BranchAndBound {
  struct Chosen;

 public:
  /// A plan the search found.
  struct Found {
    double makespan_s = 0;
    Pins pins;
    std::string signature;
    /// The orderings the arm check added to it (applied again to the rebuilt plan).
    std::vector<ArmsCleared::Ordering> orderings;
    /// The plan itself, as the first-answer strategy makes it from `pins` (without the
    /// explanation): its steps (orderings added) and its frames.
    std::vector<PlanStep> steps;
    std::shared_ptr<const Chosen> frames;
    int invocations = 0;

    /// The plan tree of `frames`: each frame under the one its key extends, in invocation order.
    [[nodiscard]] PlanNode tree() const;
  };

  /// Keeps the `keep` best plans (by makespan) of the search over `net`'s patterns.
  BranchAndBound(const engine::Net& net, std::size_t keep);

  /// A plan found before the search (the thesis's first answer): it counts, and bounds.
  void seed(Found f) { offer(std::move(f)); }

  /// Searches the invocation of `root` with `inputs` on `world`.
  void search(const Pattern& root, const engine::Inputs& inputs, const Projection& world);

  /// The plans kept, cheapest first.
  [[nodiscard]] const std::vector<Found>& found() const noexcept { return found_; }
  [[nodiscard]] SearchReport report() const;

 private:
  /// The values of a frame that finished, on a list shared by the branches that go on from it.
  struct Chosen {
    std::string key;
    std::vector<std::pair<std::string, Value>> values;
    std::shared_ptr<const Chosen> next;
    // The frame as a node of the plan tree (the first-answer strategy makes the same node from
    // the same choices: Found::tree).
    const Pattern* pattern = nullptr;
    int level = 1;
    int order = 1;
    const std::string* cause = nullptr;  // the parent's constraint; null for the root
    std::vector<Value> all;              // every variable's value, in the pattern's order
    std::vector<core::StepId> steps;     // the steps it emitted itself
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
    std::shared_ptr<const engine::Inputs> inputs;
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
  /// Where branches ended: a pattern and a constraint's or variable's name (kSteps, kArms).
  using DeadEnd = std::pair<const Pattern*, const std::string*>;
  enum : char { kUnset = 0, kOne = 1, kDomain = 2 };
  static inline const std::string kSteps = "steps";
  static inline const std::string kArms = "ArmsClear";

  [[nodiscard]] Branch start(const Pattern& p, std::shared_ptr<const engine::Inputs> inputs,
                             int level, std::string key, const State& st) const;
  void leaf(const Pattern& root, const Projection& world, State& s);
  bool stop();
  void dead(const Branch& f, const std::string& what, const State& st);
  void dead_at(const Pattern* p, const std::string& what, long progress);
  [[nodiscard]] bool promising(double makespan_s) const;
  [[nodiscard]] bool listed(const std::string& signature) const;
  void offer(Found f);
  void candidates_of(Branch& f, int i, State& st, const Then& then);
  void choose_value(Branch& f, int i, State& st, const Then& then);
  [[nodiscard]] static int lacking(const Branch& f, const std::vector<int>& vars, char wanted);
  bool holds(const Branch& f, const ConstraintUse& c, const State& st);
  void check_from(Branch& f, std::size_t ci, int repaired, State& st, const Cont& k);
  bool narrow(Branch& f, int v, const ConstraintUse& c, const State& st);
  void invoke(Branch& f, std::size_t ci, State& st, const Cont& k);
  void reserve(const Branch& f, State& st, std::vector<int>& reserved,
               std::vector<int>& deferred) const;
  void finish(Branch& f, State& st, const Cont& k);

  const engine::Net& net_;
  std::size_t keep_;
  std::optional<std::chrono::steady_clock::time_point> deadline_;
  bool stopped_ = false;
  Args scratch_;
  std::map<DeadEnd, long> dead_ends_;
  DeadEnd decided_{nullptr, nullptr};
  long next_progress_ = 0;
  long furthest_ = -1;
  SearchReport report_;
  std::vector<Found> found_;
};

}  // namespace mrs::planner
