// Markings and firing, as the explorer's inner loop sees them: the net's arcs as flat arrays,
// markings packed into bit or word cells, which transitions a marking enables, and the marking
// hash that firing updates in constant time. Internal to mrs_deduction.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "mrs/deduction/pt_net.hpp"

namespace mrs::deduction::reach {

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
inline std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  return h ^ (h >> 33);
}

// How a marking is packed: one bit per place (one-safe nets: most MCC models), or 4-, 8-, 16- or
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
// Four bits per place: nets whose places hold at most 15 tokens (Kanban, FMS) take half the
// bytes of 8-bit cells.
struct NibbleCells {
  static constexpr std::uint64_t kMax = 15;
  static std::size_t bytes(std::size_t n) { return (n + 1) / 2; }
  static std::uint32_t get(const std::uint8_t* m, std::uint32_t p) {
    return (m[p >> 1] >> ((p & 1) * 4)) & 15U;
  }
  static void set(std::uint8_t* m, std::uint32_t p, std::uint64_t v) {
    const unsigned shift = (p & 1) * 4;
    m[p >> 1] = static_cast<std::uint8_t>((m[p >> 1] & ~(15U << shift)) | (v << shift));
  }
  /// Calls f(place, tokens) for each marked place, in place order: sixteen places a word, the
  /// empty ones skipped by the word's bits.
  template <typename F>
  static void for_each_marked(const std::uint8_t* m, std::size_t n, F&& f) {
    constexpr std::uint64_t kLowBits = 0x1111111111111111ULL;
    const std::size_t nbytes = bytes(n);
    for (std::size_t b = 0; b < nbytes; b += 8) {
      std::uint64_t w = 0;
      std::memcpy(&w, m + b, std::min<std::size_t>(8, nbytes - b));
      // One bit per non-empty cell, at the cell's lowest bit.
      std::uint64_t marked = (w | (w >> 1) | (w >> 2) | (w >> 3)) & kLowBits;
      while (marked != 0) {
        const auto bit = static_cast<unsigned>(std::countr_zero(marked));
        f(static_cast<std::uint32_t>(b * 2 + bit / 4),
          static_cast<std::uint32_t>((w >> bit) & 15U));
        marked &= marked - 1;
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

}  // namespace mrs::deduction::reach
