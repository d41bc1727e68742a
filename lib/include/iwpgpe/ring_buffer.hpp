// iwpgpe/ring_buffer.hpp — a fixed-capacity circular buffer (ETL-style):
// storage inside the object, no allocation, pushing into a full buffer
// overwrites the oldest element. Indexing is by age: newest(0) is the most
// recent element, oldest(0) the least recent.
#pragma once

#include <array>
#include <cstddef>

namespace iwpgpe {

template <typename T, std::size_t Capacity>
class RingBuffer {
  static_assert(Capacity > 0, "a ring buffer needs a capacity of at least one");

 public:
  static constexpr std::size_t kCapacity = Capacity;

  /// Appends `value`; when full, the oldest element is overwritten.
  /// Returns true when an element was evicted. Cannot fail. O(1) + one copy of T.
  bool push(const T& value) noexcept {
    slots_[head_] = value;
    head_ = (head_ + 1U) % Capacity;
    if (size_ == Capacity) { return true; }
    ++size_;
    return false;
  }

  /// Element `age` steps back from the newest (0 = newest), or nullptr when
  /// age ≥ size(). Cannot fail. O(1).
  const T* newest(std::size_t age) const noexcept {
    if (age >= size_) { return nullptr; }
    return &slots_[(head_ + Capacity - 1U - age) % Capacity];
  }
  T* newest(std::size_t age) noexcept {
    if (age >= size_) { return nullptr; }
    return &slots_[(head_ + Capacity - 1U - age) % Capacity];
  }
  /// Element `age` steps back from the newest, unchecked: precondition
  /// age < size() (callers that loop over [0, size()) use this). O(1).
  const T& at_age(std::size_t age) const noexcept {
    return slots_[(head_ + Capacity - 1U - age) % Capacity];
  }
  /// The storage slot (0 … Capacity−1) of the element `age` steps back from
  /// the newest, unchecked: precondition age < size(). An element keeps its
  /// slot until it is overwritten, so callers may key side tables by slot.
  /// O(1).
  std::size_t slot_of_age(std::size_t age) const noexcept { return (head_ + Capacity - 1U - age) % Capacity; }
  /// The slot the next push() writes (the oldest element's when full). O(1).
  std::size_t next_slot() const noexcept { return head_; }
  /// Element `index` steps after the oldest (0 = oldest), or nullptr when
  /// index ≥ size(). Cannot fail. O(1).
  const T* oldest(std::size_t index) const noexcept {
    if (index >= size_) { return nullptr; }
    return &slots_[(head_ + Capacity - size_ + index) % Capacity];
  }

  /// Forgets every element (storage is not cleared). Cannot fail. O(1).
  void clear() noexcept { head_ = 0; size_ = 0; }
  std::size_t size() const noexcept { return size_; }
  static constexpr std::size_t capacity() noexcept { return Capacity; }
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == Capacity; }

 private:
  std::array<T, Capacity> slots_{};
  std::size_t head_ = 0;  ///< slot the next push writes
  std::size_t size_ = 0;
};

}  // namespace iwpgpe
