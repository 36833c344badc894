#include "mrs/deduction/reachability.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>

namespace mrs::deduction {
namespace {

// Transitions as flat index/weight arrays, for the inner loop.
struct FlatNet {
  explicit FlatNet(const PtNet& net) {
    pre_begin.push_back(0);
    post_begin.push_back(0);
    for (const auto& t : net.transitions) {
      for (const auto& a : t.pre) pre.push_back(a);
      for (const auto& a : t.post) post.push_back(a);
      pre_begin.push_back(static_cast<std::uint32_t>(pre.size()));
      post_begin.push_back(static_cast<std::uint32_t>(post.size()));
    }
    // A transition can only be enabled where its first input place is marked: index them by
    // that place, so a sparse marking checks few transitions.
    by_first_input.resize(net.places.size());
    for (std::uint32_t t = 0; t < net.transitions.size(); ++t) {
      if (net.transitions[t].pre.empty()) {
        always.push_back(t);
      } else {
        by_first_input[net.transitions[t].pre.front().place].push_back(t);
      }
    }
  }
  std::vector<ArcEnd> pre, post;
  std::vector<std::uint32_t> pre_begin, post_begin;
  std::vector<std::vector<std::uint32_t>> by_first_input;
  std::vector<std::uint32_t> always;
};

std::uint64_t hash_bytes(const unsigned char* p, std::size_t n) {
  std::uint64_t h = 0x9e3779b97f4a7c15ULL ^ n;
  while (n >= 8) {
    std::uint64_t w;
    std::memcpy(&w, p, 8);
    h = (h ^ w) * 0xff51afd7ed558ccdULL;
    h ^= h >> 32;
    p += 8;
    n -= 8;
  }
  std::uint64_t w = 0;
  std::memcpy(&w, p, n);
  h = (h ^ w) * 0xc4ceb9fe1a85ec53ULL;
  return h ^ (h >> 29);
}

// Append-only storage in fixed chunks: growing never copies what is stored (with millions of
// markings, doubling a vector spent most of the exploration in memmove and page faults).
template <typename T, unsigned kChunkBits = 20>
class Chunked {
 public:
  void push_back(T v) {
    if ((size_ & kMask) == 0 && (size_ >> kChunkBits) == chunks_.size()) {
      chunks_.push_back(std::make_unique_for_overwrite<T[]>(std::size_t{1} << kChunkBits));
    }
    chunks_[size_ >> kChunkBits][size_ & kMask] = v;
    ++size_;
  }
  T operator[](std::uint64_t i) const { return chunks_[i >> kChunkBits][i & kMask]; }
  [[nodiscard]] std::uint64_t size() const noexcept { return size_; }

 private:
  static constexpr std::uint64_t kMask = (std::uint64_t{1} << kChunkBits) - 1;
  std::vector<std::unique_ptr<T[]>> chunks_;
  std::uint64_t size_ = 0;
};

// Markings of `bytes` bytes each, 4096 markings per chunk.
class MarkingStore {
 public:
  explicit MarkingStore(std::size_t bytes) : bytes_(std::max<std::size_t>(bytes, 1)) {}
  void push(const std::uint8_t* m) {
    if ((count_ & kMask) == 0) {
      chunks_.push_back(std::make_unique_for_overwrite<std::uint8_t[]>((kMask + 1) * bytes_));
    }
    std::memcpy(at(count_), m, bytes_);
    ++count_;
  }
  [[nodiscard]] std::uint8_t* at(std::uint64_t s) const {
    return chunks_[s >> kBits].get() + (s & kMask) * bytes_;
  }

