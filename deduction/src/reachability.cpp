#include "mrs/deduction/reachability.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <optional>
#include <thread>
#include <utility>

namespace mrs::deduction {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Zero-filled memory from the kernel, backed by huge pages where the kernel allows. The
// exploration's tables run to hundreds of megabytes: with 4 KiB pages a tenth of its time went
// to page faults, and most random probes missed the TLB as well as the cache.
class ZeroedBlock {
 public:
  ZeroedBlock() = default;
  explicit ZeroedBlock(std::size_t bytes) {
    if (bytes == 0) return;
    constexpr std::size_t kHuge = std::size_t{2} << 20;
    const bool huge = bytes >= kHuge;
    // A huge page must start on a 2 MiB boundary: map a little more, then trim to the boundary.
    const std::size_t mapped = huge ? bytes + kHuge : bytes;
    void* p = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    auto* base = static_cast<std::uint8_t*>(p);
    if (huge) {
      const auto addr = reinterpret_cast<std::uintptr_t>(base);
      const std::size_t head = ((addr + kHuge - 1) & ~(kHuge - 1)) - addr;
      if (head > 0) munmap(base, head);
      const std::size_t tail = mapped - head - bytes;
      if (tail > 0) munmap(base + head + bytes, tail);
      base += head;
      madvise(base, bytes, MADV_HUGEPAGE);  // advice only: small pages work as well
    }
    data_ = base;
    bytes_ = bytes;
  }
  ZeroedBlock(ZeroedBlock&& o) noexcept
      : data_(std::exchange(o.data_, nullptr)), bytes_(std::exchange(o.bytes_, 0)) {}
  ZeroedBlock& operator=(ZeroedBlock&& o) noexcept {
    std::swap(data_, o.data_);
    std::swap(bytes_, o.bytes_);
    return *this;
  }
  ZeroedBlock(const ZeroedBlock&) = delete;
  ZeroedBlock& operator=(const ZeroedBlock&) = delete;
  ~ZeroedBlock() {
    if (data_ != nullptr) munmap(data_, bytes_);
  }
  [[nodiscard]] std::uint8_t* data() const noexcept { return data_; }

 private:
  std::uint8_t* data_ = nullptr;
  std::size_t bytes_ = 0;
};

// Where one exploration's storage comes from. Memory the kernel hands out for the first time
// costs a page fault and a page clear (on this kind of virtual machine about a millisecond per
// megabyte, a fifth of an exploration), so blocks a container is done with, such as the state
// table's before it doubled, are handed back and reused for storage that need not start zeroed.
class Memory {
 public:
  /// `bytes` of storage, not zeroed, valid until the Memory goes.
  std::uint8_t* take(std::size_t bytes) {
    bytes = (bytes + 63) & ~std::size_t{63};
    for (auto& [at, left] : spare_) {  // first fit; a few blocks at most
      if (left < bytes) continue;
      std::uint8_t* p = at;
      at += bytes;
      left -= bytes;
      return p;
    }
    blocks_.emplace_back(bytes);
    return blocks_.back().data();
  }
  /// Takes `block` back for reuse by `take`.
  void recycle(ZeroedBlock block, std::size_t bytes) {
    if (block.data() == nullptr) return;
    spare_.emplace_back(block.data(), bytes);
    blocks_.push_back(std::move(block));
  }

 private:
  std::vector<ZeroedBlock> blocks_;
  std::vector<std::pair<std::uint8_t*, std::size_t>> spare_;  // unused parts of recycled blocks
};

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

// Mixes the bits of a 64-bit value into its low bits (the finalizer of MurmurHash3).
std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  return h ^ (h >> 33);
}

// Append-only storage in fixed chunks: growing never copies what is stored.
template <typename T>
class Chunked {
 public:
  explicit Chunked(Memory& memory) : memory_(&memory) {}
  void push_back(T v) {
    if ((size_ & kMask) == 0 && (size_ >> kBits) == chunks_.size()) {
      chunks_.push_back(reinterpret_cast<T*>(memory_->take(sizeof(T) << kBits)));
    }
    chunk(size_ >> kBits)[size_ & kMask] = v;
    ++size_;
  }
  T operator[](std::uint64_t i) const { return chunk(i >> kBits)[i & kMask]; }
  [[nodiscard]] std::uint64_t size() const noexcept { return size_; }

