#include "mrs/deduction/reachability.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "marking.hpp"
#include "marking_set.hpp"
#include "round_threads.hpp"
#include "state_graph.hpp"
#include "state_store.hpp"

// The explorer: breadth-first, one level at a time, a level's states expanded by threads in
// slices and merged in state order. Its markings live in marking_set.hpp's table, firing is
// marking.hpp's, the graph and the liveness analysis state_graph.hpp's.
namespace mrs::deduction {
namespace reach {
namespace {

// One thread's share of a breadth-first level: it expands states against the set of the
// levels before (read only), and returns, per state, its successor of lowest index (a known
// state, or if none is known a numbered candidate), and the new markings as candidates that the
// merge, in state order, turns into states.
template <typename Cells>
struct Expander {
  static constexpr std::uint32_t kCandidate = std::uint32_t{1} << 31;  // states are < 2^31
  using Set = MarkingSet<MarkingHash<Cells>>;

  Expander(const FlatNet& flat_net, std::size_t places, std::size_t transitions,
           std::size_t marking_bytes)
      : flat(flat_net),
        enabling(flat_net, places, transitions),
        bytes(marking_bytes),
        current(marking_bytes),
        next(marking_bytes),
        place_bounds(places, 0),
        fired(transitions, 0) {}

  // Expands states [begin, end), whose markings are in `queue`. False if a place would exceed
  // what `Cells` holds.
  bool expand(std::uint64_t begin, std::uint64_t end, const StateQueue& queue, const Set& set,
              const MarkingHash<Cells>& hasher) {
    lowest.clear();
    known_edges = 0;
    candidates.clear();
    candidate_hash.clear();
    candidate_edges.clear();
    seen.assign(std::bit_ceil(std::max<std::uint64_t>(1024, 4 * (end - begin))), 0);
    for (std::uint64_t s = begin; s < end; ++s) {
      copy_bytes(current.data(), queue.at(s), bytes);
      std::uint64_t tokens = 0;
      const auto& enabled = enabling.of(current.data(), [&](std::uint32_t p, std::uint32_t v) {
        tokens += v;
        place_bounds[p] = std::max(place_bounds[p], v);
      });
      max_tokens = std::max(max_tokens, tokens);
      if (enabled.empty() && !first_deadlock) {
        first_deadlock = static_cast<std::uint32_t>(s);
        deadlock_marking = current;
      }
      if (!successors(enabled, set, hasher)) return false;
      std::uint32_t low = kNone;
      std::uint32_t first_new = kNone;
      for (std::size_t k = 0; k < enabled.size(); ++k) {
        const std::uint8_t* m = succ.data() + k * bytes;
        const std::uint32_t target = set.find(m, succ_hash[k]);
        if (target != kNone) {
          ++known_edges;
          low = std::min(low, target);
          continue;
        }
        const std::uint32_t c = candidate(m, succ_hash[k]);
        ++candidate_edges[c];
        if (first_new == kNone) first_new = c;
      }
      // New states are numbered above the known ones: the lowest successor is a known one if
      // there is one (and then it is lower than s if any successor is).
      lowest.push_back(low != kNone ? low : first_new != kNone ? kCandidate | first_new : kNone);
    }
    return true;
  }

  // Gives back the buffers of the rounds (liveness uses current, next, succ and succ_hash).
  void release_rounds() {
    seen = {};
    lowest = {};
    candidates = {};
    candidate_hash = {};
    candidate_edges = {};
  }

