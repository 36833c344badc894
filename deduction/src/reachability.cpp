#include "mrs/deduction/reachability.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "marking.hpp"
#include "state_graph.hpp"
#include "state_store.hpp"

// The explorer: breadth-first, one level at a time, a level's states expanded by threads in
// slices and merged in state order. Its storage is state_store.hpp's, its markings and firing
// marking.hpp's, the graph and the liveness analysis state_graph.hpp's.
namespace mrs::deduction {
namespace reach {
namespace {

// One thread's share of a breadth-first level: it expands states against the table of the
// levels before (read only), and returns, per state, its edges: known states by index, new
// markings as numbered candidates that the merge, in state order, turns into states.
template <typename Cells>
struct Expander {
  static constexpr std::uint32_t kCandidate = std::uint32_t{1} << 31;  // states are < 2^31

  Expander(const FlatNet& flat_net, std::size_t places, std::size_t transitions,
           std::size_t marking_bytes)
      : flat(flat_net),
        enabling(flat_net, places, transitions),
        bytes(marking_bytes),
        current(marking_bytes),
        next(marking_bytes),
        place_bounds(places, 0),
        fired(transitions, 0) {}

  // Expands states [begin, end). False if a place would exceed what `Cells` holds.
  bool expand(std::uint64_t begin, std::uint64_t end, const MarkingStore& arena,
              const StateTable& table, const MarkingHash<Cells>& hasher) {
    edges_of.clear();
    targets.clear();
    candidates.clear();
    candidate_hash.clear();
    candidate_source.clear();
    candidate_label.clear();
    seen.assign(std::bit_ceil(std::max<std::uint64_t>(1024, 4 * (end - begin))), 0);
    for (std::uint64_t s = begin; s < end; ++s) {
      copy_bytes(current.data(), arena.at(s), bytes);
      std::uint64_t tokens = 0;
      const auto& enabled = enabling.of(current.data(), [&](std::uint32_t p, std::uint32_t v) {
        tokens += v;
        place_bounds[p] = std::max(place_bounds[p], v);
      });
      max_tokens = std::max(max_tokens, tokens);
      if (enabled.empty() && !first_deadlock) first_deadlock = static_cast<std::uint32_t>(s);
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
        // Hash now and prefetch the slot: the probes of all successors then overlap.
        const std::uint64_t h = mix(raw + hasher.delta(t));
        table.prefetch(h);
        copy_bytes(succ.data() + succ_hash.size() * bytes, next.data(), bytes);
        succ_hash.push_back(h);
        for (auto i = flat.pre_begin[t]; i < flat.pre_begin[t + 1]; ++i) {
          Cells::set(next.data(), flat.pre[i].place, Cells::get(current.data(), flat.pre[i].place));
        }
        for (auto i = flat.post_begin[t]; i < flat.post_begin[t + 1]; ++i) {
          Cells::set(next.data(), flat.post[i].place,
                     Cells::get(current.data(), flat.post[i].place));
        }
      }
      for (std::size_t k = 0; k < enabled.size(); ++k) {
        const std::uint8_t* m = succ.data() + k * bytes;
        std::uint64_t pos = 0;
        const std::uint32_t target = table.find(m, succ_hash[k], pos);
        if (target != kNone) {
          targets.push_back(target);
          continue;
        }
        targets.push_back(kCandidate | candidate(m, succ_hash[k], s, enabled[k]));
      }
      edges_of.push_back(static_cast<std::uint32_t>(enabled.size()));
    }
    return true;
  }

  // The number of new marking `m` among this expand's candidates, added if not there: a
  // marking of the next level is mostly reached from several states of this one, and the merge
  // (one thread) should see it once per slice, not once per edge.
  std::uint32_t candidate(const std::uint8_t* m, std::uint64_t hash, std::uint64_t source,
                          std::uint32_t label) {
    const std::uint64_t mask = seen.size() - 1;
    const auto tag = static_cast<std::uint32_t>(hash >> 32);
    std::uint64_t pos = hash;
    for (;; ++pos) {
      const std::uint64_t slot = seen[pos & mask];
      if (slot == 0) break;
      const auto c = static_cast<std::uint32_t>(slot) - 1;
      if ((slot >> 32) == tag && same_bytes(candidates.data() + std::size_t{c} * bytes, m, bytes)) {
        return c;
      }
    }
    const auto c = static_cast<std::uint32_t>(candidate_hash.size());
    seen[pos & mask] = (std::uint64_t{tag} << 32) | (c + 1);
    const std::size_t at = candidates.size();
    candidates.resize(at + bytes);
    copy_bytes(candidates.data() + at, m, bytes);
    candidate_hash.push_back(hash);
    candidate_source.push_back(static_cast<std::uint32_t>(source));
    candidate_label.push_back(label);
    if (candidate_hash.size() * 2 > seen.size()) {
      seen.assign(seen.size() * 2, 0);
      const std::uint64_t bigger = seen.size() - 1;
      for (std::uint32_t k = 0; k < candidate_hash.size(); ++k) {
        std::uint64_t p = candidate_hash[k];
        while (seen[p & bigger] != 0) ++p;
        seen[p & bigger] = ((candidate_hash[k] >> 32) << 32) | (k + 1);
      }
    }
    return c;
  }

