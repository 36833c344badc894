#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "mrs/deduction/pt_net.hpp"

namespace mrs::deduction {

struct ReachabilityOptions {
  /// Exploration stops after this many markings; the report then says it is incomplete.
  std::uint64_t max_states = 20'000'000;
  /// Threads expanding each breadth-first level (1: this thread only). The result does not
  /// depend on it: states are numbered and witnesses chosen as with one thread.
  unsigned threads = 1;
  /// Levels with fewer states than this are expanded by one thread (starting threads costs
  /// more than such a level); tests set it to 1 to split every level.
  std::uint64_t min_parallel_level = 2048;
  /// A level is expanded in rounds of this many states, each merged before the next, which
  /// bounds what the threads hand to the merge; tests set it small so that levels take several
  /// rounds. The result does not depend on it either.
  std::uint64_t round_states = 4096;
};

/// What the reachability graph of a net says about it. Counts follow the Model Checking Contest:
/// `edges` counts labelled edges m -t-> m' (one per enabled transition per marking).
///
/// When `complete` is false the state limit was hit: counts and bounds are lower bounds, a found
/// deadlock is real, but "no deadlock", liveness and dead transitions are not established.
struct ReachabilityReport {
  bool complete = true;
  std::uint64_t states = 0;
  std::uint64_t edges = 0;
  std::uint32_t max_tokens_in_place = 0;
  std::uint64_t max_tokens_per_marking = 0;
  std::vector<std::uint32_t> place_bounds;  ///< Max tokens seen per place.

  bool deadlock = false;
  /// Shortest firing sequence (transition indices) from the initial marking to a deadlock.
  std::vector<std::uint32_t> deadlock_witness;
  Marking deadlock_marking;

  std::vector<std::uint32_t> dead_transitions;  ///< Never enabled in any reachable marking.
  bool quasi_live = false;                      ///< No dead transition.
  bool live = false;  ///< Every terminal SCC holds an edge of every transition.
  /// Counted only when liveness needs the SCCs: a reachable deadlock (a terminal SCC without
  /// edges) or a dead transition already makes the net not live.
  std::optional<std::uint64_t> terminal_sccs;
  bool one_safe = false;
};

/// Explores the reachability graph breadth-first (so witnesses are shortest) with markings packed
/// one bit per place for one-safe nets, else into 4-, 8-, 16- or 32-bit cells (the narrowest
/// that holds the net's bounds, found by trying), over the places that can ever be marked. Each
/// marking is kept once, in the hash table that numbers it; edges are not kept (liveness and
/// witnesses recompute what they need), so memory grows per state, not per edge.
[[nodiscard]] ReachabilityReport analyse_reachability(const PtNet& net,
                                                      const ReachabilityOptions& options = {});

}  // namespace mrs::deduction