  // The successors of `current` by `enabled` into succ, their hashes into succ_hash, each
  // table slot asked for early so that the probes of all successors overlap. False if a place
  // would exceed what `Cells` holds.
  bool successors(const std::vector<std::uint32_t>& enabled, const Set& set,
                  const MarkingHash<Cells>& hasher) {
    copy_bytes(next.data(), current.data(), bytes);
    const std::uint64_t raw = hasher.raw(current.data());
    succ.resize(enabled.size() * bytes);
    succ_hash.clear();
    for (const std::uint32_t t : enabled) {
      fired[t] = 1;
      // Fire into `next` (a copy of `current`), keep the successor, put the places back.
      for (auto i = flat.pre_begin[t]; i < flat.pre_begin[t + 1]; ++i) {
        const auto p = flat.pre[i].place;
        Cells::set(next.data(), p, Cells::get(next.data(), p) - flat.pre[i].weight);
      }
      for (auto i = flat.post_begin[t]; i < flat.post_begin[t + 1]; ++i) {
        const auto p = flat.post[i].place;
        const std::uint64_t v = std::uint64_t{Cells::get(next.data(), p)} + flat.post[i].weight;
        if (v > Cells::kMax) return false;
        Cells::set(next.data(), p, v);
      }
      const std::uint64_t h = mix(raw + hasher.delta(t));
      set.prefetch(h);
      copy_bytes(succ.data() + succ_hash.size() * bytes, next.data(), bytes);
      succ_hash.push_back(h);
      for (auto i = flat.pre_begin[t]; i < flat.pre_begin[t + 1]; ++i) {
        Cells::set(next.data(), flat.pre[i].place, Cells::get(current.data(), flat.pre[i].place));
      }
      for (auto i = flat.post_begin[t]; i < flat.post_begin[t + 1]; ++i) {
        Cells::set(next.data(), flat.post[i].place, Cells::get(current.data(), flat.post[i].place));
      }
    }
    return true;
  }

  // The number of new marking `m` among this expand's candidates, added if not there: a
  // marking of the next level is mostly reached from several states of this one, and the merge
  // (one thread) should see it once per slice, not once per edge.
  std::uint32_t candidate(const std::uint8_t* m, std::uint64_t hash) {
    const std::uint64_t mask = seen.size() - 1;
    std::uint64_t pos = hash;
    for (;; ++pos) {
      const std::uint32_t slot = seen[pos & mask];
      if (slot == 0) break;
      const std::uint32_t c = slot - 1;
      if (candidate_hash[c] == hash &&
          same_bytes(candidates.data() + std::size_t{c} * bytes, m, bytes)) {
        return c;
      }
    }
    const auto c = static_cast<std::uint32_t>(candidate_hash.size());
    seen[pos & mask] = c + 1;
    const std::size_t at = candidates.size();
    candidates.resize(at + bytes);
    copy_bytes(candidates.data() + at, m, bytes);
    candidate_hash.push_back(hash);
    candidate_edges.push_back(0);
    if (candidate_hash.size() * 2 > seen.size()) {
      seen.assign(seen.size() * 2, 0);
      const std::uint64_t bigger = seen.size() - 1;
      for (std::uint32_t k = 0; k < candidate_hash.size(); ++k) {
        std::uint64_t p = candidate_hash[k];
        while (seen[p & bigger] != 0) ++p;
        seen[p & bigger] = k + 1;
      }
    }
    return c;
  }

  const FlatNet& flat;
  Enabling<Cells> enabling;
  std::size_t bytes;
  // This expand's candidates by hash: number + 1 (0: empty), the full hash compared in
  // candidate_hash first (4 bytes a slot: 64 KiB a thread for a round of 4,096 states).
  std::vector<std::uint32_t> seen;
  std::vector<std::uint8_t> current, next, succ;
  std::vector<std::uint64_t> succ_hash;
  // Of the last expand:
  std::vector<std::uint32_t> lowest;     // per state: a state, kCandidate | candidate, or kNone
  std::uint64_t known_edges = 0;         // edges into states of earlier levels
  std::vector<std::uint8_t> candidates;  // markings, `bytes` each
  std::vector<std::uint64_t> candidate_hash;
  std::vector<std::uint32_t> candidate_edges;  // per candidate: edges into it
  // Over all expands:
  std::vector<std::uint32_t> place_bounds;
  std::uint64_t max_tokens = 0;
  std::vector<std::uint8_t> fired;
  std::optional<std::uint32_t> first_deadlock;
  std::vector<std::uint8_t> deadlock_marking;
};

// Explores with markings packed by `Cells`, breadth-first one level at a time. A level of at
// least `options.min_parallel_level` states is expanded by `threads` threads in slices; the merge
// then takes the slices' new markings in state order, so states are numbered, edges counted and
// witnesses chosen exactly as a single thread does. Per state it keeps the marking (once, in
// the set) and its lowest successor: no edges, no breadth-first tree.
template <typename Cells>
class Exploration {
 public:
  Exploration(const PtNet& net, const FlatNet& flat, const ReachabilityOptions& options,
              bool other_dead)
      : net_(net),
        flat_(flat),
        options_(options),
        other_dead_(other_dead),
        places_(net.places.size()),
        transitions_(net.transitions.size()),
        bytes_(Cells::bytes(places_)),
        threads_(std::max(1U, options.threads)),
        round_(std::max<std::uint64_t>(1, options.round_states)),
        hasher_(flat, places_, transitions_),
        set_(bytes_, hasher_),
        queue_(bytes_),
        graph_(memory_),
        round_threads_(threads_ - 1) {
    workers_.reserve(threads_);
    for (unsigned i = 0; i < threads_; ++i)
      workers_.emplace_back(flat, places_, transitions_, bytes_);
  }

