#pragma once

#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace mrs::testing {

/// The project's own test inputs (`tests/data`): a six-axis test arm, small URDFs with the
/// defects the loader must catch, a net with known answers, the link checker's fixture, the
/// fuzzers' kept inputs. Always present.
inline std::string test_data() { return std::string(MRS_SOURCE_DIR) + "/tests/data"; }

/// A parameterised test's name from a model name: every character GoogleTest would refuse as `_`.
inline std::string model_test_name(const ::testing::TestParamInfo<const char*>& param_info) {
  std::string n = param_info.param;
  for (auto& c : n) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return n;
}

/// The outside corpus (Model Checking Contest nets, PNML dialects found in the wild, industrial
/// robot URDFs): `$MRS_SHARED_DATA` if set, else `../shared/data` next to the source tree, as on
/// the developers' machines and in CI. A user's clone usually has none; the tests that read it are
/// labelled `corpus` and skip (see MRS_REQUIRE_CORPUS).
/// A relative `$MRS_SHARED_DATA` is taken from the source tree, as scripts/corpus-status takes
/// it (the two must change together).
inline std::string shared_data() {
  if (const char* env = std::getenv("MRS_SHARED_DATA"); env && *env) {
    const std::filesystem::path p(env);
    return p.is_absolute() ? p.string() : (std::filesystem::path(MRS_SOURCE_DIR) / p).string();
  }
  return MRS_SHARED_DATA;
}

/// Whether the corpus is where shared_data() says: its three collections are there.
inline bool corpus_present() {
  namespace fs = std::filesystem;
  const fs::path root = shared_data();
  std::error_code ec;
  return fs::is_directory(root / "mcc", ec) && fs::is_directory(root / "pnml-dialects", ec) &&
         fs::is_directory(root / "urdf", ec);
}

/// Whether a missing corpus is a failure rather than a skip (`MRS_REQUIRE_CORPUS=1`, as CI sets).
inline bool corpus_required() {
  const char* env = std::getenv("MRS_REQUIRE_CORPUS");
  return env && *env && std::string(env) != "0";
}

inline std::string corpus_missing_message() {
  return "corpus not found at " + shared_data() +
         " (MCC nets, PNML dialects, industrial URDFs); set MRS_SHARED_DATA=DIR to point to it";
}

}  // namespace mrs::testing

/// First statement of a test that reads the outside corpus: skips the test when the corpus is
/// missing, or fails it when MRS_REQUIRE_CORPUS is set.
#define MRS_REQUIRE_CORPUS()                                    \
  do {                                                          \
    if (!::mrs::testing::corpus_present()) {                    \
      if (::mrs::testing::corpus_required()) {                  \
        FAIL() << ::mrs::testing::corpus_missing_message();     \
      }                                                         \
      GTEST_SKIP() << ::mrs::testing::corpus_missing_message(); \
    }                                                           \
  } while (false)