  const FlatNet& flat;
  Enabling<Cells> enabling;
  std::size_t bytes;
  std::vector<std::uint64_t> seen;  // this expand's candidates: tag << 32 | number + 1
  std::vector<std::uint8_t> current, next, succ;
  std::vector<std::uint64_t> succ_hash;
  // Of the last expand:
  std::vector<std::uint32_t> edges_of;   // per state
  std::vector<std::uint32_t> targets;    // a state, or kCandidate | candidate number
  std::vector<std::uint8_t> candidates;  // markings, `bytes` each
  std::vector<std::uint64_t> candidate_hash;
  std::vector<std::uint32_t> candidate_source, candidate_label;
  // Over all expands:
  std::vector<std::uint32_t> place_bounds;
  std::uint64_t max_tokens = 0;
  std::vector<std::uint8_t> fired;
  std::optional<std::uint32_t> first_deadlock;
};

// Explores with markings packed by `Cells`, breadth-first one level at a time. A level of at
// least `options.min_parallel_level` states is expanded by `threads` threads in slices; the merge
// then takes the slices' new markings in state order, so states are numbered, edges stored and
// witnesses chosen exactly as a single thread does.
template <typename Cells>
class Exploration {
 public:
  Exploration(const PtNet& net, const FlatNet& flat, const ReachabilityOptions& options)
      : net_(net),
        options_(options),
        places_(net.places.size()),
        transitions_(net.transitions.size()),
        bytes_(Cells::bytes(places_)),
        threads_(std::max(1U, options.threads)),
        arena_(bytes_, memory_),
        hasher_(flat, places_, transitions_),
        table_(bytes_, arena_, memory_),
        graph_(memory_) {
    workers_.reserve(threads_);
    for (unsigned i = 0; i < threads_; ++i)
      workers_.emplace_back(flat, places_, transitions_, bytes_);
  }

  /// The report, or nullopt if some place exceeds what `Cells` holds.
  std::optional<ReachabilityReport> explore() {
    if (!start()) return std::nullopt;
    for (std::uint64_t level = 0; level < count_;) {
      const std::uint64_t level_end = count_;
      const unsigned slices = slices_for(level_end - level);
      if (!expand_level(level, level_end, slices)) return std::nullopt;
      // The merge, in state order: new markings become states, edges are stored.
      for (unsigned i = 0; i < slices; ++i) merge_slice(workers_[i]);
      level = level_end;
    }
    graph_.offsets.push_back(graph_.targets.size());
    table_.release();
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
    (void)table_.find(initial.data(), h, pos);
    add(initial.data(), h, pos);
    graph_.parent.push_back(kNone);
    graph_.parent_transition.push_back(kNone);
    return true;
  }

  // A new state of marking `m` (hash `hash`, to go at `pos` of the table).
  std::uint32_t add(const std::uint8_t* m, std::uint64_t hash, std::uint64_t pos) {
    arena_.push(m);
    table_.insert(m, hash, static_cast<std::uint32_t>(count_), pos);
    return static_cast<std::uint32_t>(count_++);
  }

  // How many threads expand a level of `size` states.
  [[nodiscard]] unsigned slices_for(std::uint64_t size) const {
    return size >= std::max<std::uint64_t>(options_.min_parallel_level, threads_) ? threads_ : 1;
  }

  // Expands states [level, level_end) in `slices` slices, one a thread, this thread taking the
  // first. False if a place would exceed what `Cells` holds.
  bool expand_level(std::uint64_t level, std::uint64_t level_end, unsigned slices) {
    const std::uint64_t size = level_end - level;
    std::vector<char> ok(slices, 1);
    {
      const auto slice = [&](unsigned i) {
        ok[i] = workers_[i].expand(level + size * i / slices, level + size * (i + 1) / slices,
                                   arena_, table_, hasher_);
      };
      std::vector<std::jthread> helpers;
      for (unsigned i = 1; i < slices; ++i) helpers.emplace_back(slice, i);
      slice(0);
    }  // joined
    return std::find(ok.begin(), ok.end(), 0) == ok.end();
  }