  /// The report, or nullopt if some place exceeds what `Cells` holds.
  std::optional<ReachabilityReport> explore() {
    if (!start()) return std::nullopt;
    for (std::uint64_t level = 0; level < count_;) {
      const std::uint64_t level_end = count_;
      // A level is expanded and merged in rounds of a fixed number of states, so that what the
      // threads hand to the merge stays small however large the level (Dekker-PT-015's took
      // 9 of 53 bytes a state). The rounds do not depend on the threads, nor then does anything
      // the exploration keeps.
      for (std::uint64_t begin = level; begin < level_end;) {
        const std::uint64_t end = std::min(level_end, begin + round_);
        const unsigned slices = slices_for(end - begin);
        if (!expand_round(begin, end, slices)) return std::nullopt;
        // The merge, in state order: new markings become states of the next level.
        for (unsigned i = 0; i < slices; ++i) merge_slice(workers_[i]);
        queue_.pop_until(end);
        begin = end;
      }
      level = level_end;
    }
    // What the rounds used goes before the liveness analysis takes its own.
    queue_ = StateQueue(bytes_);
    resolved_ = {};
    for (auto& w : workers_) w.release_rounds();
    summarise();
    return std::move(r_);
  }

 private:
  // The initial marking as state 0; false if it does not fit `Cells`.
  bool start() {
    std::vector<std::uint8_t> initial(bytes_, 0);
    for (std::uint32_t p = 0; p < places_; ++p) {
      if (net_.places[p].initial > Cells::kMax) return false;
      Cells::set(initial.data(), p, net_.places[p].initial);
    }
    std::uint64_t pos = 0;
    const std::uint64_t h = hasher_(initial.data());
    (void)set_.find(initial.data(), h, pos);
    add(initial.data(), h, pos);
    return true;
  }

  // A new state of marking `m` (hash `hash`, to go at `pos` of the set); its marking joins the
  // queue of states to expand.
  std::uint32_t add(const std::uint8_t* m, std::uint64_t hash, std::uint64_t pos) {
    set_.insert(m, hash, static_cast<std::uint32_t>(count_), pos);
    queue_.push(m);
    return static_cast<std::uint32_t>(count_++);
  }

  // How many threads expand a level of `size` states.
  [[nodiscard]] unsigned slices_for(std::uint64_t size) const {
    return size >= std::max<std::uint64_t>(options_.min_parallel_level, threads_) ? threads_ : 1;
  }

  // Expands states [begin, end) in `slices` slices, each by this thread or a helper. False if a
  // place would exceed what `Cells` holds.
  bool expand_round(std::uint64_t begin, std::uint64_t end, unsigned slices) {
    const std::uint64_t size = end - begin;
    std::vector<char> ok(slices, 1);
    const std::function<void(unsigned)> slice = [&](unsigned i) {
      const std::uint64_t from = begin + size * i / slices;
      ok[i] = workers_[i].expand(from, begin + size * (i + 1) / slices, queue_, set_, hasher_);
    };
    if (slices == 1) {
      slice(0);
    } else {
      round_threads_.run(slices, slice);
    }
    return std::find(ok.begin(), ok.end(), 0) == ok.end();
  }