 private:
  static constexpr unsigned kBits = 20;
  static constexpr std::uint64_t kMask = (std::uint64_t{1} << kBits) - 1;
  T* chunk(std::uint64_t c) const { return chunks_[c]; }
  Memory* memory_;
  std::vector<T*> chunks_;
  std::uint64_t size_ = 0;
};

// Copies `n` bytes; for short markings, faster than a call to memcpy with a run-time length.
void copy_bytes(std::uint8_t* to, const std::uint8_t* from, std::size_t n) {
  for (; n >= 8; n -= 8, to += 8, from += 8) std::memcpy(to, from, 8);
  for (; n > 0; --n) *to++ = *from++;
}

// Markings of `bytes` bytes each, in chunks of about 4 MiB, numbered in insertion order (the
// breadth-first order, read back sequentially).
class MarkingStore {
 public:
  MarkingStore(std::size_t bytes, Memory& memory)
      : memory_(&memory),
        bytes_(std::max<std::size_t>(bytes, 1)),
        bits_(static_cast<unsigned>(
            22 - std::min<int>(22, std::bit_width(std::max<std::size_t>(bytes_, 1) - 1)))),
        mask_((std::uint64_t{1} << bits_) - 1) {}
  void push(const std::uint8_t* m) {
    if ((count_ & mask_) == 0) chunks_.push_back(memory_->take((mask_ + 1) * bytes_));
    copy_bytes(at(count_), m, bytes_);
    ++count_;
  }
  [[nodiscard]] std::uint8_t* at(std::uint64_t s) const {
    return chunks_[s >> bits_] + (s & mask_) * bytes_;
  }

 private:
  Memory* memory_;
  std::size_t bytes_;
  unsigned bits_;
  std::uint64_t mask_;
  std::uint64_t count_ = 0;
  std::vector<std::uint8_t*> chunks_;
};

// Whether the `n` bytes at `a` and `b` are equal; markings are short, and a call to memcmp
// with a length known only at run time cost more than the comparison.
bool same_bytes(const std::uint8_t* a, const std::uint8_t* b, std::size_t n) {
  std::uint64_t diff = 0;
  for (; n >= 8; n -= 8, a += 8, b += 8) {
    std::uint64_t x, y;
    std::memcpy(&x, a, 8);
    std::memcpy(&y, b, 8);
    diff |= x ^ y;
  }
  for (; n > 0; --n) diff |= static_cast<std::uint64_t>(*a++ ^ *b++);
  return diff == 0;
}

// The set of markings seen: open addressing with linear probing. Each slot holds the state's
// index plus one (zero: empty), 32 bits of the marking's hash, and for markings of up to
// kInlineBytes the marking itself, so a probe settles in the slot's cache line; larger markings
// are compared in the store (a table of inline 100-byte markings cost more in fresh pages than
// the extra look into the store costs).
class StateTable {
 public:
  static constexpr std::size_t kInlineBytes = 24;

  StateTable(std::size_t key_bytes, const MarkingStore& store, Memory& memory)
      : StateTable(key_bytes, store, memory, 4096) {}
  /// Hands the table's memory over for reuse; the table is empty afterwards.
  void release() {
    memory_->recycle(std::move(block_), capacity_ * slot_);
    block_ = ZeroedBlock{};
  }

