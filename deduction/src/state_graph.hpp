// The reachability graph as the explorer keeps it, and what its liveness check reads from it:
// the terminal strongly connected components, and whether every state leads back to the initial
// one. Internal to mrs_deduction.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "mrs/deduction/reachability.hpp"
#include "state_store.hpp"

namespace mrs::deduction::reach {

// The graph's edges are not stored (at 4 bytes an edge they were most of the memory: Dekker has
// 60 a marking); successors are recomputed from the markings when needed, predecessors by
// firing backwards. What is kept per state is its successor of lowest index, which mostly shows
// with little work that every state leads back to the initial one.
struct Graph {
  explicit Graph(Memory& memory) : lowest(memory) {}
  Chunked<std::uint32_t> lowest;  // the successor of lowest index (kNone: none, or not stored)
};

/// A state's successors: appends them to the vector.
using Successors = std::function<void(std::uint32_t, std::vector<std::uint32_t>&)>;

/// For each of the first `states` states of `g`, 1 if following the edges to lowest successors
/// from it reaches state 0, else 0 (the chain ends, or runs in a circle, elsewhere).
std::vector<std::uint8_t> reach_initial_by_lowest(const Graph& g, std::uint64_t states);

/// Replaces each of the first `states` entries of `g.lowest` by where following lower successors
/// (lowest successors lower than their state) from the state ends: a state without a lower
/// successor (a local minimum, itself included).
void chain_ends(Graph& g, std::uint64_t states);

/// Calls `on_terminal(members)` for each terminal strongly connected component of the `states`
/// states (one that no edge leaves), in the order an iterative Tarjan search from state 0
/// finishes them. The successor lists of the states on the search's path are kept meanwhile.
void for_each_terminal_component(
    std::uint64_t states, const Successors& successors,
    const std::function<void(const std::vector<std::uint32_t>&)>& on_terminal);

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
void check_liveness(std::uint64_t states, const Successors& successors, std::uint32_t transitions,
                    EnabledAt&& enabled, ReachabilityReport& r) {
  std::uint64_t terminals = 0;
  bool live = true;
  std::vector<std::uint32_t> seen_mark(transitions, kNone);
  for_each_terminal_component(states, successors, [&](const std::vector<std::uint32_t>& members) {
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