  // One slice's share of the merge: its new markings become states (those no earlier slice
  // found, while the state limit allows), its edges are counted and lowest successors stored.
  void merge_slice(const Expander<Cells>& w) {
    resolved_.resize(w.candidate_hash.size());
    for (std::size_t k = 0; k < w.candidate_hash.size(); ++k) {
      if (k + 8 < w.candidate_hash.size()) set_.prefetch(w.candidate_hash[k + 8]);
      const std::uint8_t* m = w.candidates.data() + k * bytes_;
      std::uint64_t pos = 0;
      std::uint32_t target = set_.find(m, w.candidate_hash[k], pos);
      if (target == kNone) {
        if (count_ >= options_.max_states) {
          r_.complete = false;  // a new marking beyond the limit: not explored
        } else {
          target = add(m, w.candidate_hash[k], pos);
        }
      }
      if (target != kNone) r_.edges += w.candidate_edges[k];
      resolved_[k] = target;
    }
    r_.edges += w.known_edges;
    for (std::uint32_t low : w.lowest) {
      if (low != kNone && (low & Expander<Cells>::kCandidate) != 0) {
        low = resolved_[low & ~Expander<Cells>::kCandidate];
      }
      graph_.lowest.push_back(low);
    }
  }

  // The report from the finished exploration: counts, bounds, dead transitions, the first
  // deadlock and liveness.
  void summarise() {
    r_.states = count_;
    r_.place_bounds.assign(places_, 0);
    std::vector<std::uint8_t> fired(transitions_, 0);
    const Expander<Cells>* deadlocked = nullptr;
    for (const auto& w : workers_) {
      for (std::size_t p = 0; p < places_; ++p) {
        r_.place_bounds[p] = std::max(r_.place_bounds[p], w.place_bounds[p]);
      }
      r_.max_tokens_per_marking = std::max(r_.max_tokens_per_marking, w.max_tokens);
      for (std::size_t t = 0; t < transitions_; ++t) fired[t] |= w.fired[t];
      if (w.first_deadlock &&
          (deadlocked == nullptr || *w.first_deadlock < *deadlocked->first_deadlock)) {
        deadlocked = &w;
      }
    }
    r_.max_tokens_in_place =
        r_.place_bounds.empty() ? 0
                                : *std::max_element(r_.place_bounds.begin(), r_.place_bounds.end());
    r_.one_safe = r_.max_tokens_in_place <= 1;
    for (std::uint32_t t = 0; t < transitions_; ++t) {
      if (fired[t] == 0) r_.dead_transitions.push_back(t);
    }
    r_.quasi_live = r_.dead_transitions.empty();
    if (deadlocked != nullptr) {
      report_deadlock(*deadlocked->first_deadlock, deadlocked->deadlock_marking);
    }
    if (r_.complete) decide_liveness();
  }

  // The deadlock at state `deadlock`, of marking `marking`, and the firing sequence that reaches
  // it from the initial marking along the breadth-first tree, which is not stored: a state's
  // parent in it is the first state of the level before that reached it, which is its
  // predecessor of lowest index (no predecessor is on an earlier level, and the levels are
  // numbered in order); the step is the first transition (by index) that leads from it, as the
  // exploration found it. Predecessors are found by firing backwards and looking the marking up.
  void report_deadlock(std::uint32_t deadlock, const std::vector<std::uint8_t>& marking) {
    r_.deadlock = true;
    std::vector<std::uint8_t> m = marking;
    std::vector<std::uint8_t> before(bytes_), parent_marking(bytes_);
    for (std::uint32_t v = deadlock; v != 0;) {
      std::uint32_t parent = kNone;
      std::uint32_t step = kNone;
      for (std::uint32_t t = 0; t < transitions_; ++t) {
        if (!unfire(m.data(), t, before.data())) continue;
        const std::uint32_t u = set_.find(before.data(), hasher_(before.data()));
        if (u < parent) {
          parent = u;
          step = t;
          parent_marking.swap(before);
        }
      }
      if (parent == kNone) {
        // Every reached state but the initial one was reached from a state in the set.
        spdlog::critical("reachability: state {} has no predecessor among the states found", v);
        std::abort();
      }
      r_.deadlock_witness.push_back(step);
      m.swap(parent_marking);
      v = parent;
    }
    std::reverse(r_.deadlock_witness.begin(), r_.deadlock_witness.end());
    r_.deadlock_marking.resize(places_);
    for (std::uint32_t p = 0; p < places_; ++p) {
      r_.deadlock_marking[p] = Cells::get(marking.data(), p);
    }
  }