  void prefetch(std::uint64_t hash) const {
    const std::uint8_t* s = slot(hash);
    __builtin_prefetch(s);
    __builtin_prefetch(s + slot_ - 1);
  }
  /// The index of `m`, or kNone; `pos` is then where it would go.
  std::uint32_t find(const std::uint8_t* m, std::uint64_t hash, std::uint64_t& pos) const {
    const auto tag = static_cast<std::uint32_t>(hash);
    for (pos = hash;; ++pos) {
      const std::uint8_t* s = slot(pos);
      std::uint32_t stored, t;
      std::memcpy(&stored, s, 4);
      if (stored == 0) return kNone;
      std::memcpy(&t, s + 4, 4);
      if (t != tag) continue;
      if (same_bytes(inline_ ? s + 8 : store_->at(stored - 1), m, key_)) return stored - 1;
    }
  }
  /// Records state `index` (marking `m`, hash `hash`, already in the store) at `pos`, found
  /// empty by `find`.
  void insert(const std::uint8_t* m, std::uint64_t hash, std::uint32_t index, std::uint64_t pos) {
    std::uint8_t* s = slot(pos);
    const std::uint32_t stored = index + 1;
    const auto tag = static_cast<std::uint32_t>(hash);
    std::memcpy(s, &stored, 4);
    std::memcpy(s + 4, &tag, 4);
    if (inline_) copy_bytes(s + 8, m, key_);
    if (++size_ * 10 > capacity_ * 7) grow();
  }

 private:
  StateTable(std::size_t key_bytes, const MarkingStore& store, Memory& memory,
             std::uint64_t capacity)
      : store_(&store),
        memory_(&memory),
        key_(key_bytes),
        inline_(key_bytes <= kInlineBytes),
        slot_(8 + (inline_ ? key_bytes : 0)),
        capacity_(capacity),
        block_(capacity_ * slot_) {}

  std::uint8_t* slot(std::uint64_t pos) const {
    return block_.data() + (pos & (capacity_ - 1)) * slot_;
  }
  // The stored 32 bits of the hash place each slot in the doubled table: enough for the 2^32
  // slots that analyse_reachability's state limit allows.
  void grow() {
    StateTable bigger(key_, *store_, *memory_, capacity_ * 2);
    for (std::uint64_t i = 0; i < capacity_; ++i) {
      const std::uint8_t* s = block_.data() + i * slot_;
      std::uint32_t stored, tag;
      std::memcpy(&stored, s, 4);
      if (stored == 0) continue;
      std::memcpy(&tag, s + 4, 4);
      for (std::uint64_t pos = tag;; ++pos) {
        std::uint8_t* t = bigger.slot(pos);
        std::uint32_t taken;
        std::memcpy(&taken, t, 4);
        if (taken == 0) {
          std::memcpy(t, s, slot_);
          break;
        }
      }
    }
    release();
    capacity_ = bigger.capacity_;
    block_ = std::move(bigger.block_);
  }

  const MarkingStore* store_;
  Memory* memory_;
  std::size_t key_;
  bool inline_;
  std::size_t slot_;
  std::uint64_t capacity_;
  std::uint64_t size_ = 0;
  ZeroedBlock block_;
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
  /// Calls f(place, tokens) for each marked place, in place order.
  template <typename F>
  static void for_each_marked(const std::uint8_t* m, std::size_t n, F&& f) {
    const std::size_t nbytes = bytes(n);
    for (std::size_t b = 0; b < nbytes; b += 8) {
      std::uint64_t w = 0;
      std::memcpy(&w, m + b, std::min<std::size_t>(8, nbytes - b));
      while (w != 0) {
        f(static_cast<std::uint32_t>(b * 8 + static_cast<std::size_t>(std::countr_zero(w))), 1U);
        w &= w - 1;
      }
    }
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
  template <typename F>
  static void for_each_marked(const std::uint8_t* m, std::size_t n, F&& f) {
    for (std::uint32_t p = 0; p < n; ++p) {
      const std::uint32_t v = get(m, p);
      if (v != 0) f(p, v);
    }
  }
};

// Which transitions a marking enables, in index order (the order of edges and of new states).
// Candidates are those whose first input place is marked, collected as bits of a transition
// set so that index order costs no sort.
template <typename Cells>
class Enabling {
 public:
  Enabling(const FlatNet& flat, std::size_t places, std::size_t transitions)
      : flat_(flat),
        places_(places),
        words_((transitions + 63) / 64),
        always_(words_, 0),
        by_place_(places * words_, 0),
        candidates_(words_, 0) {
    for (const auto t : flat.always) always_[t / 64] |= std::uint64_t{1} << (t % 64);
    for (std::size_t p = 0; p < places; ++p) {
      for (const auto t : flat.by_first_input[p]) {
        by_place_[p * words_ + t / 64] |= std::uint64_t{1} << (t % 64);
      }
    }
  }

