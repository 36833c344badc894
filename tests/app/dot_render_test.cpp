// What a user renders looks right: every DOT file the command line writes (`mrs run --dot` for
// the task nets, the patterns' constraint nets and the plan trees; `mrs nets export --to dot`)
// renders with Graphviz, and no label shows an escape sequence such as a literal "\n".

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>

#include <unistd.h>

#include "cli.hpp"
#include "test_data.hpp"

namespace mrs::app {
namespace {

namespace fs = std::filesystem;
using mrs::testing::run_mrs;

using mrs::testing::run_command;
using mrs::testing::shell_quoted;

// The text Graphviz draws: every <text> element of the SVG it renders, entities decoded.
std::vector<std::string> drawn_text(const std::string& svg) {
  std::vector<std::string> out;
  static const std::regex text_element("<text[^>]*>([^<]*)</text>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), text_element);
       it != std::sregex_iterator(); ++it) {
    std::string t = (*it)[1];
    for (const auto& [entity, c] : {std::pair{"&amp;", "&"},
                                    {"&lt;", "<"},
                                    {"&gt;", ">"},
                                    {"&quot;", "\""},
                                    {"&#45;", "-"}}) {
      for (std::size_t at; (at = t.find(entity)) != std::string::npos;)
        t.replace(at, std::strlen(entity), c);
    }
    out.push_back(t);
  }
  return out;
}

// Renders `file` to PNG and SVG; returns the labels drawn.
std::vector<std::string> render(const fs::path& file) {
  const auto png = run_command("dot -Tpng -o " + shell_quoted(file.string() + ".png") + " " +
                               shell_quoted(file));
  EXPECT_EQ(png.exit_code, 0) << file << ": " << png.out;
  EXPECT_EQ(png.out, "") << file << ": Graphviz warned";
  EXPECT_GT(fs::file_size(file.string() + ".png"), 0U);
  const auto svg = run_command("dot -Tsvg " + shell_quoted(file));
  EXPECT_EQ(svg.exit_code, 0) << file << ": " << svg.out;
  return drawn_text(svg.out);
}

void expect_clean_labels(const fs::path& file, const std::vector<std::string>& labels) {
  EXPECT_FALSE(labels.empty()) << file << " draws no text";
  for (const auto& l : labels)
    EXPECT_EQ(l.find('\\'), std::string::npos) << file << ": label \"" << l << "\"";
}

class DotRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(run_command("dot -V").exit_code, 0)
        << "Graphviz `dot` is not installed (scripts/install-deps installs the graphviz package)";
    // A folder per test and process: CTest runs the tests of this suite side by side.
    const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("mrs_dot_render_" + std::string(test->name()) + "_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(DotRenderTest, EveryFileOfMrsRunDotRendersWithoutEscapesInItsLabels) {
  const auto r = run_mrs("run --deterministic -q --dot " + shell_quoted(dir_));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::size_t nets = 0, patterns = 0, plans = 0;
  bool plan_has_levels = false;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    if (entry.path().extension() != ".dot") continue;
    const std::string name = entry.path().filename().string();
    nets += name.starts_with("net_");
    patterns += name.starts_with("pattern_");
    plans += name.starts_with("plan_");
    const auto labels = render(entry.path());
    expect_clean_labels(entry.path(), labels);
    if (name.starts_with("plan_")) {
      // A node's label is drawn as lines: "1. weld_objects", then "level 1" on a line of its own.
      plan_has_levels |= std::find(labels.begin(), labels.end(), "level 1") != labels.end();
    }
  }
  EXPECT_GE(nets, 1U);
  EXPECT_GE(patterns, 3U);
  EXPECT_GE(plans, 2U);  // the weld and the move of the composite
  EXPECT_TRUE(plan_has_levels) << "the plan trees' labels are not split into lines";
}

TEST_F(DotRenderTest, NetsExportToDotRendersTaskNetsAndPnmlNets) {
  const std::pair<std::string, std::string> inputs[] = {
      {std::string(MRS_SOURCE_DIR) + "/config/nets/metal_part.yaml", "metal_part.dot"},
      {mrs::testing::test_data() + "/nets/two_philosophers.pnml", "philosophers.dot"}};
  for (const auto& [input, out] : inputs) {
    const auto file = dir_ / out;
    const auto r =
        run_mrs("nets export " + shell_quoted(input) + " --to dot -o " + shell_quoted(file));
    ASSERT_EQ(r.exit_code, 0) << r.out;
    expect_clean_labels(file, render(file));
  }
}

}  // namespace
}  // namespace mrs::app
