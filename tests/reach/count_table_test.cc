#include "reach/count_table.h"

#include <gtest/gtest.h>

#include <map>

#include "core/rng.h"

namespace bigrasp {
namespace {

// Cross-check against std::map on random keys, including growth and merging.
TEST(CountTable, MatchesStdMap) {
  Rng rng(1);
  CountTable a, b;
  std::map<uint64_t, uint64_t> ref;
  for (int i = 0; i < 200000; ++i) {
    const uint64_t key = rng.UniformInt(50000) * 7919;
    const uint32_t c = 1 + static_cast<uint32_t>(rng.UniformInt(3));
    (i % 2 ? a : b).Add(key, c);
    ref[key] += c;
  }
  a.Merge(b);
  ASSERT_EQ(a.size(), ref.size());
  const auto sorted = a.Sorted();
  size_t i = 0;
  for (const auto& [key, count] : ref) {
    ASSERT_EQ(sorted[i].first, key);
    ASSERT_EQ(sorted[i].second, count);
    EXPECT_EQ(a.Get(key), count);
    ++i;
  }
  EXPECT_EQ(a.Get(3), 0u);  // 3 is not a multiple of 7919
}

TEST(CountTable, SaturatesAndTakesMax) {
  CountTable t;
  t.Add(5, 0xFFFFFFF0u);
  t.Add(5, 0x100u);
  EXPECT_EQ(t.Get(5), 0xFFFFFFFFu);
  t.Max(9, 4);
  t.Max(9, 2);
  EXPECT_EQ(t.Get(9), 4u);
  t.Clear();
  EXPECT_EQ(t.size(), 0u);
  EXPECT_EQ(t.Get(9), 0u);
}

}  // namespace
}  // namespace bigrasp
