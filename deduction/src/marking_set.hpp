// The full exploration's set of markings: each marking stored once, in the hash table slot that
// also numbers it. Internal to mrs_deduction (the reachability explorer).
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <utility>

#include "state_store.hpp"

namespace mrs::deduction::reach {

// The markings seen, numbered: open addressing with linear probing, each slot the state's index
// plus one (zero: empty) followed by the marking itself, so a probe settles in the slot's cache
// line and no other copy of the marking is kept (the explorer keeps only the breadth-first
// level it expands). It is split into 8 segments by the hash's top bits, each growing on its
// own, so that a growth holds the old and the new copy of one segment, not of the whole table,
// and the peak memory stays near the table's size. A segment doubles at 80% load, so its load
// is 40-80% (Dekker-PT-015 ends at 53%, 7.0 MiB). Growing by half would keep it within 53-80%
// (Dekker-PT-015: 79%, 4.7 MiB) but rehashes each marking twice on average instead of once:
// Kanban-PT-00005 took 2.09 s instead of 1.82 s on one thread. A slot's place is the hash's
// low 32 bits scaled to the segment's size.
// Growing places the slots by their markings' hashes, recomputed by `hash` (a slot keeps no
// hash bits: they would cost more memory per state than recomputing costs time).
//
// Threads may call find and prefetch together while no thread inserts.
template <typename Hash>
class MarkingSet {
 public:
  MarkingSet(std::size_t key_bytes, const Hash& hash)
      : key_(key_bytes), slot_(4 + key_bytes), hash_(&hash) {
    for (auto& s : segments_) s = Segment(kInitialCapacity, slot_);
  }

  void prefetch(std::uint64_t hash) const {
    const Segment& seg = segment(hash);
    const std::uint8_t* s = slot(seg, home(seg, hash));
    __builtin_prefetch(s);
    __builtin_prefetch(s + slot_ - 1);
  }
  /// The index of `m`, or kNone; `pos` is then where it would go.
  std::uint32_t find(const std::uint8_t* m, std::uint64_t hash, std::uint64_t& pos) const {
    const Segment& seg = segment(hash);
    for (pos = home(seg, hash);; pos = pos + 1 == seg.capacity ? 0 : pos + 1) {
      const std::uint8_t* s = slot(seg, pos);
      std::uint32_t stored;
      std::memcpy(&stored, s, 4);
      if (stored == 0) return kNone;
      if (same_bytes(s + 4, m, key_)) return stored - 1;
    }
  }
  [[nodiscard]] std::uint32_t find(const std::uint8_t* m, std::uint64_t hash) const {
    std::uint64_t pos = 0;
    return find(m, hash, pos);
  }
  /// Records marking `m` (hash `hash`) as state `index` at `pos`, found empty by `find`.
  void insert(const std::uint8_t* m, std::uint64_t hash, std::uint32_t index, std::uint64_t pos) {
    Segment& seg = segment(hash);
    std::uint8_t* s = slot(seg, pos);
    const std::uint32_t stored = index + 1;
    std::memcpy(s, &stored, 4);
    copy_bytes(s + 4, m, key_);
    if (++seg.size * 10 > seg.capacity * 8) grow(seg);
  }
  /// Calls f(index, marking) for every marking, in no particular order.
  template <typename F>
  void for_each(F&& f) const {
    for (const auto& seg : segments_) {
      for (std::uint64_t i = 0; i < seg.capacity; ++i) {
        const std::uint8_t* s = seg.block.data() + i * slot_;
        std::uint32_t stored;
        std::memcpy(&stored, s, 4);
        if (stored != 0) f(stored - 1, s + 4);
      }
    }
  }

 private:
  static constexpr unsigned kSegmentBits = 3;
  static constexpr std::uint64_t kInitialCapacity = 512;  // slots per segment

  struct Segment {
    Segment() = default;
    Segment(std::uint64_t slots, std::size_t slot_bytes)
        : block(slots * slot_bytes), capacity(slots) {}
    ZeroedBlock block;
    std::uint64_t capacity = 0;
    std::uint64_t size = 0;
  };

  [[nodiscard]] const Segment& segment(std::uint64_t hash) const {
    return segments_[hash >> (64 - kSegmentBits)];
  }
  Segment& segment(std::uint64_t hash) { return segments_[hash >> (64 - kSegmentBits)]; }
  // Where the probe for `hash` starts in `seg`.
  static std::uint64_t home(const Segment& seg, std::uint64_t hash) {
    return ((hash & 0xffffffffU) * seg.capacity) >> 32;
  }
  std::uint8_t* slot(const Segment& seg, std::uint64_t pos) const {
    return seg.block.data() + pos * slot_;
  }
  void grow(Segment& seg) {
    Segment bigger(seg.capacity * 2, slot_);
    bigger.size = seg.size;
    for (std::uint64_t i = 0; i < seg.capacity; ++i) {
      const std::uint8_t* s = seg.block.data() + i * slot_;
      std::uint32_t stored;
      std::memcpy(&stored, s, 4);
      if (stored == 0) continue;
      const std::uint64_t hash = (*hash_)(s + 4);
      for (std::uint64_t pos = home(bigger, hash);;
           pos = pos + 1 == bigger.capacity ? 0 : pos + 1) {
        std::uint8_t* t = slot(bigger, pos);
        std::uint32_t taken;
        std::memcpy(&taken, t, 4);
        if (taken == 0) {
          std::memcpy(t, s, slot_);
          break;
        }
      }
    }
    seg = std::move(bigger);  // the old block goes back to the kernel
  }

  std::size_t key_;
  std::size_t slot_;
  const Hash* hash_;
  std::array<Segment, std::size_t{1} << kSegmentBits> segments_;
};

}  // namespace mrs::deduction::reach
