#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace mrs::actors::detail {

/// A FIFO queue in fixed blocks of slots, like std::deque, that keeps a few emptied blocks for
/// reuse instead of freeing them. A mailbox is filled on one thread and emptied on another:
/// std::deque allocated a block every few messages on the sender's thread and freed it on the
/// receiver's, and that cross-thread malloc traffic was much of a hop's cost. Growing never
/// moves what is queued (a burst of a million messages must not be copied under the mailbox
/// lock). Holds what std::deque held here: push at the back, pop at the front, iterate, erase
/// anywhere (rare: the deterministic runtime taking one sender's message out of order), and push
/// at the front (a failed message put back for the restarted actor).
template <typename T>
class BlockQueue {
 public:
  BlockQueue() = default;
  BlockQueue(const BlockQueue&) = delete;
  BlockQueue& operator=(const BlockQueue&) = delete;
  ~BlockQueue() {
    clear();
    for (std::size_t i = first_; i < blocks_.size(); ++i) release(blocks_[i]);
    for (T* b : spare_) release(b);
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  T& front() noexcept { return *at(0); }

  void push_back(T&& v) {
    if (head_ + size_ == (blocks_.size() - first_) * kBlock) {
      blocks_.push_back(take_block());
    }
    ::new (static_cast<void*>(at(size_))) T(std::move(v));
    ++size_;
  }
  void push_front(T&& v) {
    if (head_ == 0) {
      T* b = take_block();
      if (first_ > 0) {
        blocks_[--first_] = b;
      } else {
        blocks_.insert(blocks_.begin(), b);
      }
      head_ = kBlock;
    }
    --head_;
    ::new (static_cast<void*>(at(0))) T(std::move(v));
    ++size_;
  }
  void pop_front() noexcept {
    std::destroy_at(at(0));
    --size_;
    if (++head_ == kBlock) {
      retire_front_block();
      head_ = 0;
    }
  }
  void clear() noexcept {
    while (size_ > 0) pop_front();
  }

  class iterator {
   public:
    iterator(BlockQueue* q, std::size_t i) : q_(q), i_(i) {}
    T& operator*() const noexcept { return *q_->at(i_); }
    T* operator->() const noexcept { return q_->at(i_); }
    iterator& operator++() noexcept {
      ++i_;
      return *this;
    }
    friend bool operator==(const iterator& a, const iterator& b) noexcept { return a.i_ == b.i_; }

   private:
    friend class BlockQueue;
    BlockQueue* q_;
    std::size_t i_;
  };
  iterator begin() noexcept { return {this, 0}; }
  iterator end() noexcept { return {this, size_}; }

  /// Removes the element at `it`, keeping the order of the others.
  void erase(iterator it) {
    for (std::size_t i = it.i_; i + 1 < size_; ++i) *at(i) = std::move(*at(i + 1));
    std::destroy_at(at(size_ - 1));
    --size_;
    // The last block may now hold nothing.
    if ((head_ + size_ + kBlock - 1) / kBlock < blocks_.size() - first_) {
      if (size_ == 0) {
        head_ = 0;
        retire_front_block();
      } else {
        T* b = blocks_.back();
        blocks_.pop_back();
        if (spare_.size() < kSpare) {
          spare_.push_back(b);
        } else {
          release(b);
        }
      }
    }
  }

 private:
  static constexpr std::size_t kBlock = sizeof(T) >= 512 ? 8 : 4096 / sizeof(T);  // ~4 KiB
  static constexpr std::size_t kSpare = 64;  // emptied blocks kept for reuse

  T* at(std::size_t i) const noexcept {
    const std::size_t k = head_ + i;
    return blocks_[first_ + k / kBlock] + k % kBlock;
  }
  T* take_block() {
    if (spare_.empty()) {
      return static_cast<T*>(::operator new (kBlock * sizeof(T), std::align_val_t{alignof(T)}));
    }
    T* b = spare_.back();
    spare_.pop_back();
    return b;
  }
  void retire_front_block() noexcept {
    T* b = blocks_[first_++];
    // Retired pointers are dropped from the front once they are half the vector: amortized
    // constant time however long the queue.
    if (first_ == blocks_.size() || (first_ >= 16 && first_ * 2 >= blocks_.size())) {
      blocks_.erase(blocks_.begin(), blocks_.begin() + static_cast<std::ptrdiff_t>(first_));
      first_ = 0;
    }
    if (spare_.size() < kSpare) {
      spare_.push_back(b);
    } else {
      release(b);
    }
  }
  static void release(T* b) noexcept { ::operator delete (b, std::align_val_t{alignof(T)}); }

  std::vector<T*> blocks_;  // in queue order from `first_`, which holds the front at `head_`
  std::size_t first_ = 0;
  std::vector<T*> spare_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace mrs::actors::detail
