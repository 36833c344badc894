#include "mrs/deduction/dot.hpp"

#include <fmt/format.h>

#include "mrs/core/escape.hpp"

namespace mrs::deduction {
using core::dot_quoted;

std::string pt_net_dot(const PtNet& net) {
  std::string out =
      fmt::format("digraph {} {{\n  rankdir=LR;\n", dot_quoted(net.id.empty() ? "net" : net.id));
  for (const auto& p : net.places) {
    const std::string label = (p.name.empty() ? p.id : p.name) +
                              (p.initial > 0 ? fmt::format("\n{}", p.initial) : std::string());
    out +=
        fmt::format("  {} [shape=circle, label={}];\n", dot_quoted("p:" + p.id), dot_quoted(label));
  }
  for (const auto& t : net.transitions) {
    out += fmt::format("  {} [shape=box, label={}];\n", dot_quoted("t:" + t.id),
                       dot_quoted(t.name.empty() ? t.id : t.name));
    for (const auto& a : t.pre) {
      out += fmt::format("  {} -> {}{};\n", dot_quoted("p:" + net.places[a.place].id),
                         dot_quoted("t:" + t.id),
                         a.weight > 1 ? fmt::format(" [label=\"{}\"]", a.weight) : "");
    }
    for (const auto& a : t.post) {
      out += fmt::format("  {} -> {}{};\n", dot_quoted("t:" + t.id),
                         dot_quoted("p:" + net.places[a.place].id),
                         a.weight > 1 ? fmt::format(" [label=\"{}\"]", a.weight) : "");
    }
  }
  return out + "}\n";
}

std::string task_net_dot(const TaskNet& net) {
  std::string out = fmt::format("digraph {} {{\n  rankdir=LR;\n", dot_quoted(net.name));
  for (const auto& s : net.states()) {
    out += fmt::format("  {} [shape=circle{}];\n", dot_quoted(s),
                       s == net.initial_state ? ", penwidth=3" : "");
  }
  for (std::size_t i = 0; i < net.quadruples.size(); ++i) {
    const auto& q = net.quadruples[i];
    std::string cond = q.event;
    if (!q.guard.empty()) cond += (cond.empty() ? "" : " & ") + q.guard;
    const std::string id = "q" + std::to_string(i + 1);
    if (q.action.empty()) {
      out += fmt::format("  {} [shape=box, label={}];\n", id, dot_quoted(cond));
    } else {
      out += fmt::format("  {} [shape=box, label=<{}<br/><b>{}</b>>];\n", id,
                         core::xml_escaped(cond), core::xml_escaped(q.action));
    }
    out +=
        fmt::format("  {} -> {};\n  {} -> {};\n", dot_quoted(q.start), id, id, dot_quoted(q.end));
  }
  return out + "}\n";
}

}  // namespace mrs::deduction
