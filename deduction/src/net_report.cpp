#include "mrs/deduction/net_report.hpp"

#include <fmt/format.h>

namespace mrs::deduction {
namespace {

std::vector<std::string> transition_ids(const PtNet& net, const std::vector<std::uint32_t>& ts) {
  std::vector<std::string> out;
  out.reserve(ts.size());
  for (const auto t : ts) out.push_back(net.transitions[t].id);
  return out;
}

}  // namespace

nlohmann::json reachability_json(const PtNet& net, const ReachabilityReport& r) {
  return {
      {"net", net.id},
      {"places", net.places.size()},
      {"transitions", net.transitions.size()},
      {"arcs", net.arc_count()},
      {"complete", r.complete},
      {"states", r.states},
      {"edges", r.edges},
      {"max_tokens_in_place", r.max_tokens_in_place},
      {"max_tokens_per_marking", r.max_tokens_per_marking},
      {"deadlock", r.deadlock},
      {"deadlock_witness", transition_ids(net, r.deadlock_witness)},
      {"dead_transitions", transition_ids(net, r.dead_transitions)},
      {"quasi_live", r.quasi_live},
      {"live", r.live},
      {"one_safe", r.one_safe},
      {"terminal_sccs",
       r.terminal_sccs ? nlohmann::json(*r.terminal_sccs) : nlohmann::json(nullptr)},
  };
}

std::string reachability_text(const PtNet& net, const ReachabilityReport& r) {
  std::string out = fmt::format("net {}: {} places, {} transitions, {} arcs\n",
                                net.id.empty() ? "(unnamed)" : net.id, net.places.size(),
                                net.transitions.size(), net.arc_count());
  if (!r.complete) {
    out += fmt::format(
        "INCOMPLETE: stopped at the state limit after {} markings; the figures below are lower "
        "bounds, and liveness and the absence of deadlocks are not established\n",
        r.states);
  }
  out += fmt::format("reachable markings: {}   edges: {}\n", r.states, r.edges);
  out += fmt::format("bounds: at most {} token(s) in a place, {} in a marking; {}\n",
                     r.max_tokens_in_place, r.max_tokens_per_marking,
                     r.one_safe ? "one-safe" : "not one-safe");
  if (r.deadlock) {
    const auto ids = transition_ids(net, r.deadlock_witness);
    out += fmt::format("deadlock: yes, reached by firing [{}] ({} step(s))\n", fmt::join(ids, " "),
                       ids.size());
  } else {
    out += r.complete ? "deadlock: none\n" : "deadlock: none found so far\n";
  }
  if (r.dead_transitions.empty()) {
    out += "dead transitions: none\n";
  } else {
    out += fmt::format("dead transitions: {}\n",
                       fmt::join(transition_ids(net, r.dead_transitions), " "));
  }
  if (r.complete && r.terminal_sccs) {
    out += fmt::format("live: {} ({} terminal strongly connected component(s))\n",
                       r.live ? "yes" : "no", *r.terminal_sccs);
  } else if (r.complete) {
    out += fmt::format("live: no ({})\n", r.deadlock ? "it can deadlock" : "a transition is dead");
  }
  return out;
}

nlohmann::json deadlock_json(const PtNet& net, const DeadlockReport& r) {
  return {
      {"net", net.id},
      {"places", net.places.size()},
      {"transitions", net.transitions.size()},
      {"arcs", net.arc_count()},
      {"question", "deadlock"},
      {"search", r.stubborn_sets ? "stubborn_sets" : "full"},
      {"exact", true},
      {"complete", r.complete},
      {"states", r.states},
      {"edges", r.edges},
      {"deadlock", r.deadlock},
      {"deadlock_witness", transition_ids(net, r.witness)},
  };
}

std::string deadlock_text(const PtNet& net, const DeadlockReport& r) {
  std::string out = fmt::format("net {}: {} places, {} transitions, {} arcs\n",
                                net.id.empty() ? "(unnamed)" : net.id, net.places.size(),
                                net.transitions.size(), net.arc_count());
  const char* search = r.stubborn_sets
                           ? "reduced search (stubborn sets, which keep every reachable deadlock: "
                             "the answer is exact)"
                           : "full exploration";
  out += fmt::format("deadlock question only, by {}: {} markings, {} firings\n", search, r.states,
                     r.edges);
  if (r.deadlock) {
    const auto ids = transition_ids(net, r.witness);
    out += fmt::format("deadlock: yes, reached by firing [{}] ({} step(s))\n", fmt::join(ids, " "),
                       ids.size());
  } else if (r.complete) {
    out += "deadlock: none\n";
  } else {
    out += fmt::format(
        "INCOMPLETE: stopped at the state limit after {} markings; deadlock: none found so far, "
        "its absence is not established\n",
        r.states);
  }
  return out;
}

}  // namespace mrs::deduction
