// CompactCountTable: the cell table of a finished (built or loaded) ReachMap, 6 bytes per slot
// instead of CountTable's 16: a 32-bit key and a 16-bit count, counts of 65535 or more kept
// exactly in a small side table. Slots are ordered by home slot (an ordered linear-probing table,
// the layout Robin Hood hashing converges to), filled to at most 80 %, so a lookup of an absent key
// stops at the first slot whose home lies past its own instead of scanning to an empty slot: the
// neighbourhood lookups of the planner's filter (ReachMap::CountNear) are mostly absent keys.
//
// Same content and lookups as CountTable (tests/reach/compact_count_table_test.cc compares them on
// random and map-shaped key sets); keys must be below kMaxKey (maps with 2^32 - 1 or more grid
// cells keep the CountTable).
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

namespace bigrasp {

class CountTable;

class CompactCountTable {
 public:
  /// Keys must be below this (the all-ones 32-bit value marks an empty slot).
  static constexpr uint64_t kMaxKey = 0xFFFFFFFFull;

  CompactCountTable() { Init(0); }
  /// A table of `other`'s content. Precondition: every key < kMaxKey.
  explicit CompactCountTable(const CountTable& other);

  /// Adds the cells (*cells)[i] = key << 32 | count (keys < kMaxKey; repeated keys add up, as
  /// with Add) in home-slot order, then clears *cells. Same content as one Add per cell in any
  /// order, about 3x faster for large batches into a large table (Load and the reach map build
  /// feed it batches of ~10^6 cells).
  void AddPacked(std::vector<uint64_t>* cells);
  /// Empties the table and sizes it for `n` cells (it still grows past them).
  void Init(size_t n);
  /// Adds `count` to the cell `key` (saturating at UINT32_MAX). Precondition: key < kMaxKey.
  void Add(uint64_t key, uint32_t count);
  /// The count of a cell; 0 if absent.
  uint32_t Get(uint64_t key) const {
    if (key >= kMaxKey) return 0;
    const uint32_t k = static_cast<uint32_t>(key);
    const size_t h = Home(k);
    // The first kWindow slots from the home slot without a data-dependent branch (a scan that
    // stops at a varying slot mispredicts, which serialises the cache misses of a batch of
    // lookups): the key is there, or absent if the window's last slot is empty or belongs to a
    // later home (an ordered table), or, rarely (runs of more than kWindow), further on.
    const Slot* w = &slots_[h];  // h + kWindow <= slots_.size(): the tail is longer
    bool hit = false;
    uint16_t count = 0;
    for (size_t j = 0; j < kWindow; ++j) {
      const bool match = w[j].key == k;
      hit |= match;
      count = match ? w[j].count : count;
    }
    if (hit) return count == kCountOverflow ? overflow_.at(k) : count;
    const Slot& last = w[kWindow - 1];
    if (last.key == kEmptyKey || Home(last.key) > h) return 0;
    return GetBeyondWindow(k, h);
  }
  /// Hints the CPU to fetch the home slot of `key`.
  void Prefetch(uint64_t key) const {
    if (key < kMaxKey) __builtin_prefetch(&slots_[Home(static_cast<uint32_t>(key))]);
  }

  size_t size() const { return size_; }
  /// Memory held (bytes): the slots and the side table of large counts.
  size_t memory_bytes() const;
  /// Calls f(key, count) for each cell in unspecified order.
  template <typename F>
  void ForEach(F&& f) const {
    for (const Slot& s : slots_) {
      const uint32_t key = s.key;  // a copy: the packed member is not 4-byte aligned (at() takes a reference)
      if (key != kEmptyKey) f(uint64_t{key}, s.count == kCountOverflow ? overflow_.at(key) : uint32_t{s.count});
    }
  }
  /// (key, count) pairs sorted by key.
  std::vector<std::pair<uint64_t, uint32_t>> Sorted() const;

 private:
#pragma pack(push, 1)
  struct Slot {
    uint32_t key;
    uint16_t count;  // kCountOverflow: the count is overflow_[key]
  };
#pragma pack(pop)
  static_assert(sizeof(Slot) == 6, "6-byte slots");
  static constexpr uint32_t kEmptyKey = 0xFFFFFFFFu;
  static constexpr uint16_t kCountOverflow = 0xFFFF;
  static constexpr size_t kWindow = 8;

  // Home slot in [0, home_slots_): the high bits of a 64-bit mix of the key times home_slots_.
  size_t Home(uint32_t key) const {
    uint64_t x = key;
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdull;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ull;
    x ^= x >> 33;
    return static_cast<size_t>((static_cast<unsigned __int128>(x) * home_slots_) >> 64);
  }
  void Regrow();
  uint32_t GetBeyondWindow(uint32_t k, size_t h) const;

  std::vector<Slot> slots_;  // home_slots_ plus a tail for the runs that pass the last home
  size_t home_slots_ = 0;
  size_t size_ = 0;
  std::unordered_map<uint32_t, uint32_t> overflow_;
};

}  // namespace bigrasp
