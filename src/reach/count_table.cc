#include "reach/count_table.h"

#include <algorithm>

namespace bigrasp {

void CountTable::Rehash(size_t new_slots) {
  std::vector<Slot> old;
  old.swap(slots_);
  slots_.assign(new_slots, Slot{kEmpty, 0});
  mask_ = new_slots - 1;
  size_ = 0;
  for (const Slot& s : old)
    if (s.key != kEmpty) Add(s.key, s.count);
}

void CountTable::Clear() {
  std::fill(slots_.begin(), slots_.end(), Slot{kEmpty, 0});
  size_ = 0;
}

std::vector<std::pair<uint64_t, uint32_t>> CountTable::Sorted() const {
  std::vector<std::pair<uint64_t, uint32_t>> out;
  out.reserve(size_);
  for (const Slot& s : slots_)
    if (s.key != kEmpty) out.emplace_back(s.key, s.count);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace bigrasp