  // `before` = the marking that firing `t` turns into `after`; false if none (`after` lacks
  // t's outputs, or the tokens do not fit `Cells`).
  bool unfire(const std::uint8_t* after, std::uint32_t t, std::uint8_t* before) const {
    copy_bytes(before, after, bytes_);
    for (auto i = flat_.post_begin[t]; i < flat_.post_begin[t + 1]; ++i) {
      const auto p = flat_.post[i].place;
      const std::uint32_t v = Cells::get(before, p);
      if (v < flat_.post[i].weight) return false;
      Cells::set(before, p, v - flat_.post[i].weight);
    }
    for (auto i = flat_.pre_begin[t]; i < flat_.pre_begin[t + 1]; ++i) {
      const auto p = flat_.pre[i].place;
      const std::uint64_t v = std::uint64_t{Cells::get(before, p)} + flat_.pre[i].weight;
      if (v > Cells::kMax) return false;
      Cells::set(before, p, v);
    }
    return true;
  }

  // Liveness of the complete graph: the cheap answers first, the terminal components last.
  void decide_liveness() {
    const auto nt = static_cast<std::uint32_t>(transitions_);
    if (r_.deadlock || !r_.dead_transitions.empty() || other_dead_) {
      r_.live = false;  // decided without the SCC pass
    } else if (reaches_initial_everywhere()) {
      // One strongly connected graph: its only (terminal) component holds every edge, and every
      // transition fired.
      r_.live = nt > 0;
      r_.terminal_sccs = 1;
    } else {
      // The search over components reads markings by state number, which the set does not
      // keep: an index of them is built for it.
      std::vector<const std::uint8_t*> marking_of(count_);
      set_.for_each([&](std::uint32_t v, const std::uint8_t* m) { marking_of[v] = m; });
      auto& enabling = workers_.front().enabling;
      check_liveness(
          count_,
          [&](std::uint32_t v, std::vector<std::uint32_t>& out) { successors(marking_of[v], out); },
          nt, [&](std::uint32_t v) -> const auto& { return enabling.of(marking_of[v]); }, r_);
    }
  }

  // Whether every state reaches the initial one, which, as state 0 reaches every state, makes
  // the graph one strongly connected component. First, the chains of lowest successors: where
  // they lead to state 0, the states on them do (all states of Dekker-PT-015 and
  // SwimmingPool-PT-02). Then the local minima, states with no lower successor: following lower
  // successors from any state ends at one or at state 0, so every state reaches state 0 if every
  // local minimum does. The successors of the minima not settled yet are recomputed once, and
  // where their chains end kept; sweeps over them mark the minima with a successor known to
  // reach state 0 (itself, or the minimum its chain ends at), until all are marked (yes) or a
  // sweep marks none (no: the search over components then decides, as after 64 sweeps).
  // Kanban-PT-00005 has 11,465 minima in 2,546,432 states and needs 11 sweeps.
  bool reaches_initial_everywhere() {
    std::vector<std::uint8_t> reaches = reach_initial_by_lowest(graph_, count_);
    if (std::find(reaches.begin(), reaches.end(), 0) == reaches.end()) return true;
    chain_ends(graph_, count_);
    // Per minimum not settled: where the chains of its successors end, computed once.
    struct Minimum {
      std::uint32_t v;
      std::uint32_t count;
      std::uint64_t begin;  // in ends
    };
    std::vector<Minimum> minima;
    std::vector<std::uint32_t> ends;
    std::vector<std::uint32_t> out;
    set_.for_each([&](std::uint32_t v, const std::uint8_t* m) {
      if (reaches[v] != 0 || graph_.lowest[v] != v) return;
      out.clear();
      successors(m, out);
      const std::uint64_t begin = ends.size();
      for (const auto w : out) {
        if (reaches[w] != 0) {
          reaches[v] = 1;
          ends.resize(begin);
          return;
        }
        ends.push_back(graph_.lowest[w]);
      }
      minima.push_back({v, static_cast<std::uint32_t>(ends.size() - begin), begin});
    });
    std::sort(minima.begin(), minima.end(),
              [](const Minimum& a, const Minimum& b) { return a.v < b.v; });
    std::uint64_t left = minima.size();
    for (int sweep = 0; left > 0 && sweep < 64; ++sweep) {
      std::uint64_t added = 0;
      for (std::size_t k = 0; k < minima.size(); ++k) {
        // Both ways by turns: a path through the minima is followed within one sweep as long as
        // it runs the sweep's way.
        const Minimum& n = minima[sweep % 2 == 0 ? minima.size() - 1 - k : k];
        if (reaches[n.v] != 0) continue;
        const auto first = ends.begin() + static_cast<std::ptrdiff_t>(n.begin);
        if (std::any_of(first, first + n.count, [&](std::uint32_t e) { return reaches[e] != 0; })) {
          reaches[n.v] = 1;
          ++added;
        }
      }
      if (added == 0) return false;
      left -= added;
    }
    return left == 0;
  }