  /// The enabled transitions of `m`; `on_marked(place, tokens)` sees every marked place.
  template <typename F>
  const std::vector<std::uint32_t>& of(const std::uint8_t* m, F&& on_marked) {
    std::copy(always_.begin(), always_.end(), candidates_.begin());
    Cells::for_each_marked(m, places_, [&](std::uint32_t p, std::uint32_t v) {
      on_marked(p, v);
      const std::uint64_t* bits = by_place_.data() + std::size_t{p} * words_;
      for (std::size_t w = 0; w < words_; ++w) candidates_[w] |= bits[w];
    });
    enabled_.clear();
    for (std::size_t w = 0; w < words_; ++w) {
      for (std::uint64_t bits = candidates_[w]; bits != 0; bits &= bits - 1) {
        const auto t =
            static_cast<std::uint32_t>(w * 64 + static_cast<std::size_t>(std::countr_zero(bits)));
        bool en = true;
        for (auto i = flat_.pre_begin[t]; i < flat_.pre_begin[t + 1]; ++i) {
          if (Cells::get(m, flat_.pre[i].place) < flat_.pre[i].weight) {
            en = false;
            break;
          }
        }
        if (en) enabled_.push_back(t);
      }
    }
    return enabled_;
  }
  const std::vector<std::uint32_t>& of(const std::uint8_t* m) {
    return of(m, [](std::uint32_t, std::uint32_t) {});
  }

 private:
  const FlatNet& flat_;
  std::size_t places_;
  std::size_t words_;
  std::vector<std::uint64_t> always_;
  std::vector<std::uint64_t> by_place_;  // per place: the transitions it is first input of
  std::vector<std::uint64_t> candidates_;
  std::vector<std::uint32_t> enabled_;
};

// Hashes of markings that firing updates in constant time: the raw hash is the sum over
// places of a random constant times the place's tokens, so firing `t` adds the constant
// `delta(t)`; `mix` spreads it for the table. Constants come from a fixed seed.
template <typename Cells>
class MarkingHash {
 public:
  MarkingHash(const FlatNet& flat, std::size_t places, std::size_t transitions)
      : places_(places), weight_(places), delta_(transitions, 0) {
    std::uint64_t seed = 0x6d72732d7265616cULL;
    for (auto& w : weight_) {
      seed += 0x9e3779b97f4a7c15ULL;  // splitmix64
      w = mix(seed) | 1U;
    }
    for (std::size_t t = 0; t < transitions; ++t) {
      for (auto i = flat.pre_begin[t]; i < flat.pre_begin[t + 1]; ++i) {
        delta_[t] -= weight_[flat.pre[i].place] * flat.pre[i].weight;
      }
      for (auto i = flat.post_begin[t]; i < flat.post_begin[t + 1]; ++i) {
        delta_[t] += weight_[flat.post[i].place] * flat.post[i].weight;
      }
    }
  }
  [[nodiscard]] std::uint64_t raw(const std::uint8_t* m) const {
    std::uint64_t h = 0;
    Cells::for_each_marked(m, places_,
                           [&](std::uint32_t p, std::uint32_t v) { h += weight_[p] * v; });
    return h;
  }
  [[nodiscard]] std::uint64_t delta(std::uint32_t t) const { return delta_[t]; }
  [[nodiscard]] std::uint64_t operator()(const std::uint8_t* m) const { return mix(raw(m)); }

