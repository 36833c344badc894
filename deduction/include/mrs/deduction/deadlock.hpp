#pragma once

#include <cstdint>
#include <vector>

#include "mrs/deduction/pt_net.hpp"

namespace mrs::deduction {

struct DeadlockOptions {
  /// The search stops after storing this many markings; the report then says it is incomplete.
  std::uint64_t max_states = 20'000'000;
  /// Fire only the enabled transitions of a stubborn set in each marking (exact for deadlocks);
  /// false fires every enabled one (the full reachability graph, for tests and comparisons).
  bool stubborn_sets = true;
};

/// The answer to one question: can the net reach a marking that enables no transition?
///
/// With stubborn sets the search explores a reduced reachability graph that keeps every
/// reachable deadlock, so "no deadlock" from a complete search is a proof, as from the full
/// graph. When `complete` is false the state limit was hit first: a found deadlock is real,
/// its absence is not established.
struct DeadlockReport {
  bool complete = true;
  bool deadlock = false;
  /// A firing sequence (transition indices) from the initial marking to `deadlock_marking`: the
  /// path on which the depth-first search first found it, not always a shortest one (the full
  /// exploration of analyse_reachability gives a shortest).
  std::vector<std::uint32_t> witness;
  Marking deadlock_marking;
  std::uint64_t states = 0;   ///< Markings stored by the search.
  std::uint64_t edges = 0;    ///< Firings the search made.
  bool stubborn_sets = true;  ///< Whether the graph searched was reduced.
};

/// Searches depth-first for a reachable deadlock, stopping at the first one. A stubborn set
/// of marking M (Valmari) is a set of transitions holding an enabled one, closed under two
/// rules: an enabled member brings every transition that takes tokens from one of its input
/// places; a disabled member brings every transition that adds tokens to one of its input
/// places that holds too few (one such place, chosen). Firing only the enabled members of a
/// stubborn set in each marking reaches every deadlock the full graph reaches.
[[nodiscard]] DeadlockReport find_deadlock(const PtNet& net, const DeadlockOptions& options = {});

}  // namespace mrs::deduction