  // One slice's share of the merge: its new markings become states (those no earlier slice
  // found, while the state limit allows), its edges are stored.
  void merge_slice(const Expander<Cells>& w) {
    resolved_.resize(w.candidate_hash.size());
    for (std::size_t k = 0; k < w.candidate_hash.size(); ++k) {
      if (k + 8 < w.candidate_hash.size()) table_.prefetch(w.candidate_hash[k + 8]);
      const std::uint8_t* m = w.candidates.data() + k * bytes_;
      std::uint64_t pos = 0;
      std::uint32_t target = table_.find(m, w.candidate_hash[k], pos);
      if (target == kNone) {
        if (count_ >= options_.max_states) {
          r_.complete = false;  // a new marking beyond the limit: not explored
        } else {
          target = add(m, w.candidate_hash[k], pos);
          graph_.parent.push_back(w.candidate_source[k]);
          graph_.parent_transition.push_back(w.candidate_label[k]);
        }
      }
      resolved_[k] = target;
    }
    std::size_t e = 0;
    for (const auto edges : w.edges_of) {
      graph_.offsets.push_back(graph_.targets.size());
      for (const auto end = e + edges; e < end; ++e) {
        std::uint32_t target = w.targets[e];
        if ((target & Expander<Cells>::kCandidate) != 0) {
          target = resolved_[target & ~Expander<Cells>::kCandidate];
          if (target == kNone) continue;
        }
        graph_.targets.push_back(target);
      }
    }
  }

  // The report from the finished exploration: counts, bounds, dead transitions, the first
  // deadlock and liveness.
  void summarise() {
    r_.states = count_;
    r_.edges = graph_.targets.size();
    r_.place_bounds.assign(places_, 0);
    std::vector<std::uint8_t> fired(transitions_, 0);
    std::optional<std::uint32_t> first_deadlock;
    for (const auto& w : workers_) {
      for (std::size_t p = 0; p < places_; ++p) {
        r_.place_bounds[p] = std::max(r_.place_bounds[p], w.place_bounds[p]);
      }
      r_.max_tokens_per_marking = std::max(r_.max_tokens_per_marking, w.max_tokens);
      for (std::size_t t = 0; t < transitions_; ++t) fired[t] |= w.fired[t];
      if (w.first_deadlock && (!first_deadlock || *w.first_deadlock < *first_deadlock)) {
        first_deadlock = w.first_deadlock;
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
    if (first_deadlock) report_deadlock(*first_deadlock);
    if (r_.complete) decide_liveness();
  }

  // The deadlock at state `deadlock`: its marking, and the firing sequence that reaches it from
  // the initial marking along the breadth-first tree.
  void report_deadlock(std::uint32_t deadlock) {
    r_.deadlock = true;
    for (std::uint32_t v = deadlock; graph_.parent[v] != kNone; v = graph_.parent[v]) {
      r_.deadlock_witness.push_back(graph_.parent_transition[v]);
    }
    std::reverse(r_.deadlock_witness.begin(), r_.deadlock_witness.end());
    const std::uint8_t* m = arena_.at(deadlock);
    r_.deadlock_marking.resize(places_);
    for (std::uint32_t p = 0; p < places_; ++p) r_.deadlock_marking[p] = Cells::get(m, p);
  }

  // Liveness of the complete graph: the cheap answers first, the terminal components last.
  void decide_liveness() {
    const auto nt = static_cast<std::uint32_t>(transitions_);
    if (r_.deadlock || !r_.dead_transitions.empty()) {
      r_.live = false;  // decided without the SCC pass
    } else if (reaches_initial_everywhere(graph_, count_, 64).value_or(false)) {
      // One strongly connected graph: its only (terminal) component holds every edge, and every
      // transition fired.
      r_.live = nt > 0;
      r_.terminal_sccs = 1;
    } else {
      auto& enabling = workers_.front().enabling;
      check_liveness(
          graph_, count_,
          nt, [&](std::uint32_t v) -> const auto& { return enabling.of(arena_.at(v)); }, r_);
    }
  }

  const PtNet& net_;
  const ReachabilityOptions& options_;
  std::size_t places_;
  std::size_t transitions_;
  std::size_t bytes_;
  unsigned threads_;
  Memory memory_;
  MarkingStore arena_;
  const MarkingHash<Cells> hasher_;
  StateTable table_;
  Graph graph_;
  std::vector<Expander<Cells>> workers_;
  ReachabilityReport r_;
  std::uint64_t count_ = 0;
  std::vector<std::uint32_t> resolved_;  // per candidate of the slice merged: its state
};

}  // namespace
}  // namespace reach

ReachabilityReport analyse_reachability(const PtNet& net, const ReachabilityOptions& user_options) {
  ReachabilityOptions options = user_options;
  // State indexes are 32 bits, and the state table (kept under 70% full) is placed by 32 bits
  // of each marking's hash.
  options.max_states = std::min<std::uint64_t>(options.max_states, std::uint64_t{1} << 31);
  const reach::FlatNet flat(net);
  std::optional<ReachabilityReport> r;
  r = reach::Exploration<reach::BitCells>(net, flat, options).explore();
  if (!r) r = reach::Exploration<reach::WordCells<std::uint8_t>>(net, flat, options).explore();
  if (!r) r = reach::Exploration<reach::WordCells<std::uint16_t>>(net, flat, options).explore();
  if (!r) r = reach::Exploration<reach::WordCells<std::uint32_t>>(net, flat, options).explore();
  if (!r) {
    // Beyond 2^32 tokens in a place: report what a 32-bit exploration cannot say.
    ReachabilityReport out;
    out.complete = false;
    return out;
  }
  return std::move(*r);
}

}  // namespace mrs::deduction
