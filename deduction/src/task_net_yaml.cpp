#include "mrs/deduction/task_net_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <sstream>

#include "mrs/core/spelling.hpp"
#include "mrs/core/yaml_reader.hpp"

namespace mrs::deduction {
namespace {

class Loader {
 public:
  explicit Loader(std::string file) : r_(std::move(file)) {}

  void error(const YAML::Node& at, const std::string& message) { r_.error(at, message); }

  std::string scalar(const YAML::Node& n, const std::string& what, bool required = true) {
    if (!n || n.IsNull()) {
      if (required) error(n, what + " is missing");
      return {};
    }
    if (!n.IsScalar()) {
      error(n, what + " must be a string");
      return {};
    }
    return n.Scalar();
  }

  core::Result<TaskNet, core::Diagnostics> load(const std::string& text) {
    auto doc = r_.parse(text);
    if (!doc) return core::Failure{std::move(r_.diagnostics())};
    const YAML::Node root = *doc;
    if (!root || !root.IsMap()) {
      r_.diagnostics().add(r_.file(), 1, 1,
                           "a task net file is a YAML mapping with task_net, initial_state, "
                           "conditions and quadruples");
      return core::Failure{std::move(r_.diagnostics())};
    }
    r_.check_keys(root,
                  {"task_net", "object_kinds", "initial_state", "composite_initial_state",
                   "conditions", "quadruples"},
                  "a task net");
    TaskNet net;
    net.name = scalar(root["task_net"], "task_net (the net's name)");
    net.initial_state = scalar(root["initial_state"], "initial_state");
    net.composite_initial_state =
        scalar(root["composite_initial_state"], "composite_initial_state", false);
    if (const auto kinds = root["object_kinds"]) {
      if (!kinds.IsSequence()) {
        error(kinds, "object_kinds must be a list of object kinds");
      } else {
        for (const auto& k : kinds) net.object_kinds.push_back(scalar(k, "an object kind"));
      }
    }
    read_conditions(root["conditions"], net);
    read_quadruples(root["quadruples"], net);
    if (r_.ok()) net.validate(r_.file(), r_.diagnostics());
    if (!r_.ok()) return core::Failure{std::move(r_.diagnostics())};
    return net;
  }

 private:
  void read_conditions(const YAML::Node& list, TaskNet& net) {
    if (!list || !list.IsSequence()) {
      error(list, "conditions must be a list");
      return;
    }
    for (const auto& c : list) {
      if (!c.IsMap()) {
        error(c,
              "a condition is a mapping: {name: ..., kind: event|position, group: ..., "
              "fallback: true|false}");
        continue;
      }
      r_.check_keys(c, {"name", "kind", "group", "fallback"}, "a condition");
      ConditionDecl d;
      d.name = scalar(c["name"], "a condition's name");
      const auto kind = scalar(c["kind"], "kind", false);
      if (kind == "event") {
        d.kind = ConditionDecl::Kind::kEvent;
        if (!d.name.empty() && d.name != "Grasp" && d.name != "Release") {
          error(c["name"], "the events are Grasp and Release; '" + d.name + "' is not one");
        }
      } else if (!kind.empty() && kind != "position") {
        error(c["kind"], "kind must be 'event' or 'position', not '" + kind + "'");
      }
      d.exclusive_group = scalar(c["group"], "group", false);
      if (const auto f = c["fallback"]) {
        try {
          d.fallback = f.as<bool>();
        } catch (const YAML::Exception&) {
          error(f, "fallback must be true or false");
        }
      }
      if (d.fallback && d.exclusive_group.empty()) {
        error(c, "condition '" + d.name + "' is a fallback but belongs to no group");
      }
      if (net.condition(d.name)) error(c, "condition '" + d.name + "' is declared twice");
      net.conditions.push_back(std::move(d));
    }
  }

  void read_quadruples(const YAML::Node& list, TaskNet& net) {
    if (!list || !list.IsSequence()) {
      error(list, "quadruples must be a list of [start, condition, action, end]");
      return;
    }
    for (const auto& q : list) {
      Quadruple out;
      if (q.IsSequence()) {
        if (q.size() != 4) {
          error(q, "a quadruple is [start state, condition, action or ~, end state]");
          continue;
        }
        out.start = scalar(q[0], "start state");
        const auto cond = scalar(q[1], "condition");
        out.action = q[2].IsNull() ? std::string() : scalar(q[2], "action");
        if (out.action == "-") out.action.clear();
        out.end = scalar(q[3], "end state");
        const auto* d = net.condition(cond);
        if (!d) {
          std::vector<std::string> names;
          for (const auto& c : net.conditions) names.push_back(c.name);
          std::string msg = "condition '" + cond + "' is not declared";
          if (auto near = core::closest_match(cond, names))
            msg += "; did you mean '" + *near + "'?";
          error(q[1], msg);
          continue;
        }
        (d->kind == ConditionDecl::Kind::kEvent ? out.event : out.guard) = cond;
      } else if (q.IsMap()) {
        r_.check_keys(q, {"start", "event", "guard", "action", "end"}, "a quadruple");
        out.start = scalar(q["start"], "start");
        out.event = scalar(q["event"], "event", false);
        out.guard = scalar(q["guard"], "guard", false);
        out.action = scalar(q["action"], "action", false);
        out.end = scalar(q["end"], "end");
      } else {
        error(q, "a quadruple is [start state, condition, action or ~, end state]");
        continue;
      }
      net.quadruples.push_back(std::move(out));
    }
  }

  core::YamlReader r_;
};

}  // namespace

core::Result<TaskNet, core::Diagnostics> load_task_net(const std::string& text,
                                                       const std::string& file) {
  return Loader(file).load(text);
}

core::Result<TaskNet, core::Diagnostics> load_task_net_file(const std::string& path) {
  auto text = core::read_text_file(path);
  if (!text) return core::Failure{std::move(text).error()};
  return load_task_net(*text, path);
}

}  // namespace mrs::deduction