  // The states that marking `m` leads to, by each transition it enables.
  void successors(const std::uint8_t* m, std::vector<std::uint32_t>& out) {
    auto& w = workers_.front();
    copy_bytes(w.current.data(), m, bytes_);
    const auto& enabled = w.enabling.of(m);
    (void)w.successors(enabled, set_, hasher_);  // they fitted when explored
    for (std::size_t k = 0; k < enabled.size(); ++k) {
      out.push_back(set_.find(w.succ.data() + k * bytes_, w.succ_hash[k]));
    }
  }

  const PtNet& net_;
  const FlatNet& flat_;
  const ReachabilityOptions& options_;
  bool other_dead_;  // transitions left out of the net explored are dead
  std::size_t places_;
  std::size_t transitions_;
  std::size_t bytes_;
  unsigned threads_;
  std::uint64_t round_;  // states expanded before a merge
  Memory memory_;
  const MarkingHash<Cells> hasher_;
  MarkingSet<MarkingHash<Cells>> set_;
  StateQueue queue_;  // the markings of the states not yet expanded
  Graph graph_;
  std::vector<Expander<Cells>> workers_;
  ReachabilityReport r_;
  std::uint64_t count_ = 0;
  std::vector<std::uint32_t> resolved_;  // per candidate of the slice merged: its state
  RoundThreads round_threads_;           // last: its threads stop before the rest goes
};

// The part of a net that can ever act: the places that can ever hold a token and the
// transitions that can ever be enabled, over-approximated from the initial marking (a
// transition may fire once all its input places may be marked; then its output places may be).
// Every other place stays empty and every other transition dead, so exploring the part gives
// the same markings, on fewer places (NeoElection-PT-3: 80 of 972).
struct ActivePart {
  explicit ActivePart(const PtNet& net) {
    std::vector<std::uint8_t> marked(net.places.size(), 0), enabled(net.transitions.size(), 0);
    for (std::uint32_t p = 0; p < net.places.size(); ++p) marked[p] = net.places[p].initial > 0;
    for (bool changed = true; changed;) {
      changed = false;
      for (std::uint32_t t = 0; t < net.transitions.size(); ++t) {
        const auto& tr = net.transitions[t];
        if (enabled[t] != 0 || !std::all_of(tr.pre.begin(), tr.pre.end(),
                                            [&](const ArcEnd& a) { return marked[a.place]; })) {
          continue;
        }
        enabled[t] = 1;
        changed = true;
        for (const auto& a : tr.post) marked[a.place] = 1;
      }
    }
    for (std::uint32_t p = 0; p < net.places.size(); ++p) {
      if (marked[p] != 0) places.push_back(p);
    }
    for (std::uint32_t t = 0; t < net.transitions.size(); ++t) {
      if (enabled[t] != 0) transitions.push_back(t);
    }
  }
  [[nodiscard]] bool whole(const PtNet& net) const {
    return places.size() == net.places.size() && transitions.size() == net.transitions.size();
  }
  // The net of the part alone, its nodes in the original order (so the exploration numbers
  // states as on the whole net).
  [[nodiscard]] PtNet net(const PtNet& whole_net) const {
    std::vector<std::uint32_t> place_index(whole_net.places.size(), kNone);
    PtNet out;
    for (const auto p : places) {
      place_index[p] = static_cast<std::uint32_t>(out.places.size());
      out.places.push_back({whole_net.places[p].id, {}, whole_net.places[p].initial, {}});
    }
    for (const auto t : transitions) {
      Transition tr{whole_net.transitions[t].id, {}, {}, {}, {}};
      for (auto a : whole_net.transitions[t].pre)
        tr.pre.push_back({place_index[a.place], a.weight});
      for (auto a : whole_net.transitions[t].post)
        tr.post.push_back({place_index[a.place], a.weight});
      out.transitions.push_back(std::move(tr));
    }
    return out;
  }
  // The report of the part's exploration, `r`, as the whole net's.
  [[nodiscard]] ReachabilityReport widen(const PtNet& whole_net, ReachabilityReport r) const {
    std::vector<std::uint32_t> bounds(whole_net.places.size(), 0);
    for (std::size_t i = 0; i < places.size(); ++i) bounds[places[i]] = r.place_bounds[i];
    r.place_bounds = std::move(bounds);
    if (r.deadlock) {
      Marking m(whole_net.places.size(), 0);
      for (std::size_t i = 0; i < places.size(); ++i) m[places[i]] = r.deadlock_marking[i];
      r.deadlock_marking = std::move(m);
      for (auto& t : r.deadlock_witness) t = transitions[t];
    }
    std::vector<std::uint8_t> dead(whole_net.transitions.size(), 1);
    for (const auto t : transitions) dead[t] = 0;
    for (const auto t : r.dead_transitions) dead[transitions[t]] = 1;
    r.dead_transitions.clear();
    for (std::uint32_t t = 0; t < whole_net.transitions.size(); ++t) {
      if (dead[t] != 0) r.dead_transitions.push_back(t);
    }
    r.quasi_live = r.dead_transitions.empty();
    return r;
  }
  std::vector<std::uint32_t> places, transitions;
};

// The exploration of `net`, in the narrowest cells that hold its bounds (found by trying).
std::optional<ReachabilityReport> explore(const PtNet& net, const ReachabilityOptions& options,
                                          bool other_dead) {
  const FlatNet flat(net);
  std::optional<ReachabilityReport> r;
  r = Exploration<BitCells>(net, flat, options, other_dead).explore();
  if (!r) r = Exploration<NibbleCells>(net, flat, options, other_dead).explore();
  if (!r) r = Exploration<WordCells<std::uint8_t>>(net, flat, options, other_dead).explore();
  if (!r) r = Exploration<WordCells<std::uint16_t>>(net, flat, options, other_dead).explore();
  if (!r) r = Exploration<WordCells<std::uint32_t>>(net, flat, options, other_dead).explore();
  return r;
}

}  // namespace
}  // namespace reach

ReachabilityReport analyse_reachability(const PtNet& net, const ReachabilityOptions& user_options) {
  ReachabilityOptions options = user_options;
  // State indexes are 32 bits, with the top bit free for the merge's candidates.
  options.max_states = std::min<std::uint64_t>(options.max_states, std::uint64_t{1} << 31);
  const reach::ActivePart part(net);
  std::optional<ReachabilityReport> r;
  if (part.whole(net)) {
    r = reach::explore(net, options, false);
  } else {
    r = reach::explore(part.net(net), options, true);
    if (r) r = part.widen(net, std::move(*r));
  }
  if (!r) {
    // Beyond 2^32 tokens in a place: report what a 32-bit exploration cannot say.
    ReachabilityReport out;
    out.complete = false;
    return out;
  }
  return std::move(*r);
}

}  // namespace mrs::deduction
