// The exploration's storage: memory taken from the kernel in large blocks and reused, append-only
// chunked arrays, the store of markings by state number, and the hash table of markings seen.
// Internal to mrs_deduction (the reachability explorer).
#pragma once

#include <sys/mman.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <utility>
#include <vector>

namespace mrs::deduction::reach {

/// No state (an empty slot, the initial state's parent).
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
  void set(std::uint64_t i, T v) { chunk(i >> kBits)[i & kMask] = v; }
  [[nodiscard]] std::uint64_t size() const noexcept { return size_; }

 private:
  // Chunks of 64 Ki entries: small enough that a small exploration does not touch megabytes.
  static constexpr unsigned kBits = 16;
  static constexpr std::uint64_t kMask = (std::uint64_t{1} << kBits) - 1;
  T* chunk(std::uint64_t c) const { return chunks_[c]; }
  Memory* memory_;
  std::vector<T*> chunks_;
  std::uint64_t size_ = 0;
};

// Copies `n` bytes; for short markings, faster than a call to memcpy with a run-time length.
inline void copy_bytes(std::uint8_t* to, const std::uint8_t* from, std::size_t n) {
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

// The markings of the states still to expand, by state number: the rest of the breadth-first
// level being expanded, then what the merges have found of the next. They are kept in chunks of
// about 64 KiB, taken from the kernel and given back once expanded (one kept for the next), so
// that what the queue holds follows the breadth-first frontier: two vectors of whole levels held
// their largest level's capacity, twice over, to the end (Dekker-PT-015: 1.3 MiB, 5 bytes of its
// 56 a state). Threads may call `at` together while none pushes or pops.
class StateQueue {
 public:
  explicit StateQueue(std::size_t bytes)
      : bytes_(std::max<std::size_t>(bytes, 1)),
        per_chunk_(std::max<std::size_t>(1, kChunkBytes / bytes_)) {}
  /// Appends the marking of the next state (numbered from 0 in push order).
  void push(const std::uint8_t* m) {
    const std::uint64_t c = end_ / per_chunk_;
    if (c - first_ == chunks_.size()) {
      chunks_.push_back(spare_.data() != nullptr ? std::move(spare_)
                                                 : ZeroedBlock(per_chunk_ * bytes_));
      spare_ = ZeroedBlock{};
    }
    copy_bytes(chunks_.back().data() + (end_ % per_chunk_) * bytes_, m, bytes_);
    ++end_;
  }
  /// The marking of state `s`, pushed and not yet popped.
  [[nodiscard]] const std::uint8_t* at(std::uint64_t s) const {
    return chunks_[s / per_chunk_ - first_].data() + (s % per_chunk_) * bytes_;
  }
  /// States below `s` are done with: their chunks go.
  void pop_until(std::uint64_t s) {
    while (!chunks_.empty() && (first_ + 1) * per_chunk_ <= s) {
      spare_ = std::move(chunks_.front());  // the one spare before goes back to the kernel
      chunks_.erase(chunks_.begin());
      ++first_;
    }
  }

 private:
  static constexpr std::size_t kChunkBytes = std::size_t{64} << 10;
  std::size_t bytes_;
  std::size_t per_chunk_;    // markings a chunk
  std::uint64_t first_ = 0;  // the chunk number of chunks_[0]
  std::uint64_t end_ = 0;    // states pushed
  std::vector<ZeroedBlock> chunks_;
  ZeroedBlock spare_;
};

// Whether the `n` bytes at `a` and `b` are equal; markings are short, and a call to memcmp
// with a length known only at run time cost more than the comparison.
inline bool same_bytes(const std::uint8_t* a, const std::uint8_t* b, std::size_t n) {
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

}  // namespace mrs::deduction::reach
