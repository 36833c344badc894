// The reachability graph as the explorer stores it, and what its liveness check reads from it:
// the terminal strongly connected components, and whether every state leads back to the initial
// one. Internal to mrs_deduction.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "mrs/deduction/reachability.hpp"
#include "state_store.hpp"

namespace mrs::deduction::reach {

struct Graph {
  explicit Graph(Memory& memory)
      : offsets(memory), targets(memory), parent(memory), parent_transition(memory) {}
  Chunked<std::uint64_t> offsets;  // per state, into targets
  Chunked<std::uint32_t> targets;
  Chunked<std::uint32_t> parent;  // BFS tree, for witnesses
  Chunked<std::uint32_t> parent_transition;
};

/// Calls `on_terminal(members)` for each terminal strongly connected component of the first
/// `states` states of `g` (one that no edge leaves), in the order an iterative Tarjan search
/// from state 0 finishes them.
void for_each_terminal_component(
    const Graph& g, std::uint64_t states,
    const std::function<void(const std::vector<std::uint32_t>&)>& on_terminal);

/// Whether every state reaches the initial one (state 0); nullopt if `max_sweeps` sweeps over
/// the edges did not settle it.
std::optional<bool> reaches_initial_everywhere(const Graph& g, std::uint64_t states,
                                               int max_sweeps);

// Whether the `members` of a terminal component together enable every one of `transitions`:
// `enabled(state)` recomputes a marking's enabled transitions, and the look stops as soon as all
// are seen (in a live net, after a few members). `seen_mark[t]` is the last component `t` was
// seen in; `component` numbers this one.
template <typename EnabledAt>
bool enables_every_transition(const std::vector<std::uint32_t>& members, std::uint32_t transitions,
                              EnabledAt& enabled, std::vector<std::uint32_t>& seen_mark,
                              std::uint32_t component) {
  std::uint32_t labels_seen = 0;
  for (const auto m : members) {
    for (const auto t : enabled(m)) {
      if (seen_mark[t] != component) {
        seen_mark[t] = component;
        ++labels_seen;
      }
    }
    if (labels_seen == transitions) break;
  }
  return labels_seen == transitions;
}

// Liveness from the terminal strongly connected components: the net is live when every terminal
// component's labels, the transitions its markings enable, are all the transitions.
template <typename EnabledAt>
void check_liveness(const Graph& g, std::uint64_t states, std::uint32_t transitions,
                    EnabledAt&& enabled, ReachabilityReport& r) {
  std::uint64_t terminals = 0;
  bool live = true;
  std::vector<std::uint32_t> seen_mark(transitions, kNone);
  for_each_terminal_component(g, states, [&](const std::vector<std::uint32_t>& members) {
    const auto component = static_cast<std::uint32_t>(terminals);
    if (!enables_every_transition(members, transitions, enabled, seen_mark, component)) {
      live = false;
    }
    ++terminals;
  });
  r.live = live && transitions > 0;
  r.terminal_sccs = terminals;
}

}  // namespace mrs::deduction::reach
