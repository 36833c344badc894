#include "mrs/deduction/dot.hpp"

#include <fmt/format.h>

namespace mrs::deduction {
namespace {

std::string dot_id(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string pt_net_dot(const PtNet& net) {
  std::string out = fmt::format("digraph {} {{\n  rankdir=LR;\n", dot_id(net.id.empty() ? "net" : net.id));
  for (const auto& p : net.places) {
    const std::string label = (p.name.empty() ? p.id : p.name) +
                              (p.initial > 0 ? fmt::format("\\n{}", p.initial) : std::string());
    out += fmt::format("  {} [shape=circle, label={}];\n", dot_id("p:" + p.id), dot_id(label));
  }
  for (const auto& t : net.transitions) {
    out += fmt::format("  {} [shape=box, label={}];\n", dot_id("t:" + t.id),
                       dot_id(t.name.empty() ? t.id : t.name));
    for (const auto& a : t.pre) {
      out += fmt::format("  {} -> {}{};\n", dot_id("p:" + net.places[a.place].id),
                         dot_id("t:" + t.id),
                         a.weight > 1 ? fmt::format(" [label=\"{}\"]", a.weight) : "");
    }
    for (const auto& a : t.post) {
      out += fmt::format("  {} -> {}{};\n", dot_id("t:" + t.id),
                         dot_id("p:" + net.places[a.place].id),
                         a.weight > 1 ? fmt::format(" [label=\"{}\"]", a.weight) : "");
    }
  }
  return out + "}\n";
}

std::string task_net_dot(const TaskNet& net) {
  std::string out = fmt::format("digraph {} {{\n  rankdir=LR;\n", dot_id(net.name));
  for (const auto& s : net.states()) {
    out += fmt::format("  {} [shape=circle{}];\n", dot_id(s),
                       s == net.initial_state ? ", penwidth=3" : "");
  }
  for (std::size_t i = 0; i < net.quadruples.size(); ++i) {
    const auto& q = net.quadruples[i];
    std::string cond = q.event;
    if (!q.guard.empty()) cond += (cond.empty() ? "" : " & ") + q.guard;
    const std::string id = "q" + std::to_string(i + 1);
    if (q.action.empty()) {
      out += fmt::format("  {} [shape=box, label={}];\n", id, dot_id(cond));
    } else {
      out += fmt::format("  {} [shape=box, label=<{}<br/><b>{}</b>>];\n", id, cond, q.action);
    }
    out += fmt::format("  {} -> {};\n  {} -> {};\n", dot_id(q.start), id, id, dot_id(q.end));
  }
  return out + "}\n";
}

}  // namespace mrs::deduction
