#include "mrs/planner/plan_json.hpp"

#include "mrs/core/strong_id_json.hpp"

#include "mrs/core/escape.hpp"

namespace mrs::planner {
namespace {

nlohmann::json position(const Pose& p) {
  const auto& t = p.translation();
  return {t.x(), t.y(), t.z()};
}

void tree_lines(const PlanNode& n, std::string& out) {
  out += std::string(static_cast<std::size_t>(2 * (n.level - 1)), ' ') + std::to_string(n.order) +
         ". " + n.pattern + " (level " + std::to_string(n.level) + ")";
  if (!n.cause.empty()) out += " <- " + n.cause;
  for (const auto& [k, v] : n.bindings) {
    if (k == "?agent" || k == "?object" || k == "?object_1" || k == "?object_2" ||
        k == "?compound_object") {
      out += "  " + k + "=" + v;
    }
  }
  out += "\n";
  for (const auto& c : n.children) tree_lines(c, out);
}

}  // namespace

nlohmann::json to_json(const PlanNode& node) {
  nlohmann::json bindings = nlohmann::json::object();
  for (const auto& [k, v] : node.bindings) bindings[k] = v;
  nlohmann::json children = nlohmann::json::array();
  for (const auto& c : node.children) children.push_back(to_json(c));
  return {{"pattern", node.pattern}, {"level", node.level},  {"order", node.order},
          {"cause", node.cause},     {"bindings", bindings}, {"steps", node.steps},
          {"children", children}};
}

nlohmann::json to_json(const Plan& plan) {
  nlohmann::json j;
  j["task_seq"] = plan.task_seq;
  j["action"] = plan.action;
  j["pattern"] = plan.pattern;
  j["status"] = to_string(plan.status);
  j["tree"] = to_json(plan.tree);
  auto& ex = j["explanation"] = nlohmann::json::array();
  for (const auto& e : plan.explanation) {
    ex.push_back({{"pattern", e.pattern},
                  {"level", e.level},
                  {"constraint", e.constraint},
                  {"holds", e.holds},
                  {"detail", e.detail},
                  {"rule", e.rule},
                  {"solution", e.solution}});
  }
  auto& steps = j["steps"] = nlohmann::json::array();
  for (const auto& s : plan.steps) {
    nlohmann::json step = {{"id", s.id},
                           {"robot", s.robot},
                           {"primitive", to_string(s.primitive.kind)},
                           {"object", s.primitive.object},
                           {"after", s.after},
                           {"pattern", s.pattern},
                           {"level", s.level},
                           {"estimated_start_s", s.start_s},
                           {"estimated_end_s", s.end_s}};
    if (s.primitive.kind == StepKind::kMoveTo) step["target"] = position(s.primitive.target);
    if (!s.target_of.empty()) step["target_of"] = s.target_of;
    if (s.primitive.kind == StepKind::kWeld) {
      step["other"] = s.primitive.other;
      step["composite"] = s.primitive.composite;
    }
    if (s.primitive.kind == StepKind::kHold || s.primitive.kind == StepKind::kWeld)
      step["duration_s"] = s.primitive.duration_s;
    steps.push_back(std::move(step));
  }
  if (plan.user_request) {
    const auto& u = *plan.user_request;
    j["user_request"] = {{"pattern", u.pattern},       {"level", u.level},
                         {"constraint", u.constraint}, {"variable", u.variable},
                         {"objects", u.objects},       {"message", u.message},
                         {"bypassable", u.bypassable}, {"chain", u.chain}};
  }
  if (!plan.failure.empty()) j["failure"] = plan.failure;
  j["validated"] = plan.validated;
  j["estimated_makespan_s"] = plan.makespan_s;
  j["estimated_sequential_s"] = plan.sequential_s;
  const auto& r = plan.search;
  j["search"] = {{"nodes", r.nodes},
                 {"plans", r.plans},
                 {"exhausted", r.exhausted},
                 {"unproven", r.unproven},
                 {"first_answer", r.first_answer},
                 {"arm_checks", r.arm_checks},
                 {"invalid", r.invalid}};
  if (!r.invalid_fault.empty()) j["search"]["invalid_fault"] = r.invalid_fault;
  if (!r.stopped_by.empty()) j["search"]["stopped_by"] = r.stopped_by;
  if (!r.decided.empty()) {
    j["search"]["decided"] = r.decided;
    j["search"]["dead_ends"] = r.dead_ends;
  }
  auto& alts = j["alternatives"] = nlohmann::json::array();
  for (const auto& a : plan.alternatives) {
    nlohmann::json aj = to_json(a);
    aj.erase("alternatives");
    aj.erase("explanation");
    aj.erase("search");
    alts.push_back(std::move(aj));
  }
  return j;
}

namespace {

using core::dot_quoted;

void dot_node(const PlanNode& n, std::string& out) {
  std::string label =
      std::to_string(n.order) + ". " + n.pattern + "\nlevel " + std::to_string(n.level);
  for (const auto& [k, v] : n.bindings) {
    if (k == "?agent" || k == "?object" || k == "?compound_object") label += "\n" + k + " = " + v;
  }
  out += "  n" + std::to_string(n.order) + " [label=" + dot_quoted(label) + "];\n";
  for (const auto& c : n.children) {
    dot_node(c, out);
    out += "  n" + std::to_string(n.order) + " -> n" + std::to_string(c.order) +
           " [label=" + dot_quoted(c.cause) + "];\n";
  }
}

}  // namespace

std::string plan_dot(const Plan& plan) {
  std::string out = "digraph plan {\n  rankdir=TB;\n  node [shape=box, fontname=Helvetica];\n";
  dot_node(plan.tree, out);
  return out + "}\n";
}

std::string pattern_dot(const Pattern& p) {
  std::string out =
      "digraph " + dot_quoted(p.name) + " {\n  rankdir=LR;\n  node [fontname=Helvetica];\n";
  for (std::size_t i = 0; i < p.variables.size(); ++i) {
    const auto& v = p.variables[i];
    const char* how = v.source == VariableDecl::Source::kInput   ? "input"
                      : v.source == VariableDecl::Source::kValue ? v.expr.text.c_str()
                                                                 : v.expr.text.c_str();
    out += "  v" + std::to_string(i) + " [shape=ellipse, label=" + dot_quoted(v.name + "\n" + how) +
           "];\n";
  }
  for (std::size_t i = 0; i < p.constraints.size(); ++i) {
    const auto& c = p.constraints[i];
    std::string rule;
    switch (c.rule.kind) {
      case Rule::Kind::kReassign:
        rule = "reassign";
        for (int v : c.rule.reassign) rule += " " + p.variables[static_cast<std::size_t>(v)].name;
        break;
      case Rule::Kind::kInvoke:
        rule = "invoke " + c.rule.pattern;
        break;
      case Rule::Kind::kAskUser:
        rule = "ask_user";
        break;
    }
    const std::string group = c.group.empty() ? "unary" : "group " + c.group;
    out += "  c" + std::to_string(i) +
           " [shape=box, label=" + dot_quoted(c.name + "\n(" + group + ")\n" + rule) + "];\n";
    for (int v : c.reads)
      out += "  v" + std::to_string(v) + " -> c" + std::to_string(i) + " [arrowhead=none];\n";
  }
  return out + "}\n";
}

std::string tree_text(const PlanNode& node) {
  std::string out;
  tree_lines(node, out);
  return out;
}

}  // namespace mrs::planner
