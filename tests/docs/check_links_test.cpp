// The link checker passes on the project's tree and fails, with each problem's place, on the
// fixture tests/data/links, where a link is broken, a named path is missing, a link leaves the
// project and a document is named that the project does not have.
// check_links: skip this file (it quotes the fixture's problems).

#include <gtest/gtest.h>

#include "cli.hpp"
#include "test_data.hpp"

namespace mrs::docs {
namespace {

using mrs::testing::run_command;
using mrs::testing::shell_quoted;

TEST(CheckLinksTest, TheProjectsTreePasses) {
  const auto r = run_command(std::string(MRS_CHECK_LINKS) + " " + shell_quoted(MRS_SOURCE_DIR));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("every link and named path exists"), std::string::npos) << r.out;
}

TEST(CheckLinksTest, TheFixtureFailsWithEveryProblemAndItsPlace) {
  const auto r = run_command(std::string(MRS_CHECK_LINKS) + " " +
                             shell_quoted(mrs::testing::test_data() + "/links"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  for (const char* expected :
       {"docs/other.md:5:54: broken link 'missing.md' (no such file)",
        "docs/other.md:6:43: names 'config/nets/no_such_net.yaml', which does not exist",
        "docs/other.md:7:41: link '../../../../../DESIGN-elsewhere.md' leaves the project",
        "docs/other.md:8:44: names the document 'OUTSIDE.md', which the project does not have",
        "4 broken link(s) or path(s)"}) {
    EXPECT_NE(r.out.find(expected), std::string::npos) << expected << "\n" << r.out;
  }
  EXPECT_EQ(r.out.find("good.md:"), std::string::npos) << "good.md has no problem\n" << r.out;
}

TEST(CheckLinksTest, NoArgumentIsAUsageError) {
  EXPECT_EQ(run_command(MRS_CHECK_LINKS).exit_code, 2);
}

}  // namespace
}  // namespace mrs::docs
