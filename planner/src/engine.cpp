#include "engine.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace mrs::planner::engine {

using core::Error;
using core::Failure;

core::Result<std::vector<Value>> Net::candidates(const Pattern& p, std::size_t i,
                                                 const Inputs& inputs,
                                                 const std::vector<Value>& values,
                                                 const EvalContext& ctx, const Pins* pins,
                                                 const std::string& key) const {
  const auto& v = p.variables[i];
  std::vector<Value> cands;
  if (v.source == VariableDecl::Source::kInput) {
    auto it = std::find_if(inputs.begin(), inputs.end(),
                           [&](const auto& kv) { return kv.first == v.name; });
    if (it != inputs.end()) {
      cands = it->second;
    } else if (v.fallback) {
      cands = {*v.fallback};
    } else {
      return Failure{Error{"input " + v.name + " is not bound"}};
    }
  } else {
    auto r = evaluate(v.expr, values, ctx);
    if (!r) return Failure{Error{v.name + " = " + v.expr.text + ": " + r.error().message}};
    cands = std::move(*r);
  }
  if (pins) {
    // Only the value the pins fix for this variable of this frame, if they fix one.
    if (const auto frame = pins->find(key); frame != pins->end()) {
      if (const auto value = frame->second.find(v.name); value != frame->second.end())
        std::erase_if(cands, [&](const Value& c) { return c.to_string() != value->second; });
    }
  }
  if (cands.empty()) {
    return Failure{Error{"no candidate for " + v.name + " (" +
                         (v.source == VariableDecl::Source::kInput ? "input" : v.expr.text) +
                         " gives none)"}};
  }
  return cands;
}

std::optional<std::string> Net::arguments(const ConstraintUse& c, const std::vector<Value>& values,
                                          const EvalContext& ctx, Args& out) {
  out.clear();
  out.reserve(c.args.size());
  for (const auto& a : c.args) {
    // Most arguments are variables or literals: no evaluation, no allocation.
    if (a.kind == Expr::Kind::kVariable) {
      out.push_back(values[static_cast<std::size_t>(a.variable)]);
      continue;
    }
    if (a.kind == Expr::Kind::kLiteral) {
      out.push_back(a.literal);
      continue;
    }
    auto v = evaluate(a, values, ctx);
    if (!v) return v.error().message;
    if (v->size() != 1) return a.text + " is a set";
    out.push_back(std::move(v->front()));
  }
  return std::nullopt;
}

core::Result<Inputs> Net::bindings(const ConstraintUse& c, const std::vector<Value>& values,
                                   const EvalContext& ctx) {
  Inputs inputs;
  for (const auto& [name, e] : c.rule.bind) {
    auto v = evaluate(e, values, ctx);
    if (!v) {
      return Failure{
          Error{"cannot bind " + name + " for " + c.rule.pattern + ": " + v.error().message}};
    }
    inputs.emplace_back(name, std::move(*v));
  }
  return inputs;
}

std::optional<std::string> Net::refusal(const ConstraintUse& c, std::size_t signature,
                                        const std::vector<std::size_t>& active, int level) const {
  if (std::find(active.begin(), active.end(), signature) != active.end()) {
    return "rule cycle: " + c.name + " invokes " + c.rule.pattern +
           " with the same bindings as a pattern still being planned";
  }
  if (level + 1 > options_.max_depth) {
    return "the depth limit (" + std::to_string(options_.max_depth) +
           " levels) was reached repairing " + c.name;
  }
  return std::nullopt;
}

core::Result<Value> single(const Expr& e, const std::vector<Value>& values,
                           const EvalContext& ctx) {
  if (e.kind == Expr::Kind::kVariable) return values.at(static_cast<std::size_t>(e.variable));
  if (e.kind == Expr::Kind::kLiteral) return e.literal;
  auto v = evaluate(e, values, ctx);
  if (!v) return Failure{v.error()};
  if (v->size() != 1) return Failure{Error{e.text + " is a set"}};
  return std::move(v->front());
}

std::size_t invocation_hash(const std::string& pattern, const Inputs& inputs) {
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
  return std::hash<std::string>{}(out);
}

int reservable(const Value& v, const Projection& world) {
  const int r = v.is_id() ? world.robot_index(v.id()) : -1;
  return r >= 0 && !world.robot(r).reserved ? r : -1;
}

PlanNode node_of(const Pattern& p, int level, int order, std::string cause,
                 const std::vector<Value>& values, std::vector<core::StepId> steps) {
  PlanNode n;
  n.pattern = p.name;
  n.level = level;
  n.order = order;
  n.cause = std::move(cause);
  for (std::size_t i = 0; i < values.size(); ++i)
    n.bindings.emplace_back(p.variables[i].name, values[i].to_string());
  n.steps = std::move(steps);
  return n;
}

}  // namespace mrs::planner::engine
