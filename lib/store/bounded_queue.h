// A bounded multi-producer queue that never blocks and never allocates after construction:
// D. Vyukov's bounded MPMC array queue (each cell carries a sequence number; producers and the
// consumer claim positions with one CAS and publish with one release store). TryPush fails at
// once when the queue is full. Used by the Recorder with one consumer (its writer thread), so
// items leave in the order their positions were claimed.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

namespace slb::store {

template <typename T>
class BoundedQueue {
 public:
  /// `capacity` is rounded up to a power of two (>= 2).
  explicit BoundedQueue(std::size_t capacity) {
    std::size_t size = 2;
    while (size < capacity) size *= 2;
    mask_ = size - 1;
    cells_ = std::make_unique<Cell[]>(size);
    for (std::size_t i = 0; i < size; ++i) cells_[i].sequence.store(i, std::memory_order_relaxed);
  }
  BoundedQueue(const BoundedQueue&) = delete;
  BoundedQueue& operator=(const BoundedQueue&) = delete;

  std::size_t capacity() const { return mask_ + 1; }

  /// Copies `item` in; false (queue unchanged) when full. Wait-free unless producers collide.
  bool TryPush(const T& item) {
    std::size_t pos = enqueue_pos_.load(std::memory_order_relaxed);
    for (;;) {
      Cell& cell = cells_[pos & mask_];
      const std::size_t seq = cell.sequence.load(std::memory_order_acquire);
      const auto diff = static_cast<std::intptr_t>(seq) - static_cast<std::intptr_t>(pos);
      if (diff == 0) {
        if (enqueue_pos_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          cell.item = item;
          cell.sequence.store(pos + 1, std::memory_order_release);
          return true;
        }
      } else if (diff < 0) {
        return false;  // full
      } else {
        pos = enqueue_pos_.load(std::memory_order_relaxed);
      }
    }
  }

  /// Moves the oldest published item into *item; false when none is ready.
  bool TryPop(T* item) {
    std::size_t pos = dequeue_pos_.load(std::memory_order_relaxed);
    for (;;) {
      Cell& cell = cells_[pos & mask_];
      const std::size_t seq = cell.sequence.load(std::memory_order_acquire);
      const auto diff = static_cast<std::intptr_t>(seq) - static_cast<std::intptr_t>(pos + 1);
      if (diff == 0) {
        if (dequeue_pos_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          *item = cell.item;
          cell.sequence.store(pos + mask_ + 1, std::memory_order_release);
          return true;
        }
      } else if (diff < 0) {
        return false;  // empty (or the next item is claimed but not yet published)
      } else {
        pos = dequeue_pos_.load(std::memory_order_relaxed);
      }
    }
  }

  /// Positions claimed by producers so far (successful pushes, published or about to be).
  std::size_t pushed() const { return enqueue_pos_.load(std::memory_order_acquire); }
  /// Items taken by the consumer so far.
  std::size_t popped() const { return dequeue_pos_.load(std::memory_order_acquire); }

 private:
  struct Cell {
    std::atomic<std::size_t> sequence{0};
    T item{};
  };
  // Producers and the consumer touch different cache lines.
  alignas(64) std::atomic<std::size_t> enqueue_pos_{0};
  alignas(64) std::atomic<std::size_t> dequeue_pos_{0};
  alignas(64) std::size_t mask_{0};
  std::unique_ptr<Cell[]> cells_;
};

}  // namespace slb::store
