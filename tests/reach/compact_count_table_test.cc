// CompactCountTable against its reference twin CountTable (and std::map): same cells, same
// counts (also past 65535, where the compact table keeps the count in its side table), same
// answers for absent keys, whatever the insertion order and the initial size.
#include "reach/compact_count_table.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "core/error.h"
#include "core/rng.h"
#include "reach/count_table.h"

namespace bigrasp {
namespace {

void ExpectSameContent(const CompactCountTable& compact, const CountTable& reference) {
  ASSERT_EQ(compact.size(), reference.size());
  EXPECT_EQ(compact.Sorted(), reference.Sorted());
  size_t visited = 0;
  compact.ForEach([&](uint64_t key, uint32_t count) {
    ++visited;
    ASSERT_EQ(count, reference.Get(key)) << key;
  });
  EXPECT_EQ(visited, reference.size());
}

TEST(CompactCountTable, MatchesCountTableOnRandomKeysWithGrowthAndLargeCounts) {
  Rng rng(7);
  CompactCountTable compact;  // starts at 16 slots: grows through many regrowths
  CountTable reference;
  for (int i = 0; i < 300000; ++i) {
    const uint64_t key = rng.UniformInt(120000) * 31337 % CompactCountTable::kMaxKey;
    const uint32_t c = i % 1000 == 0 ? 40000u : 1u + static_cast<uint32_t>(rng.UniformInt(3));
    compact.Add(key, c);
    reference.Add(key, c);
  }
  compact.Add(5, 0xFFFFFFF0u);  // saturates like the reference
  reference.Add(5, 0xFFFFFFF0u);
  compact.Add(5, 100);
  reference.Add(5, 100);
  ExpectSameContent(compact, reference);
  EXPECT_EQ(compact.Get(5), 0xFFFFFFFFu);
  // Absent keys, near and far from present ones.
  for (int i = 0; i < 200000; ++i) {
    const uint64_t key = rng.UniformInt(CompactCountTable::kMaxKey);
    ASSERT_EQ(compact.Get(key), reference.Get(key)) << key;
  }
  EXPECT_EQ(compact.Get(CompactCountTable::kMaxKey), 0u);
  EXPECT_EQ(compact.Get(~uint64_t{0}), 0u);
}

TEST(CompactCountTable, AddPackedMatchesOneAddPerCell) {
  // Batches in home-slot order (AddPacked) against one Add per cell: same content, same answers
  // for present and absent keys, repeated keys (within and across batches) added up, large counts
  // in the side table, a table sized too small (regrowth in the middle of a batch).
  Rng rng(11);
  for (const size_t n : {size_t{0}, size_t{1}, size_t{37}, size_t{5000}, size_t{400000}}) {
    for (const size_t init : {n, n / 10}) {
      CountTable reference;
      CompactCountTable packed_table, added;
      packed_table.Init(init);
      std::vector<uint64_t> batch;
      for (size_t i = 0; i < n; ++i) {
        const uint64_t key = i % 50 == 7 ? rng.UniformInt(100) : rng.UniformInt(CompactCountTable::kMaxKey);
        const uint32_t c = rng.Uniform() < 0.01 ? 70000u + static_cast<uint32_t>(rng.UniformInt(1000))
                                                : 1u + static_cast<uint32_t>(rng.UniformInt(5));
        reference.Add(key, c);
        added.Add(key, c);
        batch.push_back(key << 32 | c);
        if (batch.size() == 30011) packed_table.AddPacked(&batch);
        ASSERT_LT(batch.size(), 30011u);
      }
      packed_table.AddPacked(&batch);
      EXPECT_TRUE(batch.empty());
      ExpectSameContent(packed_table, reference);
      for (int i = 0; i < 100000; ++i) {
        const uint64_t key = i % 2 ? rng.UniformInt(CompactCountTable::kMaxKey) : rng.UniformInt(200);
        ASSERT_EQ(packed_table.Get(key), added.Get(key)) << key;
      }
    }
  }
}

TEST(CompactCountTable, MapShapedKeysInAnyOrderAndFromACountTable) {
  // Keys as a reach map makes them: runs of neighbouring cells, every orientation of a position.
  Rng rng(3);
  CountTable reference;
  std::vector<std::pair<uint64_t, uint32_t>> cells;
  for (uint64_t pos = 0; pos < 4000; ++pos) {
    const uint64_t base = (pos * 97 % 20000) * 2048;
    for (uint64_t o = 0; o < 2048; o += 1 + rng.UniformInt(40)) {
      const uint32_t c = cells.size() % 500 == 0 ? 70000u : 1u + static_cast<uint32_t>(rng.UniformInt(300));
      reference.Add(base + o, c);
      cells.emplace_back(base + o, c);
    }
  }
  const CompactCountTable from_table(reference);
  ExpectSameContent(from_table, reference);
  // Sorted key order (as the map file stores them) into an exactly sized table, and reversed.
  std::sort(cells.begin(), cells.end());
  for (bool reversed : {false, true}) {
    if (reversed) std::reverse(cells.begin(), cells.end());
    CompactCountTable t;
    t.Init(cells.size());
    for (const auto& [key, count] : cells) t.Add(key, count);
    ExpectSameContent(t, reference);
    for (uint64_t key = 0; key < 20000 * 2048; key += 1 + rng.UniformInt(500)) {
      ASSERT_EQ(t.Get(key), reference.Get(key)) << key;
    }
  }
  // 6-byte slots at most 80 % full (plus the tail), against the reference's 16-byte slots at <= 50 %.
  EXPECT_LE(from_table.memory_bytes(), cells.size() * 6 * 5 / 4 + 6 * 1024 + 64 * 1024);
  EXPECT_LT(from_table.memory_bytes() * 4, reference.memory_bytes());
}

}  // namespace
}  // namespace bigrasp
