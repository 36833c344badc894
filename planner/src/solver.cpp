#include "mrs/planner/solver.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>
#include <optional>
#include <set>

#include "arms.hpp"
#include "branch_and_bound.hpp"
#include "causal.hpp"
#include "engine.hpp"
#include "first_answer.hpp"
#include "mrs/planner/validate.hpp"
#include "plan_steps.hpp"
#include "put_downs.hpp"

namespace mrs::planner {
namespace {

using core::Error;
using core::Failure;

/// The explanation's entry for an ordering the arm check added.
ExplanationEntry ordering_entry(const std::string& pattern, ArmsCleared::Ordering o) {
  ExplanationEntry e;
  e.pattern = pattern;
  e.constraint = "ArmsClear";
  e.holds = true;
  e.detail = std::move(o.why);
  e.rule = "order";
  e.solution = o.step.str() + " waits for " + o.waits_for.str();
  return e;
}

/// The joint values each move is planned with (the configurations the arms were checked in):
/// the executing robot is sent them.
void with_joints(Plan& p, const core::Kinematics& kin) {
  for (auto& s : p.steps) {
    if (s.primitive.kind != StepKind::kMoveTo) continue;
    if (auto q = kin.joints(s.robot.str(), s.primitive.target)) s.primitive.joints = std::move(*q);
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

/// A plan that failed validation: a planner bug, never offered.
void refuse_invalid(Plan& p, const std::string& fault) {
  p.status = Plan::Status::kFailed;
  p.failure = "the plan failed validation (a planner bug): " + fault;
  p.steps.clear();
}

/// The search for one invocation (Solver::plan_call): the first answer; with backtracking, the
/// branch-and-bound search for the best plans, the first answer counting as found. Every plan
/// has its arms checked and is validated before it is offered.
class CallSearch {
 public:
  CallSearch(const engine::Net& net, const Invocation& call, const Pattern& root,
             const Projection& world)
      : net_(net),
        call_(call),
        root_(root),
        world_(world),
        check_arms_(net.options().check_arms || !net.task().keep_apart.empty()) {}

  Plan plan() {
    Pins first_pins;
    Plan first = search(net_.options().pins, &first_pins);
    clear(first);
    if (!net_.options().backtrack) return first_only(std::move(first));
    // Backtracking and the best plans: branch and bound over every joint choice, bounded by the
    // best `alternatives + 1` makespans so far; the first answer counts as found.
    const auto keep = static_cast<std::size_t>(std::max(0, net_.options().alternatives)) + 1;
    BranchAndBound bb(net_, keep);
    const bool first_planned = first.status == Plan::Status::kPlanned;
    const std::string first_signature = signature(first.steps);
    if (first_planned) bb.seed({first.makespan_s, first_pins, first_signature});
    bb.search(root_, call_.inputs, world_);
    SearchReport report = bb.report();
    Offered offered = offer(bb, first_planned ? &first_signature : nullptr);
    report.arm_checks += arm_checks_;
    if (offered.plans.empty()) return none_found(std::move(first), report);
    const std::string first_was =
        first_planned ? "the first answer's estimated makespan was " +
                            Value(first.makespan_s).to_string() + " s"
                      : "the first answer needed the operator: " +
                            (first.user_request ? first.user_request->message : first.failure);
    const int first_invocations = first.invocations;
    if (offered.first_at) offered.plans[*offered.first_at] = std::move(first);
    // Every plan is validated before it is offered; one that fails is a planner bug, dropped.
    std::erase_if(offered.plans, [&](Plan& p) { return !validated(p, world_, report); });
    if (offered.plans.empty()) {
      Plan p;
      p.action = net_.task().action;
      p.pattern = call_.pattern;
      p.failure = "every plan found failed validation (a planner bug): " + report.invalid_fault;
      p.search = report;
      return p;
    }
    report.first_answer = offered.best_is_first;
    return best_of(std::move(offered.plans), std::move(report), first_invocations, first_was);
  }

 private:
  /// The plans found, in order, as they are offered: the first answer's place held empty.
  struct Offered {
    std::vector<Plan> plans;
    std::optional<std::size_t> first_at;
    bool best_is_first = false;
  };

  /// The first-answer strategy with the choices `pins` fixes, explained.
  Plan search(const Pins& pins, Pins* chosen) const {
    FirstAnswer a = first_answer(net_, root_, call_, world_, pins, true);
    if (chosen) *chosen = std::move(a.chosen);
    return std::move(a.plan);
  }

  /// The first answer alone (backtracking off).
  Plan first_only(Plan first) const {
    first.search.arm_checks = arm_checks_;
    with_joints(first, net_.kinematics());
    first.search.exhausted = false;  // nothing beyond the first answer was searched
    first.search.stopped_by = "backtracking off";
    if (first.status == Plan::Status::kPlanned && !validated(first, world_, first.search))
      refuse_invalid(first, first.search.invalid_fault);
    return first;
  }

  /// What the branch-and-bound search found, as plans: the best rebuilt by the first-answer
  /// strategy with its choices pinned (which writes its explanation), the others made from the
  /// steps and frames as found. `first_signature`: the first answer's, if it planned.
  Offered offer(const BranchAndBound& bb, const std::string* first_signature) {
    Offered out;
    for (const auto& f : bb.found()) {
      if (first_signature && f.signature == *first_signature) {
        out.best_is_first = out.plans.empty();
        out.first_at = out.plans.size();  // moved in later (signatures are unique in the list)
        out.plans.emplace_back();
        continue;
      }
      if (!out.plans.empty()) {
        out.plans.push_back(alternative(f));
        continue;
      }
      if (auto p = rebuilt(f)) out.plans.push_back(std::move(*p));
    }
    return out;
  }

  /// An alternative: the plan as the search found and checked it (alternatives carry no
  /// explanation, so there is nothing the first-answer strategy would add).
  Plan alternative(const BranchAndBound::Found& f) const {
    Plan p;
    p.action = net_.task().action;
    p.pattern = call_.pattern;
    p.status = Plan::Status::kPlanned;
    p.tree = f.tree();
    p.steps = f.steps;
    p.invocations = f.invocations;
    finish_times(p);
    return p;
  }

  /// The best plan, with its explanation: the first-answer strategy with the choices fixed.
  std::optional<Plan> rebuilt(const BranchAndBound::Found& f) {
    Pins pins = f.pins;
    for (const auto& [key, vars] : net_.options().pins) {
      for (const auto& [var, value] : vars) pins[key][var] = value;
    }
    Plan p = search(pins, nullptr);
    if (p.status != Plan::Status::kPlanned) return std::nullopt;  // (not expected: same checks)
    if (signature(p.steps) == f.signature) {
      reorder(p, f.orderings);
    } else {
      clear(p);  // (not expected: the pins make the plan the search found)
      if (p.status != Plan::Status::kPlanned) return std::nullopt;
    }
    return p;
  }

  /// No plan in the space searched: the first answer's request, and how far the search got.
  static Plan none_found(Plan first, const SearchReport& report) {
    first.search = report;
    if (!first.user_request) return first;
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
    return first;
  }

  /// The best of `plans` offered, the others its alternatives; when it is not the first answer,
  /// the explanation says what the first answer was (`first_was`).
  Plan best_of(std::vector<Plan> plans, SearchReport report, int first_invocations,
               const std::string& first_was) const {
    Plan best = std::move(plans.front());
    best.invocations = first_invocations;
    if (!report.first_answer) {
      ExplanationEntry e;
      e.pattern = call_.pattern;
      e.constraint = "search";
      e.holds = true;
      e.rule = "branch and bound";
      e.detail = first_was;
      e.solution = "this plan, " + Value(best.makespan_s).to_string() + " s, found by searching " +
                   std::to_string(report.nodes) + " nodes";
      best.explanation.insert(best.explanation.begin(), std::move(e));
    }
    best.search = std::move(report);
    with_joints(best, net_.kinematics());
    for (std::size_t i = 1; i < plans.size(); ++i) {
      plans[i].explanation.clear();
      with_joints(plans[i], net_.kinematics());
      best.alternatives.push_back(std::move(plans[i]));
    }
    return best;
  }

  /// What the arm check found, written into the plan: orderings where two would meet
  /// (explained), or the operator's request when no order keeps them apart.
  void cleared_as(Plan& p, ArmsCleared cleared) const {
    if (!cleared.failure) {
      for (auto& o : cleared.added)
        p.explanation.push_back(ordering_entry(call_.pattern, std::move(o)));
      finish_times(p);
      return;
    }
    UserRequest u;
    u.pattern = call_.pattern;
    u.constraint = "ArmsClear";
    u.objects = net_.task().objects;
    u.message = "the arms would collide: " + *cleared.failure;
    ExplanationEntry e;
    e.pattern = call_.pattern;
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
    p.tree.pattern = call_.pattern;
    finish_times(p);
  }

  /// The arms along a plan the search made.
  void clear(Plan& p) {
    if (p.status != Plan::Status::kPlanned || !check_arms_) return;
    auto cleared = clear_arms(p.steps, world_, net_.kinematics(), net_.task().keep_apart,
                              net_.options().check_arms);
    arm_checks_ += cleared.checks;
    cleared_as(p, std::move(cleared));
  }

  /// A plan the search found and checked, rebuilt: the orderings it found, without a second
  /// check.
  void reorder(Plan& p, std::vector<ArmsCleared::Ordering> orderings) {
    if (p.status != Plan::Status::kPlanned || !check_arms_) return;
    auto find = [&](const core::StepId& id) {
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
  }

  const engine::Net& net_;
  const Invocation& call_;
  const Pattern& root_;
  const Projection& world_;
  const bool check_arms_;
  long arm_checks_ = 0;
};

}  // namespace

std::optional<std::string> keep_motions_apart(
    Plan& plan, const std::set<std::pair<std::string, std::string>>& keep_apart) {
  if (keep_apart.empty() || plan.steps.empty()) return std::nullopt;
  // Only the robots' time lines matter (no geometry): a cell of the plan's robots.
  auto model = std::make_shared<core::WorkcellModel>();
  for (const auto& s : plan.steps) {
    const bool known = std::any_of(model->robots.begin(), model->robots.end(),
                                   [&](const core::RobotSpec& r) { return r.id == s.robot.str(); });
    if (known) continue;
    core::RobotSpec r;
    r.id = s.robot.str();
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
  if (!merged(p)) refuse_invalid(p, p.search.invalid_fault);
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
  const engine::Net net(patterns_, kinematics_, task, options_);
  return CallSearch(net, call, *root, world).plan();
}

Projection Solver::apply(const Plan& plan, const Projection& world) const {
  Projection w = world;
  for (const auto& s : plan.steps) causal::apply(s, w);
  return w;
}

}  // namespace mrs::planner
