// The exploration's set of markings (deduction/src/marking_set.hpp) against a std::map of the
// same markings (as strings of their bytes): random markings of several sizes, many repeated,
// through the set's growths, with a good hash and with one that sends most markings to a few slots.

#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <random>
#include <string>

#include "marking.hpp"
#include "marking_set.hpp"

namespace mrs::deduction::reach {
namespace {

// marking.hpp's mix (the explorer's tables spread their hashes with it) over the marking's bytes,
// or a poor hash.
struct BytesHash {
  std::size_t bytes;
  bool poor = false;
  std::uint64_t operator()(const std::uint8_t* m) const {
    std::uint64_t h = 0;
    for (std::size_t i = 0; i < bytes; ++i) h = h * 131 + m[i];
    if (poor) return (h % 5) * 0x9e3779b97f4a7c15ULL;  // five distinct hashes
    return mix(h);
  }
};

// Inserts `count` random markings of `bytes` bytes (few distinct values per byte, so that many
// repeat) as the explorer does (find, then insert where find said), checking each against the
// map, then every marking again, and that for_each lists exactly the map's markings.
void check_against_map(std::size_t bytes, std::uint32_t count, bool poor) {
  const BytesHash hash{bytes, poor};
  MarkingSet<BytesHash> set(bytes, hash);
  std::map<std::string, std::uint32_t> expected;  // by the marking's bytes
  std::mt19937 rng(static_cast<std::uint32_t>(bytes * 1000 + count));
  std::uniform_int_distribution<int> cell(0, 3);
  std::string m(bytes, '\0');
  for (std::uint32_t i = 0; i < count; ++i) {
    for (auto& b : m) b = static_cast<char>(cell(rng));
    const auto* bytes_of_m = reinterpret_cast<const std::uint8_t*>(m.data());
    std::uint64_t pos = 0;
    const std::uint64_t h = hash(bytes_of_m);
    const std::uint32_t found = set.find(bytes_of_m, h, pos);
    const auto it = expected.find(m);
    if (it == expected.end()) {
      ASSERT_EQ(found, kNone) << "a marking not inserted is found, at " << i;
      const auto index = static_cast<std::uint32_t>(expected.size());
      set.insert(bytes_of_m, h, index, pos);
      expected.emplace(m, index);
    } else {
      ASSERT_EQ(found, it->second) << "at " << i;
    }
  }
  for (const auto& [marking, index] : expected) {
    const auto* stored = reinterpret_cast<const std::uint8_t*>(marking.data());
    ASSERT_EQ(set.find(stored, hash(stored)), index);
  }
  std::uint64_t listed = 0;
  set.for_each([&](std::uint32_t index, const std::uint8_t* stored) {
    const std::string marking(reinterpret_cast<const char*>(stored), bytes);
    const auto it = expected.find(marking);
    ASSERT_NE(it, expected.end());
    EXPECT_EQ(it->second, index);
    ++listed;
  });
  EXPECT_EQ(listed, expected.size());
}

TEST(MarkingSetTest, HoldsWhatAMapHoldsThroughItsGrowths) {
  for (const std::size_t bytes : {1U, 3U, 8U, 10U, 24U}) {
    check_against_map(bytes, 200'000, false);
  }
}

TEST(MarkingSetTest, HoldsWhatAMapHoldsWithFewDistinctHashes) {
  // Long runs of probing, wrapping round each segment's end.
  for (const std::size_t bytes : {2U, 10U}) check_against_map(bytes, 3'000, true);
}

}  // namespace
}  // namespace mrs::deduction::reach
