// The case study's report on the deterministic runtime, seeds 1-3, against reports stored
// before a change (tests/data/golden): what a user relies on (the deduced tasks, the plans and
// their steps, the execution outcomes, the final state, the balance) must not move when the
// code is restructured. Volatile fields are left out: wall time, the file's path, the
// per-actor metrics and the trace digest (they count messages, which a redesign changes), and
// the search's effort counters. Numbers compare to 1e-9 (a sum taken in another order).
//
// To store new reports after a change that is meant to alter behaviour (say why in the
// commit): MRS_WRITE_GOLDEN=1 build/bin/mrs_tests --gtest_filter='GoldenReportTest.*'

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>

#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"
#include "support/case_study.hpp"

namespace mrs::session {
namespace {

using nlohmann::json;

/// The report without what a restructuring may change.
json stable(json r) {
  for (const char* k : {"wall_s", "file", "metrics", "trace_digest"}) r.erase(k);
  for (auto& p : r["plans"]) {
    p.erase("search");
    for (auto& a : p["alternatives"]) a.erase("search");
  }
  return r;
}

/// The first place where `got` differs from `want`, or "".
std::string first_difference(const json& want, const json& got, const std::string& at) {
  if (want.is_number() && got.is_number()) {
    const double a = want.get<double>(), b = got.get<double>();
    return std::abs(a - b) <= 1e-9 ? "" : fmt::format("{}: {} != {}", at, want.dump(), got.dump());
  }
  if (want.type() != got.type()) return fmt::format("{}: {} != {}", at, want.dump(), got.dump());
  if (want.is_object()) {
    for (auto it = want.begin(); it != want.end(); ++it) {
      if (!got.contains(it.key())) return fmt::format("{}.{}: missing", at, it.key());
      if (auto d = first_difference(*it, got[it.key()], at + "." + it.key()); !d.empty()) return d;
    }
    for (auto it = got.begin(); it != got.end(); ++it) {
      if (!want.contains(it.key()))
        return fmt::format("{}.{}: not in the stored report", at, it.key());
    }
    return "";
  }
  if (want.is_array()) {
    if (want.size() != got.size())
      return fmt::format("{}: {} elements != {}", at, want.size(), got.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      if (auto d = first_difference(want[i], got[i], fmt::format("{}[{}]", at, i)); !d.empty())
        return d;
    }
    return "";
  }
  return want == got ? "" : fmt::format("{}: {} != {}", at, want.dump(), got.dump());
}

class GoldenReportTest : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(GoldenReportTest, TheCaseStudysReportIsTheStoredOne) {
  spdlog::set_level(spdlog::level::warn);
  RunOptions o;
  o.deterministic = true;
  o.seed = GetParam();
  const auto r = run(testing::case_study(), o);
  ASSERT_TRUE(r) << r.error().message;
  const json got = stable(report_json(*r));
  const std::string path =
      fmt::format("{}/tests/data/golden/weld_cell_seed{}.json", MRS_SOURCE_DIR, GetParam());
  if (const char* w = std::getenv("MRS_WRITE_GOLDEN"); w != nullptr && std::string(w) == "1") {
    std::ofstream(path) << got.dump(1) << "\n";
    GTEST_SKIP() << "stored " << path;
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << "no stored report at " << path;
  const json want = json::parse(in);
  EXPECT_EQ(first_difference(want, got, "report"), "") << "the report moved from " << path;
}

INSTANTIATE_TEST_SUITE_P(Seeds, GoldenReportTest, ::testing::Values(1, 2, 3));

// The comparison itself: a change anywhere is found and located.
TEST(GoldenReportCompareTest, FindsAndLocatesEachKindOfChange) {
  const json a = json::parse(R"({"x": [1, 2.5, {"y": "z"}], "n": 1.0})");
  EXPECT_EQ(first_difference(a, a, "r"), "");
  EXPECT_EQ(first_difference(a, json::parse(R"({"x": [1, 2.5, {"y": "w"}], "n": 1.0})"), "r"),
            "r.x[2].y: \"z\" != \"w\"");
  EXPECT_EQ(first_difference(a, json::parse(R"({"x": [1, 2.5], "n": 1.0})"), "r"),
            "r.x: 3 elements != 2");
  EXPECT_EQ(first_difference(a, json::parse(R"({"x": [1, 2.5, {"y": "z"}]})"), "r"),
            "r.n: missing");
  EXPECT_EQ(
      first_difference(a, json::parse(R"({"x": [1, 2.5, {"y": "z"}], "n": 1.0, "m": 0})"), "r"),
      "r.m: not in the stored report");
  EXPECT_EQ(
      first_difference(a, json::parse(R"({"x": [1, 2.5000000000001, {"y": "z"}], "n": 1})"), "r"),
      "");
  EXPECT_NE(first_difference(a, json::parse(R"({"x": [1, 2.501, {"y": "z"}], "n": 1})"), "r"), "");
}

}  // namespace
}  // namespace mrs::session
