// CountTable: an open-addressing (linear probing) hash table from a 64-bit cell key to a saturating
// 32-bit count. The sparse storage of a ReachMap; one per thread while building.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace bigrasp {

class CountTable {
 public:
  /// Key value that marks an empty slot; never a valid cell key.
  static constexpr uint64_t kEmpty = ~uint64_t{0};

  CountTable() { Rehash(16); }

  /// Adds `count` to the cell `key` (saturating at UINT32_MAX). Precondition: key != kEmpty.
  void Add(uint64_t key, uint32_t count = 1) {
    if ((size_ + 1) * 2 > slots_.size()) Rehash(slots_.size() * 2);
    size_t i = Hash(key) & mask_;
    while (true) {
      Slot& s = slots_[i];
      if (s.key == key) {
        s.count = Saturate(uint64_t{s.count} + count);
        return;
      }
      if (s.key == kEmpty) {
        s.key = key;
        s.count = count;
        ++size_;
        return;
      }
      i = (i + 1) & mask_;
    }
  }

  /// Sets the cell `key` to max(current, count) (inserting it if absent).
  void Max(uint64_t key, uint32_t count) {
    if ((size_ + 1) * 2 > slots_.size()) Rehash(slots_.size() * 2);
    size_t i = Hash(key) & mask_;
    while (true) {
      Slot& s = slots_[i];
      if (s.key == key) {
        if (count > s.count) s.count = count;
        return;
      }
      if (s.key == kEmpty) {
        s.key = key;
        s.count = count;
        ++size_;
        return;
      }
      i = (i + 1) & mask_;
    }
  }
  /// Removes every cell (keeps the capacity).
  void Clear();

  /// Hints the CPU to fetch the slot of `key` (a later Add/Get then misses the cache less often).
  void Prefetch(uint64_t key) const { __builtin_prefetch(&slots_[Hash(key) & mask_], 1); }

  /// The count of a cell; 0 if absent.
  uint32_t Get(uint64_t key) const {
    size_t i = Hash(key) & mask_;
    while (true) {
      const Slot& s = slots_[i];
      if (s.key == key) return s.count;
      if (s.key == kEmpty) return 0;
      i = (i + 1) & mask_;
    }
  }

  /// Number of cells with a non-zero count.
  size_t size() const { return size_; }
  /// Memory held (bytes).
  size_t memory_bytes() const { return slots_.size() * sizeof(Slot); }
  /// Makes room for `n` cells without rehashing.
  void Reserve(size_t n) {
    size_t want = 16;
    while (want < 2 * n) want *= 2;
    if (want > slots_.size()) Rehash(want);
  }
  /// Adds every cell of `other` (commutative, so the merge order does not matter).
  void Merge(const CountTable& other) {
    Reserve(size_ + other.size_);
    for (const Slot& s : other.slots_)
      if (s.key != kEmpty) Add(s.key, s.count);
  }
  /// Non-empty (key, count) pairs sorted by key: the canonical, order-independent content.
  std::vector<std::pair<uint64_t, uint32_t>> Sorted() const;
  /// Calls f(key, count) for each non-empty cell in unspecified order.
  template <typename F>
  void ForEach(F&& f) const {
    for (const Slot& s : slots_)
      if (s.key != kEmpty) f(s.key, s.count);
  }

 private:
  struct Slot {
    uint64_t key;
    uint32_t count;
  };
  static uint32_t Saturate(uint64_t v) { return v > 0xFFFFFFFFull ? 0xFFFFFFFFu : static_cast<uint32_t>(v); }
  static uint64_t Hash(uint64_t x) {
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdull;
    x ^= x >> 33;
    return x;
  }
  void Rehash(size_t new_slots);

  std::vector<Slot> slots_;
  size_t mask_ = 0;
  size_t size_ = 0;
};

}  // namespace bigrasp