 private:
  static constexpr unsigned kBits = 12;
  static constexpr std::uint64_t kMask = (std::uint64_t{1} << kBits) - 1;
  std::size_t bytes_;
  std::uint64_t count_ = 0;
  std::vector<std::unique_ptr<std::uint8_t[]>> chunks_;
};

// How a marking is packed: one bit per place (one-safe nets: most MCC models), or 8-, 16- or
// 32-bit cells. Smaller markings hash, compare and cache better.
struct BitCells {
  static constexpr std::uint64_t kMax = 1;
  static std::size_t bytes(std::size_t n) { return (n + 7) / 8; }
  static std::uint32_t get(const std::uint8_t* m, std::uint32_t p) {
    return (m[p >> 3] >> (p & 7)) & 1U;
  }
  static void set(std::uint8_t* m, std::uint32_t p, std::uint64_t v) {
    m[p >> 3] = static_cast<std::uint8_t>((m[p >> 3] & ~(1U << (p & 7))) | (v << (p & 7)));
  }
};
template <typename C>
struct WordCells {
  static constexpr std::uint64_t kMax = std::numeric_limits<C>::max();
  static std::size_t bytes(std::size_t n) { return n * sizeof(C); }
  static std::uint32_t get(const std::uint8_t* m, std::uint32_t p) {
    C v;
    std::memcpy(&v, m + std::size_t{p} * sizeof(C), sizeof(C));
    return v;
  }
  static void set(std::uint8_t* m, std::uint32_t p, std::uint64_t v) {
    const C c = static_cast<C>(v);
    std::memcpy(m + std::size_t{p} * sizeof(C), &c, sizeof(C));
  }
};

struct Graph {
  Chunked<std::uint64_t> offsets;  // per state, into targets/labels
  Chunked<std::uint32_t> targets;
  Chunked<std::uint32_t> labels;
  Chunked<std::uint32_t> parent;  // BFS tree, for witnesses
  Chunked<std::uint32_t> parent_transition;
};

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Explores with markings packed by `Cells`. Returns nullopt if some place exceeds its range.
template <typename Cells>
std::optional<ReachabilityReport> explore(const PtNet& net, const ReachabilityOptions& options,
                                          Graph& g) {
  const std::size_t n = net.places.size();
  const std::size_t bytes = Cells::bytes(n);
  MarkingStore arena(bytes);
  const FlatNet flat(net);
  ReachabilityReport r;
  r.place_bounds.assign(n, 0);
  g = Graph{};

  // Open addressing; each slot holds the top 32 bits of the marking's hash and its index, so
  // most probes are settled without touching the arena.
  constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
  std::vector<std::uint64_t> table(1024, kEmpty);
  std::uint64_t count = 0;
  const auto hash_of = [&](const std::uint8_t* m) { return hash_bytes(m, bytes); };
  const auto grow_table = [&] {
    std::vector<std::uint64_t> bigger(table.size() * 2, kEmpty);
    const std::size_t mask = bigger.size() - 1;
    for (const auto slot : table) {
      if (slot == kEmpty) continue;
      auto h = hash_of(arena.at(slot & 0xffffffffU));
      while (bigger[h & mask] != kEmpty) ++h;
      bigger[h & mask] = slot;
    }
    table.swap(bigger);
  };
  // Finds `m`; kNone if absent. On return `h` is the slot where it is, or would go.
  const auto find = [&](const std::uint8_t* m, std::uint64_t& h) -> std::uint32_t {
    const std::size_t mask = table.size() - 1;
    const std::uint64_t tag = h >> 32;
    for (;; ++h) {
      const std::uint64_t slot = table[h & mask];
      if (slot == kEmpty) return kNone;
      if ((slot >> 32) == tag && std::memcmp(arena.at(slot & 0xffffffffU), m, bytes) == 0) {
        return static_cast<std::uint32_t>(slot & 0xffffffffU);
      }
    }
  };
  // Adds `m`, not yet present, whose probe ended at `h`.
  const auto insert = [&](const std::uint8_t* m, std::uint64_t hash, std::uint64_t h) {
    table[h & (table.size() - 1)] = ((hash >> 32) << 32) | count;
    arena.push(m);
    ++count;
    if (count * 2 > table.size()) grow_table();
    return static_cast<std::uint32_t>(count - 1);
  };

  std::vector<std::uint8_t> current(bytes, 0);
  std::vector<std::uint8_t> next(bytes, 0);
  std::vector<std::uint32_t> candidates;
  std::vector<std::uint8_t> succ;  // this marking's successors, `bytes` each
  std::vector<std::uint64_t> succ_hash;
  std::vector<std::uint32_t> succ_label;
  for (std::uint32_t p = 0; p < n; ++p) {
    if (net.places[p].initial > Cells::kMax) return std::nullopt;
    Cells::set(current.data(), p, net.places[p].initial);
  }
  {
    const auto h0 = hash_of(current.data());
    std::uint64_t h = h0;
    (void)find(current.data(), h);
    insert(current.data(), h0, h);
  }
  g.parent.push_back(kNone);
  g.parent_transition.push_back(kNone);

  std::vector<bool> fired(net.transitions.size(), false);
  std::optional<std::uint32_t> first_deadlock;
  for (std::uint64_t s = 0; s < count; ++s) {
    g.offsets.push_back(g.targets.size());
    std::memcpy(current.data(), arena.at(s), bytes);
    std::uint64_t tokens = 0;
    candidates.assign(flat.always.begin(), flat.always.end());
    for (std::uint32_t p = 0; p < n; ++p) {
      const std::uint32_t v = Cells::get(current.data(), p);
      if (v == 0) continue;
      tokens += v;
      r.place_bounds[p] = std::max(r.place_bounds[p], v);
      // Only transitions whose first input place is marked can be enabled.
      candidates.insert(candidates.end(), flat.by_first_input[p].begin(),
                        flat.by_first_input[p].end());
    }
    r.max_tokens_per_marking = std::max(r.max_tokens_per_marking, tokens);
    // Transition order fixes the order of edges and of new states: keep it by index.
    std::sort(candidates.begin(), candidates.end());
    std::memcpy(next.data(), current.data(), bytes);
    succ.clear();
    succ_hash.clear();
    succ_label.clear();
    bool any = false;
    for (const std::uint32_t t : candidates) {
      bool en = true;
      for (auto i = flat.pre_begin[t]; i < flat.pre_begin[t + 1]; ++i) {
        if (Cells::get(current.data(), flat.pre[i].place) < flat.pre[i].weight) {
          en = false;
          break;
        }
      }
      if (!en) continue;
      any = true;
      fired[t] = true;
      // Fire into `next` (a copy of `current`), keep the successor, put the places back.
      for (auto i = flat.pre_begin[t]; i < flat.pre_begin[t + 1]; ++i) {
        const auto p = flat.pre[i].place;
        Cells::set(next.data(), p, Cells::get(next.data(), p) - flat.pre[i].weight);
      }
      for (auto i = flat.post_begin[t]; i < flat.post_begin[t + 1]; ++i) {
        const auto p = flat.post[i].place;
        const std::uint64_t v = std::uint64_t{Cells::get(next.data(), p)} + flat.post[i].weight;
        if (v > Cells::kMax) return std::nullopt;
        Cells::set(next.data(), p, v);
      }
      // Hash now and prefetch the slot: the probes of all successors then overlap.
      const std::uint64_t h = hash_of(next.data());
      __builtin_prefetch(&table[h & (table.size() - 1)]);
      succ.insert(succ.end(), next.begin(), next.end());
      succ_hash.push_back(h);
      succ_label.push_back(t);
      for (auto i = flat.pre_begin[t]; i < flat.pre_begin[t + 1]; ++i) {
        Cells::set(next.data(), flat.pre[i].place, Cells::get(current.data(), flat.pre[i].place));
      }
      for (auto i = flat.post_begin[t]; i < flat.post_begin[t + 1]; ++i) {
        Cells::set(next.data(), flat.post[i].place, Cells::get(current.data(), flat.post[i].place));
      }
    }
    for (std::size_t k = 0; k < succ_label.size(); ++k) {
      const std::uint8_t* m = succ.data() + k * bytes;
      const std::uint32_t t = succ_label[k];
      std::uint64_t h = succ_hash[k];
      std::uint32_t target = find(m, h);
      if (target == kNone) {
        if (count >= options.max_states) {
          r.complete = false;  // a new marking beyond the limit: not explored
          continue;
        }
        target = insert(m, succ_hash[k], h);
        g.parent.push_back(static_cast<std::uint32_t>(s));
        g.parent_transition.push_back(t);
      }
      g.targets.push_back(target);
      g.labels.push_back(t);
    }
    if (!any && !first_deadlock) first_deadlock = static_cast<std::uint32_t>(s);
  }
  g.offsets.push_back(g.targets.size());

  const std::uint32_t nt = static_cast<std::uint32_t>(net.transitions.size());
  r.states = count;
  r.edges = g.targets.size();
  r.max_tokens_in_place =
      r.place_bounds.empty() ? 0 : *std::max_element(r.place_bounds.begin(), r.place_bounds.end());
  r.one_safe = r.max_tokens_in_place <= 1;
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (!fired[t]) r.dead_transitions.push_back(t);
  }
  r.quasi_live = r.dead_transitions.empty();
  if (first_deadlock) {
    r.deadlock = true;
    for (std::uint32_t v = *first_deadlock; g.parent[v] != kNone; v = g.parent[v]) {
      r.deadlock_witness.push_back(g.parent_transition[v]);
    }
    std::reverse(r.deadlock_witness.begin(), r.deadlock_witness.end());
    const std::uint8_t* m = arena.at(*first_deadlock);
    r.deadlock_marking.resize(n);
    for (std::uint32_t p = 0; p < n; ++p) r.deadlock_marking[p] = Cells::get(m, p);
  }
  return r;
}

// Terminal strongly connected components (iterative Tarjan); `live` if each holds an edge of
// every transition.
void check_liveness(const Graph& g, std::uint64_t states, std::uint32_t transitions,
                    ReachabilityReport& r) {
  std::vector<std::uint32_t> index(states, kNone), low(states, 0), comp(states, kNone);
  std::vector<std::uint8_t> on_stack(states, 0);
  std::vector<std::uint32_t> stack;
  struct Frame {
    std::uint32_t v;
    std::uint64_t edge;
    std::uint64_t end;
  };
  std::vector<Frame> call;
  std::uint32_t next_index = 0;
  std::uint32_t comps = 0;
  std::uint64_t terminals = 0;
  bool live = true;
  std::vector<std::uint32_t> seen_mark(transitions, kNone);

  for (std::uint32_t root = 0; root < states; ++root) {
    if (index[root] != kNone) continue;
    call.push_back({root, g.offsets[root], g.offsets[root + 1]});
    index[root] = low[root] = next_index++;
    stack.push_back(root);
    on_stack[root] = 1;
    while (!call.empty()) {
      Frame& f = call.back();
      if (f.edge < f.end) {
        // The targets' indexes are random accesses into a large array: ask for them early.
        if (f.edge + 4 < f.end) __builtin_prefetch(&index[g.targets[f.edge + 4]]);
        const std::uint32_t w = g.targets[f.edge++];
        if (index[w] == kNone) {
          index[w] = low[w] = next_index++;
          stack.push_back(w);
          on_stack[w] = 1;
          call.push_back({w, g.offsets[w], g.offsets[w + 1]});
        } else if (on_stack[w]) {
          low[f.v] = std::min(low[f.v], index[w]);
        }
        continue;
      }
      const std::uint32_t v = f.v;
      call.pop_back();
      if (!call.empty()) low[call.back().v] = std::min(low[call.back().v], low[v]);
      if (low[v] != index[v]) continue;
      // v is the root of a component: pop it, then see whether any edge leaves it.
      const std::uint32_t c = comps++;
      std::vector<std::uint32_t> members;
      std::uint32_t w;
      do {
        w = stack.back();
        stack.pop_back();
        on_stack[w] = 0;
        comp[w] = c;
        members.push_back(w);
      } while (w != v);
      bool terminal = true;
      std::uint32_t labels_seen = 0;
      for (const auto m : members) {
        for (auto e = g.offsets[m]; e < g.offsets[m + 1]; ++e) {
          if (comp[g.targets[e]] != c) {
            terminal = false;
            break;
          }
          if (seen_mark[g.labels[e]] != c) {
            seen_mark[g.labels[e]] = c;
            ++labels_seen;
          }
        }
        if (!terminal) break;
      }
      if (terminal) {
        ++terminals;
        if (labels_seen != transitions) live = false;
      }
    }
  }
  r.live = live && transitions > 0;
  r.terminal_sccs = terminals;
}

}  // namespace

ReachabilityReport analyse_reachability(const PtNet& net, const ReachabilityOptions& user_options) {
  ReachabilityOptions options = user_options;
  options.max_states = std::min<std::uint64_t>(options.max_states, kNone - 1);  // 32-bit indexes
  Graph g;
  std::optional<ReachabilityReport> r;
  r = explore<BitCells>(net, options, g);
  if (!r) r = explore<WordCells<std::uint8_t>>(net, options, g);
  if (!r) r = explore<WordCells<std::uint16_t>>(net, options, g);
  if (!r) r = explore<WordCells<std::uint32_t>>(net, options, g);
  if (!r) {
    // Beyond 2^32 tokens in a place: report what a 32-bit exploration cannot say.
    ReachabilityReport out;
    out.complete = false;
    return out;
  }
  if (r->complete) {
    if (r->deadlock || !r->dead_transitions.empty()) {
      r->live = false;  // decided without the SCC pass
    } else {
      check_liveness(g, r->states, static_cast<std::uint32_t>(net.transitions.size()), *r);
    }
  }
  return std::move(*r);
}

}  // namespace mrs::deduction
