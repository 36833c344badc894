#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <utility>

namespace mrs::actors::detail {

/// A FIFO queue in one ring of slots that doubles when full and is reused as it empties. A
/// mailbox is filled by one thread and emptied by another; std::deque allocated a block every
/// few messages on the sender's thread and freed it on the receiver's, and that cross-thread
/// malloc traffic was a large part of a hop's cost. Holds what std::deque held here: push at
/// the back, pop at the front, iterate, erase anywhere (rare: the deterministic runtime taking
/// one sender's message out of order).
template <typename T>
class RingQueue {
 public:
  RingQueue() = default;
  RingQueue(const RingQueue&) = delete;
  RingQueue& operator=(const RingQueue&) = delete;
  ~RingQueue() {
    clear();
    ::operator delete(slots_, std::align_val_t{alignof(T)});
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  T& front() noexcept { return *slot(0); }

  void push_back(T&& v) {
    if (size_ == capacity_) grow();
    ::new (static_cast<void*>(slot(size_))) T(std::move(v));
    ++size_;
  }
  void pop_front() noexcept {
    std::destroy_at(slot(0));
    head_ = (head_ + 1) & (capacity_ - 1);
    --size_;
  }
  void clear() noexcept {
    while (size_ > 0) pop_front();
    head_ = 0;
  }

  class iterator {
   public:
    iterator(RingQueue* q, std::size_t i) : q_(q), i_(i) {}
    T& operator*() const noexcept { return *q_->slot(i_); }
    T* operator->() const noexcept { return q_->slot(i_); }
    iterator& operator++() noexcept {
      ++i_;
      return *this;
    }
    friend bool operator==(const iterator& a, const iterator& b) noexcept { return a.i_ == b.i_; }

   private:
    friend class RingQueue;
    RingQueue* q_;
    std::size_t i_;
  };
  iterator begin() noexcept { return {this, 0}; }
  iterator end() noexcept { return {this, size_}; }

  /// Removes the element at `it`, keeping the order of the others.
  void erase(iterator it) {
    for (std::size_t i = it.i_; i + 1 < size_; ++i) *slot(i) = std::move(*slot(i + 1));
    std::destroy_at(slot(size_ - 1));
    --size_;
  }

 private:
  T* slot(std::size_t i) const noexcept { return slots_ + ((head_ + i) & (capacity_ - 1)); }
  void grow() {
    const std::size_t bigger = capacity_ == 0 ? 16 : capacity_ * 2;
    T* fresh = static_cast<T*>(::operator new(bigger * sizeof(T), std::align_val_t{alignof(T)}));
    for (std::size_t i = 0; i < size_; ++i) {
      ::new (static_cast<void*>(fresh + i)) T(std::move(*slot(i)));
      std::destroy_at(slot(i));
    }
    ::operator delete(slots_, std::align_val_t{alignof(T)});
    slots_ = fresh;
    capacity_ = bigger;
    head_ = 0;
  }

  T* slots_ = nullptr;
  std::size_t capacity_ = 0;  // a power of two, or 0
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace mrs::actors::detail