 private:
  std::size_t places_;
  std::vector<std::uint64_t> weight_;
  std::vector<std::uint64_t> delta_;
};

struct Graph {
  explicit Graph(Memory& memory)
      : offsets(memory), targets(memory), parent(memory), parent_transition(memory) {}
  Chunked<std::uint64_t> offsets;  // per state, into targets
  Chunked<std::uint32_t> targets;
  Chunked<std::uint32_t> parent;  // BFS tree, for witnesses
  Chunked<std::uint32_t> parent_transition;
};

// Terminal strongly connected components, by an iterative Tarjan search over the stored edges
// that notes, as it goes, which states have an edge into a finished component (so a component
// is known terminal when it is popped, without a second pass over its edges). A terminal
// component's labels are the transitions its markings enable: `enabled(state)` recomputes them,
// stopping as soon as all transitions are seen (in a live net, after a few members).
template <typename EnabledAt>
void check_liveness(const Graph& g, std::uint64_t states, std::uint32_t transitions,
                    EnabledAt&& enabled, ReachabilityReport& r) {
  constexpr std::uint8_t kDone = 1;           // in a finished component
  constexpr std::uint8_t kExit = 2;           // has an edge into another component
  std::vector<std::uint32_t> low(states, 0);  // 0: not yet visited; else the Tarjan low-link
  std::vector<std::uint8_t> flags(states, 0);
  std::vector<std::uint32_t> stack;  // visited states whose component is not finished
  std::vector<std::uint32_t> members;
  struct Frame {
    std::uint32_t v;
    std::uint32_t index;
    std::uint64_t edge;
    std::uint64_t end;
  };
  std::vector<Frame> call;
  std::uint32_t next_index = 1;
  std::uint32_t comps = 0;
  std::uint64_t terminals = 0;
  bool live = true;
  std::vector<std::uint32_t> seen_mark(transitions, kNone);

  const auto enter = [&](std::uint32_t v) {
    low[v] = next_index;
    call.push_back({v, next_index, g.offsets[v], g.offsets[v + 1]});
    ++next_index;
    stack.push_back(v);
  };
  for (std::uint32_t root = 0; root < states; ++root) {
    if (low[root] != 0) continue;
    enter(root);
    while (!call.empty()) {
      Frame& f = call.back();
      if (f.edge < f.end) {
        // The targets' entries are random accesses into large arrays: ask for them early.
        if (f.edge + 4 < f.end) __builtin_prefetch(&low[g.targets[f.edge + 4]]);
        const std::uint32_t w = g.targets[f.edge];
        if (low[w] == 0) {
          enter(w);  // the edge is looked at again when w is finished
          continue;
        }
        ++f.edge;
        if ((flags[w] & kDone) != 0) {
          flags[f.v] |= kExit;
        } else if (low[w] < low[f.v]) {
          low[f.v] = low[w];
        }
        continue;
      }
      const std::uint32_t v = f.v;
      const bool is_root = low[v] == f.index;
      call.pop_back();
      if (!is_root) continue;
      // v roots a component: the states above it on the stack.
      members.clear();
      bool exits = false;
      std::uint32_t w;
      do {
        w = stack.back();
        stack.pop_back();
        exits = exits || (flags[w] & kExit) != 0;
        flags[w] |= kDone;
        members.push_back(w);
      } while (w != v);
      const std::uint32_t c = comps++;
      if (!exits) {
        ++terminals;
        std::uint32_t labels_seen = 0;
        for (const auto m : members) {
          for (const auto t : enabled(m)) {
            if (seen_mark[t] != c) {
              seen_mark[t] = c;
              ++labels_seen;
            }
          }
          if (labels_seen == transitions) break;
        }
        if (labels_seen != transitions) live = false;
      }
    }
  }
  r.live = live && transitions > 0;
  r.terminal_sccs = terminals;
}

// Whether every state reaches the initial one (state 0), which, as state 0 reaches every state,
// makes the graph one strongly connected component. Sweeps over the stored edges mark the
// states with an edge to a marked one, in descending then ascending state order by turns, so
// that a path back to state 0 is followed within one sweep as long as it runs the sweep's way
// through the breadth-first numbering (the models of the contest need two to eight sweeps).
// Reads are sequential and the marks fit in cache. Exact when it answers: all marked, or a sweep
// marking nothing (no unmarked state has an edge to a marked one). After `max_sweeps`, nullopt.
std::optional<bool> reaches_initial_everywhere(const Graph& g, std::uint64_t states,
                                               int max_sweeps) {
  std::vector<bool> reaches(states, false);
  reaches[0] = true;
  std::uint64_t marked = 1;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    std::uint64_t added = 0;
    const auto visit = [&](std::uint64_t v) {
      if (reaches[v]) return;
      for (auto e = g.offsets[v]; e < g.offsets[v + 1]; ++e) {
        if (reaches[g.targets[e]]) {
          reaches[v] = true;
          ++added;
          return;
        }
      }
    };
    if (sweep % 2 == 0) {
      for (std::uint64_t v = states; v-- > 1;) visit(v);
    } else {
      for (std::uint64_t v = 1; v < states; ++v) visit(v);
    }
    marked += added;
    if (marked == states) return true;
    if (added == 0) return false;
  }
  return std::nullopt;
}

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
// witnesses chosen exactly as a single thread does. Returns nullopt if some place exceeds its
// range.
template <typename Cells>
std::optional<ReachabilityReport> explore(const PtNet& net, const FlatNet& flat,
                                          const ReachabilityOptions& options) {
  const std::size_t n = net.places.size();
  const std::size_t nt_size = net.transitions.size();
  const std::size_t bytes = Cells::bytes(n);
  const unsigned threads = std::max(1U, options.threads);
  Memory memory;
  MarkingStore arena(bytes, memory);
  const MarkingHash<Cells> hasher(flat, n, nt_size);
  StateTable table(bytes, arena, memory);
  Graph g(memory);
  std::vector<Expander<Cells>> workers;
  workers.reserve(threads);
  for (unsigned i = 0; i < threads; ++i) workers.emplace_back(flat, n, nt_size, bytes);
  ReachabilityReport r;

  std::uint64_t count = 0;
  const auto add = [&](const std::uint8_t* m, std::uint64_t hash, std::uint64_t pos) {
    arena.push(m);
    table.insert(m, hash, static_cast<std::uint32_t>(count), pos);
    return static_cast<std::uint32_t>(count++);
  };
  {
    std::vector<std::uint8_t> initial(bytes, 0);
    for (std::uint32_t p = 0; p < n; ++p) {
      if (net.places[p].initial > Cells::kMax) return std::nullopt;
      Cells::set(initial.data(), p, net.places[p].initial);
    }
    std::uint64_t pos = 0;
    const std::uint64_t h = hasher(initial.data());
    (void)table.find(initial.data(), h, pos);
    add(initial.data(), h, pos);
    g.parent.push_back(kNone);
    g.parent_transition.push_back(kNone);
  }

  std::vector<std::uint32_t> resolved;
  for (std::uint64_t level = 0; level < count;) {
    const std::uint64_t level_end = count;
    const std::uint64_t size = level_end - level;
    const unsigned slices =
        size >= std::max<std::uint64_t>(options.min_parallel_level, threads) ? threads : 1;
    std::vector<char> ok(slices, 1);
    {
      const auto slice = [&](unsigned i) {
        ok[i] = workers[i].expand(level + size * i / slices, level + size * (i + 1) / slices, arena,
                                  table, hasher);
      };
      std::vector<std::jthread> helpers;
      for (unsigned i = 1; i < slices; ++i) helpers.emplace_back(slice, i);
      slice(0);
    }  // joined
    if (std::find(ok.begin(), ok.end(), 0) != ok.end()) return std::nullopt;
    // The merge, in state order: new markings become states, edges are stored.
    for (unsigned i = 0; i < slices; ++i) {
      auto& w = workers[i];
      resolved.resize(w.candidate_hash.size());
      for (std::size_t k = 0; k < w.candidate_hash.size(); ++k) {
        if (k + 8 < w.candidate_hash.size()) table.prefetch(w.candidate_hash[k + 8]);
        const std::uint8_t* m = w.candidates.data() + k * bytes;
        std::uint64_t pos = 0;
        std::uint32_t target = table.find(m, w.candidate_hash[k], pos);
        if (target == kNone) {
          if (count >= options.max_states) {
            r.complete = false;  // a new marking beyond the limit: not explored
          } else {
            target = add(m, w.candidate_hash[k], pos);
            g.parent.push_back(w.candidate_source[k]);
            g.parent_transition.push_back(w.candidate_label[k]);
          }
        }
        resolved[k] = target;
      }
      std::size_t e = 0;
      for (const auto edges : w.edges_of) {
        g.offsets.push_back(g.targets.size());
        for (const auto end = e + edges; e < end; ++e) {
          std::uint32_t target = w.targets[e];
          if ((target & Expander<Cells>::kCandidate) != 0) {
            target = resolved[target & ~Expander<Cells>::kCandidate];
            if (target == kNone) continue;
          }
          g.targets.push_back(target);
        }
      }
    }
    level = level_end;
  }
  g.offsets.push_back(g.targets.size());
  table.release();

  const auto nt = static_cast<std::uint32_t>(nt_size);
  r.states = count;
  r.edges = g.targets.size();
  r.place_bounds.assign(n, 0);
  std::vector<std::uint8_t> fired(nt, 0);
  std::optional<std::uint32_t> first_deadlock;
  for (const auto& w : workers) {
    for (std::size_t p = 0; p < n; ++p) {
      r.place_bounds[p] = std::max(r.place_bounds[p], w.place_bounds[p]);
    }
    r.max_tokens_per_marking = std::max(r.max_tokens_per_marking, w.max_tokens);
    for (std::size_t t = 0; t < nt; ++t) fired[t] |= w.fired[t];
    if (w.first_deadlock && (!first_deadlock || *w.first_deadlock < *first_deadlock)) {
      first_deadlock = w.first_deadlock;
    }
  }
  r.max_tokens_in_place =
      r.place_bounds.empty() ? 0 : *std::max_element(r.place_bounds.begin(), r.place_bounds.end());
  r.one_safe = r.max_tokens_in_place <= 1;
  for (std::uint32_t t = 0; t < nt; ++t) {
    if (fired[t] == 0) r.dead_transitions.push_back(t);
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
  if (r.complete) {
    if (r.deadlock || !r.dead_transitions.empty()) {
      r.live = false;  // decided without the SCC pass
    } else if (reaches_initial_everywhere(g, count, 64).value_or(false)) {
      // One strongly connected graph: its only (terminal) component holds every edge, and every
      // transition fired.
      r.live = nt > 0;
      r.terminal_sccs = 1;
    } else {
      auto& enabling = workers.front().enabling;
      check_liveness(
          g, count, nt, [&](std::uint32_t v) -> const auto& { return enabling.of(arena.at(v)); },
          r);
    }
  }
  return r;
}

}  // namespace

ReachabilityReport analyse_reachability(const PtNet& net, const ReachabilityOptions& user_options) {
  ReachabilityOptions options = user_options;
  // State indexes are 32 bits, and the state table (kept under 70% full) is placed by 32 bits
  // of each marking's hash.
  options.max_states = std::min<std::uint64_t>(options.max_states, std::uint64_t{1} << 31);
  const FlatNet flat(net);
  std::optional<ReachabilityReport> r;
  r = explore<BitCells>(net, flat, options);
  if (!r) r = explore<WordCells<std::uint8_t>>(net, flat, options);
  if (!r) r = explore<WordCells<std::uint16_t>>(net, flat, options);
  if (!r) r = explore<WordCells<std::uint32_t>>(net, flat, options);
  if (!r) {
    // Beyond 2^32 tokens in a place: report what a 32-bit exploration cannot say.
    ReachabilityReport out;
    out.complete = false;
    return out;
  }
  return std::move(*r);
}

}  // namespace mrs::deduction
