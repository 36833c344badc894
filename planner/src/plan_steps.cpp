#include "plan_steps.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>

#include "engine.hpp"

namespace mrs::planner {
namespace {

using causal::step_index;

/// Steps of the children ranges that nothing else in their range waits for.
std::vector<core::StepId> sinks(const Trace& tr, const std::vector<ChildRange>& ranges,
                                const std::string& cause) {
  std::vector<core::StepId> out;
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

/// Adds `id` to what `s` waits for, once.
void add(PlanStep& s, const core::StepId& id) {
  if (!id.empty() && std::find(s.after.begin(), s.after.end(), id) == s.after.end())
    s.after.push_back(id);
}

/// The steps of one frame, emitted: first every template is instantiated (against the world as
/// the frame's constraints left it), then each is ordered, timed and applied in turn.
class Emitter {
 public:
  Emitter(const Pattern& p, int level, const std::vector<Value>& values,
          const std::vector<ChildRange>& ranges, const core::Kinematics& kin, const TaskView& task,
          bool explain, Trace& tr)
      : p_(p),
        level_(level),
        values_(values),
        ranges_(ranges),
        kin_(kin),
        tr_(tr),
        ctx_{tr.world, kin, task, explain} {}

  std::optional<std::string> emit(std::vector<core::StepId>& emitted) {
    ready_.reserve(p_.steps.size());
    for (const auto& t : p_.steps) {
      if (auto f = instantiate(t)) return f;
    }
    claim_causes();
    for (auto& r : ready_) {
      if (auto f = place(r)) return f;
      emitted.push_back(tr_.steps.back()->id);
    }
    return std::nullopt;
  }

 private:
  /// A template instantiated: the step so far, its robot's index and (a grasp) its object's.
  struct Ready {
    const StepTemplate* t;
    PlanStep step;
    int robot;
    int object;
  };

  [[nodiscard]] static std::string fail(const StepTemplate& t, const std::string& why) {
    return std::string("cannot make step ") + to_string(t.kind) +
           (t.label.empty() ? "" : " '" + t.label + "'") + ": " + why;
  }
  [[nodiscard]] core::Result<Value> one(const Expr& e) const {
    return engine::single(e, values_, ctx_);
  }

  /// The object `e` names, into `id`; why not.
  std::optional<std::string> object_of(const StepTemplate& t, const Expr& e, core::ObjectId& id) {
    auto o = one(e);
    if (!o) return fail(t, o.error().message);
    if (!o->is_id() || tr_.world.object_index(o->id()) < 0)
      return fail(t, "'" + o->to_string() + "' is not an object");
    id = core::ObjectId{o->id()};
    return std::nullopt;
  }

  /// Appends template `t` made with the frame's values to the steps ready (unless its `when`
  /// is false or it has no robot); why not.
  std::optional<std::string> instantiate(const StepTemplate& t) {
    if (t.when) {
      auto w = one(*t.when);
      if (!w) return fail(t, w.error().message);
      if (!w->is_bool()) return fail(t, "'when' is not true or false");
      if (!w->flag()) return std::nullopt;
    }
    auto robot = one(t.robot);
    if (!robot) return fail(t, robot.error().message);
    if (robot->is_none()) return std::nullopt;  // e.g. holder() of an object nobody holds
    Ready r{&t, {}, tr_.world.robot_index(robot->is_id() ? robot->id() : ""), -1};
    if (r.robot < 0) return fail(t, "'" + robot->to_string() + "' is not a robot");
    r.step.robot = core::RobotId{robot->id()};
    r.step.primitive.kind = t.kind;
    r.step.pattern = p_.name;
    r.step.level = level_;
    r.step.primitive.duration_s = t.duration_s;
    switch (t.kind) {
      case StepKind::kMoveTo:
        if (auto f = move_target(t, r)) return f;
        break;
      case StepKind::kGrasp:
        if (auto f = object_of(t, t.object, r.step.primitive.object)) return f;
        r.object = tr_.world.object_index(r.step.primitive.object.str());
        break;
      case StepKind::kRelease:
        break;
      case StepKind::kHold:
        break;
      case StepKind::kWeld:
        if (auto f = object_of(t, t.object, r.step.primitive.object)) return f;
        if (auto f = object_of(t, t.other, r.step.primitive.other)) return f;
        {
          auto c = one(t.composite);
          if (!c || !c->is_id()) return fail(t, "the composite needs an id");
          r.step.primitive.composite = core::ObjectId{c->id()};
        }
        break;
    }
    ready_.push_back(std::move(r));
    return std::nullopt;
  }

  /// A move's target: home, a welding spot, or a grip point of an object at a pose.
  std::optional<std::string> move_target(const StepTemplate& t, Ready& r) {
    if (t.home) {
      r.step.primitive.target = tr_.world.robot(r.robot).spec->home_tool_pose;
      return std::nullopt;
    }
    core::ObjectId obj;
    if (auto f = object_of(t, t.object, obj)) return f;
    const int o = tr_.world.object_index(obj.str());
    if (t.weld_point) {
      core::ObjectId other;
      if (auto f = object_of(t, t.other, other)) return f;
      auto spot = weld_point(tr_.world, o, tr_.world.object_index(other.str()));
      if (!spot)
        return fail(t,
                    "the welding spots of " + obj.str() + " and " + other.str() + " do not meet");
      r.step.primitive.target = torch_pose(*spot, t.approach);
      r.step.target_of = {obj.str(), other.str()};
      return std::nullopt;
    }
    auto at = one(t.at);
    auto grip = one(t.grip);
    if (!at || !grip) return fail(t, (!at ? at.error() : grip.error()).message);
    if (!at->is_pose()) return fail(t, "'at' is not a pose");
    const auto* g = grip->is_id() ? tr_.world.grip_point(o, grip->id()) : nullptr;
    if (!g) return fail(t, "no grip point " + grip->to_string() + " on " + obj.str());
    r.step.primitive.target = grip_tool_pose(at->pose(), *g, t.approach);
    r.step.target_of = {obj.str()};
    return std::nullopt;
  }

  /// The causes some step waits for explicitly ("*": all of them).
  void claim_causes() {
    for (const auto& t : p_.steps) {
      if (!t.after) continue;
      for (const auto& a : *t.after) {
        if (a == "repairs") claimed_.emplace_back("*");
        if (a.rfind("repairs:", 0) == 0) claimed_.emplace_back(std::string_view(a).substr(8));
      }
    }
  }
  [[nodiscard]] bool is_claimed(std::string_view cause) const {
    return std::find(claimed_.begin(), claimed_.end(), cause) != claimed_.end();
  }

  /// Orders, times and applies one step; why not.
  std::optional<std::string> place(Ready& r) {
    PlanStep& s = r.step;
    s.id = core::StepId{"s" + std::to_string(tr_.steps.size() + 1)};
    wait_as_written(r);
    wait_in_order(r);
    // What it needs of the steps of other robots and patterns.
    const causal::Touch touched = causal::touch(s, tr_.world);
    causal::waits(tr_.effects, tr_.world, s, touched, [&](std::size_t i) {
      const core::StepId& id = tr_.step(i).id;
      if (std::find(s.after.begin(), s.after.end(), id) != s.after.end()) return;
      const auto after_of = [&](std::size_t j) -> const std::vector<core::StepId>& {
        return tr_.step(j).after;
      };
      if (!causal::precedes(i, s.after, tr_.steps.size(), after_of, seen_)) s.after.push_back(id);
    });
    if (auto f = time(r)) return f;
    apply(r, touched);
    return std::nullopt;
  }

  /// What the template says it waits for (its labels and repairs, or the previous step); the
  /// first step also waits for the repairs no step claims.
  void wait_as_written(Ready& r) {
    PlanStep& s = r.step;
    if (r.t->after) {
      for (const auto& a : *r.t->after) {
        if (a == "repairs") {
          for (const auto& x : sinks(tr_, ranges_, "")) add(s, x);
        } else if (a.rfind("repairs:", 0) == 0) {
          for (const auto& x : sinks(tr_, ranges_, a.substr(8))) add(s, x);
        } else {
          for (const auto& [label, id] : labelled_) {
            if (*label == a) add(s, id);
          }
        }
      }
    } else {
      add(s, previous_);
    }
    if (first_ && !is_claimed("*")) {
      for (const auto& range : ranges_) {
        if (is_claimed(range.cause)) continue;
        for (const auto& x : sinks(tr_, ranges_, range.cause)) add(s, x);
      }
    }
    first_ = false;
  }

  /// A robot does one thing at a time; an object is worked on in order.
  void wait_in_order(Ready& r) {
    PlanStep& s = r.step;
    if (const auto* last = tr_.last_of_robot.find(s.robot)) add(s, *last);
    const auto& rs = tr_.world.robot(r.robot);
    if (s.primitive.kind == StepKind::kRelease && rs.holding >= 0)
      s.primitive.object = core::ObjectId{tr_.world.object(rs.holding).spec->id};
    if (s.primitive.kind == StepKind::kMoveTo && rs.holding >= 0)
      s.primitive.object = core::ObjectId{tr_.world.object(rs.holding).spec->id};
    for (const auto* o : {&s.primitive.object, &s.primitive.other}) {
      if (o->empty()) continue;
      if (const auto* last = tr_.last_of_object.find(*o); last && !tr_.steps.empty()) {
        // Moves of a held object are ordered by its holder already.
        if (s.primitive.kind != StepKind::kMoveTo) add(s, *last);
      }
    }
  }

  /// Estimated timing: after the latest end of what it waits for; a move takes its travel.
  std::optional<std::string> time(Ready& r) {
    PlanStep& s = r.step;
    double start = 0;
    for (const auto& a : s.after) {
      if (const std::size_t j = step_index(a); j < tr_.steps.size())
        start = std::max(start, tr_.step(j).end_s);
    }
    double duration = s.primitive.duration_s;
    if (s.primitive.kind == StepKind::kMoveTo) {
      duration =
          kin_.travel_time_s(s.robot.str(), tr_.world.robot(r.robot).tool, s.primitive.target);
      if (!std::isfinite(duration)) {
        return fail(*r.t, s.robot.str() + " cannot reach the target of this move " +
                              Value(s.primitive.target).to_string());
      }
    }
    s.start_s = start;
    s.end_s = start + duration;
    return std::nullopt;
  }

  /// The step's effects on the projection, and the step recorded as the last of its robot and
  /// objects (and under its label).
  void apply(Ready& r, const causal::Touch& touched) {
    PlanStep& s = r.step;
    auto effect = std::make_shared<causal::Effect>();
    effect->touch = touched;
    for (const int o : touched.changes)
      effect->changes.push_back({o, causal::state_of(tr_.world, o), {}});
    switch (s.primitive.kind) {
      case StepKind::kMoveTo:
        tr_.world.move_tool(r.robot, s.primitive.target);
        break;
      case StepKind::kGrasp:
        s.grip_point = grip_ >= 0 ? values_[static_cast<std::size_t>(grip_)].to_string() : "";
        tr_.world.grasp(r.robot, r.object, s.grip_point);
        break;
      case StepKind::kRelease:
        tr_.world.release(r.robot);
        break;
      case StepKind::kHold:
        break;
      case StepKind::kWeld:
        effect->touch.made = tr_.world.weld(tr_.world.object_index(s.primitive.object.str()),
                                            tr_.world.object_index(s.primitive.other.str()),
                                            s.primitive.composite.str());
        effect->changes.push_back({effect->touch.made, {}, {}});
        break;
    }
    for (auto& c : effect->changes) c.after = causal::state_of(tr_.world, c.object);
    tr_.effects.push_back(std::move(effect));
    tr_.last_of_robot.set(s.robot, s.id);
    for (const auto* o : {&s.primitive.object, &s.primitive.other, &s.primitive.composite}) {
      if (!o->empty()) tr_.last_of_object.set(*o, s.id);
    }
    if (!r.t->label.empty()) {
      auto it = std::find_if(labelled_.begin(), labelled_.end(),
                             [&](const auto& l) { return *l.first == r.t->label; });
      if (it == labelled_.end()) {
        labelled_.emplace_back(&r.t->label, s.id);
      } else {
        it->second = s.id;
      }
    }
    previous_ = s.id;
    tr_.steps.push_back(std::make_shared<const PlanStep>(std::move(s)));
  }

  const Pattern& p_;
  int level_;
  const std::vector<Value>& values_;
  const std::vector<ChildRange>& ranges_;
  const core::Kinematics& kin_;
  Trace& tr_;
  const EvalContext ctx_;
  std::vector<Ready> ready_;
  /// The grip point a grasp uses: the pattern's ?grip_point, if it has one.
  const int grip_ = p_.variable("?grip_point");
  std::vector<std::pair<const std::string*, core::StepId>> labelled_;  // label -> step id
  core::StepId previous_;
  bool first_ = true;
  std::vector<std::string_view> claimed_;
  std::vector<char> seen_;  // scratch of `precedes`
};

}  // namespace

std::optional<std::string> emit_steps(const Pattern& p, int level, const std::vector<Value>& values,
                                      const std::vector<ChildRange>& ranges,
                                      const core::Kinematics& kin, const TaskView& task,
                                      bool explain, Trace& tr, std::vector<core::StepId>& emitted) {
  return Emitter(p, level, values, ranges, kin, task, explain, tr).emit(emitted);
}

void sign(std::string& out, const PlanStep& s) {
  out += s.robot.str();
  out += ':';
  out += to_string(s.primitive.kind);
  out += ':';
  out += s.primitive.object.str();
  for (int i = 0; i < 3; ++i) {
    out += ':';
    out += std::to_string(std::lround(s.primitive.target.translation()[i] * 1000));
  }
  out += '|';
}

std::string signature(const std::vector<PlanStep>& steps) {
  std::string out;
  for (const auto& s : steps) sign(out, s);
  return out;
}

void finish_times(Plan& p) {
  p.makespan_s = 0;
  p.sequential_s = 0;
  for (const auto& s : p.steps) {
    p.makespan_s = std::max(p.makespan_s, s.end_s);
    p.sequential_s += s.end_s - s.start_s;
  }
}

}  // namespace mrs::planner
