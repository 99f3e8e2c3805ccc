// LSD radix sort by a computed key, for the reach maps' bulk paths (the bucketed build's per-bucket
// key sort, CompactCountTable's Sorted and AddPacked).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/huge_pages.h"

namespace bigrasp {

/// Sorts *v by sort_key(x) < 2^bits, stably (ties keep their order). 11-bit digits: a 2048-entry
/// histogram per pass stays in L1. sort_key is evaluated twice per pass instead of stored, so the
/// sort moves only the values.
template <typename T, typename SortKey>
void RadixSortBy(std::vector<T>* v, int bits, SortKey sort_key) {
  constexpr int kDigit = 11;
  constexpr size_t kRadix = size_t{1} << kDigit;
  if (bits <= 0 || v->size() < 2) return;
  std::vector<T> tmp = HugePageVector<T>(v->size());
  tmp.resize(v->size());
  std::vector<size_t> offset(kRadix);
  for (int shift = 0; shift < bits; shift += kDigit) {
    std::fill(offset.begin(), offset.end(), size_t{0});
    for (const T& x : *v) ++offset[(sort_key(x) >> shift) & (kRadix - 1)];
    size_t sum = 0;
    for (size_t& o : offset) {
      const size_t c = o;
      o = sum;
      sum += c;
    }
    for (const T& x : *v) tmp[offset[(sort_key(x) >> shift) & (kRadix - 1)]++] = x;
    v->swap(tmp);
  }
}

/// Bits needed for x (0 for 0).
inline int BitWidth(uint64_t x) {
  int bits = 0;
  while (bits < 64 && (x >> bits) != 0) ++bits;
  return bits;
}

}  // namespace bigrasp
