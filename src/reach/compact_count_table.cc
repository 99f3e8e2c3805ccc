#include "reach/compact_count_table.h"

#include <algorithm>
#include <cstring>

#include <sys/mman.h>

#include "reach/count_table.h"

namespace bigrasp {
namespace {
// Slots past the last home slot at the start: the runs that pass the end spill there (the vector
// grows if one ever needs more).
constexpr size_t kTail = 64;
}  // namespace

uint32_t CompactCountTable::GetBeyondWindow(uint32_t k, size_t h) const {
  for (size_t i = h + kWindow; i < slots_.size(); ++i) {
    const Slot& s = slots_[i];
    if (s.key == k) return s.count == kCountOverflow ? overflow_.at(k) : s.count;
    if (s.key == kEmptyKey || Home(s.key) > h) return 0;
  }
  return 0;
}

CompactCountTable::CompactCountTable(const CountTable& other) {
  Init(other.size());
  other.ForEach([&](uint64_t key, uint32_t count) { Add(key, count); });
}

static_assert(kTail >= 8, "the lookup window must fit in the tail");

void CompactCountTable::Init(size_t n) {
  home_slots_ = std::max<size_t>(16, (n * 5 + 3) / 4);  // at most 80 % full with n cells
  const size_t n_slots = home_slots_ + kTail;
  slots_ = std::vector<Slot>();
  slots_.reserve(n_slots);
  // Lookups land on random slots: 2 MiB pages (transparent huge pages, where the kernel allows
  // them for madvise'd memory) save most of their TLB misses. Advised before the slots are first
  // written, so the first touch already faults huge pages in.
  const size_t bytes = n_slots * sizeof(Slot);
  if (bytes >= (size_t{8} << 20)) {
    constexpr uintptr_t kHuge = uintptr_t{2} << 20;
    const uintptr_t begin = (reinterpret_cast<uintptr_t>(slots_.data()) + kHuge - 1) & ~(kHuge - 1);
    const uintptr_t end = (reinterpret_cast<uintptr_t>(slots_.data()) + bytes) & ~(kHuge - 1);
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // advice only
  }
  slots_.assign(n_slots, Slot{kEmptyKey, 0});
  size_ = 0;
  overflow_.clear();
}

void CompactCountTable::Regrow() {
  std::vector<std::pair<uint64_t, uint32_t>> cells;
  cells.reserve(size_);
  ForEach([&](uint64_t key, uint32_t count) { cells.emplace_back(key, count); });
  Init(2 * size_ + 16);
  for (const auto& [key, count] : cells) Add(key, count);
}

void CompactCountTable::Add(uint64_t key, uint32_t count) {
  if ((size_ + 1) * 5 > home_slots_ * 4) Regrow();
  const uint32_t k = static_cast<uint32_t>(key);
  const auto store = [&](Slot& s, uint64_t value) {
    const uint32_t c = value > 0xFFFFFFFFull ? 0xFFFFFFFFu : static_cast<uint32_t>(value);
    if (c >= kCountOverflow) {
      s.count = kCountOverflow;
      overflow_[k] = c;
    } else {
      s.count = static_cast<uint16_t>(c);
    }
  };
  const size_t h = Home(k);
  size_t p = h;
  for (; p < slots_.size(); ++p) {
    Slot& s = slots_[p];
    if (s.key == k) {
      store(s, uint64_t{s.count == kCountOverflow ? overflow_.at(k) : s.count} + count);
      return;
    }
    if (s.key == kEmptyKey || Home(s.key) > h) break;
  }
  // Insert at p: shift the run from p to the next empty slot one slot right (home order stays).
  size_t e = p;
  while (e < slots_.size() && slots_[e].key != kEmptyKey) ++e;
  if (e == slots_.size()) slots_.push_back(Slot{kEmptyKey, 0});
  std::memmove(static_cast<void*>(&slots_[p + 1]), static_cast<const void*>(&slots_[p]), (e - p) * sizeof(Slot));
  slots_[p].key = k;
  store(slots_[p], count);
  ++size_;
}

size_t CompactCountTable::memory_bytes() const {
  return slots_.capacity() * sizeof(Slot) + overflow_.size() * (sizeof(std::pair<uint32_t, uint32_t>) + 16) +
         overflow_.bucket_count() * sizeof(void*);
}

std::vector<std::pair<uint64_t, uint32_t>> CompactCountTable::Sorted() const {
  std::vector<std::pair<uint64_t, uint32_t>> out;
  out.reserve(size_);
  ForEach([&](uint64_t key, uint32_t count) { out.emplace_back(key, count); });
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace bigrasp
