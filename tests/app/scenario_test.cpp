// Scenario files a person gets wrong: every problem at once, `file:line:column`, exit code 2,
// never a crash or a sanitizer report (the CLI under test is the sanitized build).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli.hpp"
#include "mrs/config/scenario.hpp"

namespace mrs::config {
namespace {

using mrs::testing::run_mrs;
namespace fs = std::filesystem;

std::string shipped_text() {
  std::ifstream in(shipped_scenario(MRS_SOURCE_DIR));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  // Make the relative references absolute, so the copy can live anywhere.
  const std::string cfg = std::string(MRS_SOURCE_DIR) + "/config/";
  for (const std::string from : {"../robots/", "../nets/"}) {
    for (auto p = s.find(from); p != std::string::npos; p = s.find(from, p))
      s.replace(p, from.size(), cfg + from.substr(3));
  }
  const auto p = s.find("patterns: ../patterns");
  s.replace(p, 21, "patterns: " + cfg + "patterns");
  return s;
}

std::string write(const std::string& name, const std::string& text) {
  auto path = (fs::path(::testing::TempDir()) / name).string();
  std::ofstream(path) << text;
  return path;
}

void replace(std::string& s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  ASSERT_NE(p, std::string::npos) << from;
  s.replace(p, from.size(), to);
}

void expect_bad(const std::string& path, const std::string& message) {
  const auto check = run_mrs("check " + path);
  EXPECT_EQ(check.exit_code, 2) << check.out;
  EXPECT_NE(check.out.find(message), std::string::npos) << check.out;
  EXPECT_EQ(check.out.find("AddressSanitizer"), std::string::npos) << check.out;
  EXPECT_EQ(check.out.find("runtime error"), std::string::npos) << check.out;
  const auto run = run_mrs("run -q " + path);
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_NE(run.out.find(message), std::string::npos) << run.out;
}

TEST(ScenarioCheckTest, TheShippedScenarioIsValid) {
  const auto out = run_mrs("check " + shipped_scenario(MRS_SOURCE_DIR));
  EXPECT_EQ(out.exit_code, 0) << out.out;
  EXPECT_NE(out.out.find("3 robots, 4 objects"), std::string::npos) << out.out;
  EXPECT_EQ(run_mrs("check " + write("copy.yaml", shipped_text())).exit_code, 0);
}

TEST(ScenarioCheckTest, AnEmptyFile) {
  const auto path = write("empty.yaml", "");
  expect_bad(path, path + ":1:1: a scenario file is a YAML mapping");
}

TEST(ScenarioCheckTest, ATruncatedFile) {
  const auto text = shipped_text();
  const auto path = write("truncated.yaml", text.substr(0, text.find("locations:")));
  expect_bad(path, path + ":9:1: 'locations' is missing");
}

TEST(ScenarioCheckTest, ANonYamlFile) {
  const auto path = write("binary.yaml", "robots: [unclosed, {\n  - : :\n");
  expect_bad(path, path + ":");
  EXPECT_NE(run_mrs("check " + path).out.find("not valid YAML"), std::string::npos);
}

TEST(ScenarioCheckTest, UnknownKeysGetADidYouMean) {
  auto text = shipped_text();
  replace(text, "    payload_kg: 5\n", "    payload_kgs: 5\n");
  replace(text, "    mass_kg: 0.8\n", "    mas_kg: 0.8\n");
  const auto path = write("keys.yaml", text);
  const auto out = run_mrs("check " + path);
  EXPECT_EQ(out.exit_code, 2);
  // Both problems, each with its place.
  EXPECT_NE(out.out.find(path +
                         ":19:5: unknown key 'payload_kgs' in a robot; did you mean 'payload_kg'?"),
            std::string::npos)
      << out.out;
  EXPECT_NE(out.out.find("unknown key 'mas_kg' in an object; did you mean 'mass_kg'?"),
            std::string::npos)
      << out.out;
}

TEST(ScenarioCheckTest, DanglingReferences) {
  auto text = shipped_text();
  replace(text, "object: metal_part_2}", "object: metal_prat_2}");
  replace(text, "to: pallet_top}", "to: palet_top}");
  const auto path = write("dangling.yaml", text);
  const auto out = run_mrs("check " + path);
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.out.find("unknown object 'metal_prat_2'; did you mean 'metal_part_2'?"),
            std::string::npos)
      << out.out;
  EXPECT_NE(out.out.find("unknown location 'palet_top'; did you mean 'pallet_top'?"),
            std::string::npos)
      << out.out;
}

TEST(ScenarioCheckTest, ToolCentrePointsThatDisagreeOrAreNotPoses) {
  auto text = shipped_text();
  replace(text, "tools: [{name: gripper_1, kind: gripper, max_object_m: 0.5}]",
          "tools: [{name: gripper_1, kind: gripper, tcp: {xyz: [0, 0, 0.1]}},\n"
          "            {name: gripper_1b, kind: gripper, tcp: {xyz: [0, 0, 0.2]}}]");
  replace(text, "tools: [{name: torch, kind: welding_torch, processes: [arc]}]",
          "tools: [{name: torch, kind: welding_torch, processes: [arc], tcp: [0, 0, 0.1]}]");
  const auto path = write("bad_tcp.yaml", text);
  const auto out = run_mrs("check " + path);
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.out.find("bad_tcp.yaml:19:"), std::string::npos) << out.out;
  EXPECT_NE(out.out.find("tool 'gripper_1b' has another tool centre point than 'gripper_1'"),
            std::string::npos)
      << out.out;
  EXPECT_NE(out.out.find("tcp is {xyz: [x, y, z] (m), rpy: [roll, pitch, yaw] (rad)}"),
            std::string::npos)
      << out.out;
}

TEST(ScenarioCheckTest, BadFaults) {
  const std::string faults =
      "faults:\n"
      "  - {event: moved_by_hand, object: metal_part_2, time_s: 4.5}\n"
      "  - {event: moved_by_hand, object: metal_part_2, to: [0.3, -0.6]}\n"
      "  - {event: grasp_fails, object: metal_part_1, to: [0, 0, 0]}\n"
      "  - {event: moved_by_han, object: metal_part_1, time_s: 1}\n";
  const auto path = write("bad_faults.yaml", shipped_text() + faults);
  const auto out = run_mrs("check " + path);
  EXPECT_EQ(out.exit_code, 2);
  for (const char* m :
       {"'to' is missing", "to must be a list of 3 numbers", "a 'moved_by_hand' fault needs time_s",
        "'to' belongs to a 'moved_by_hand' fault", "did you mean 'moved_by_hand'?"}) {
    EXPECT_NE(out.out.find(m), std::string::npos) << m << "\n" << out.out;
  }
}

TEST(ScenarioCheckTest, AMissingUrdf) {
  auto text = shipped_text();
  replace(text, "mrs_arm_welder.urdf", "mrs_arm_welder_v2.urdf");
  const auto path = write("missing_urdf.yaml", text);
  expect_bad(path, "mrs_arm_welder_v2.urdf' does not exist");
  EXPECT_NE(run_mrs("check " + path).out.find(path + ":29:"), std::string::npos)
      << run_mrs("check " + path).out;
}

TEST(ScenarioCheckTest, AUrdfWithABrokenChain) {
  std::ifstream in(std::string(MRS_SOURCE_DIR) + "/config/robots/mrs_arm_gripper_s.urdf");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string urdf = ss.str();
  // The tool hangs from nothing: no chain from base_link to tool0.
  replace(urdf, "<parent link=\"link_6\"/>", "<parent link=\"flange_of_nothing\"/>");
  const auto urdf_path = write("broken_chain.urdf", urdf);
  auto text = shipped_text();
  replace(text, std::string(MRS_SOURCE_DIR) + "/config/robots/mrs_arm_gripper_s.urdf", urdf_path);
  const auto path = write("broken_chain.yaml", text);
  const auto out = run_mrs("check " + path);
  EXPECT_EQ(out.exit_code, 2) << out.out;
  EXPECT_NE(out.out.find(path + ":15:"), std::string::npos) << out.out;
  EXPECT_NE(out.out.find(urdf_path), std::string::npos) << out.out;
  EXPECT_EQ(out.out.find("AddressSanitizer"), std::string::npos) << out.out;
}

TEST(ScenarioCheckTest, BadNumbersAndUnits) {
  auto text = shipped_text();
  replace(text, "payload_kg: 10", "payload_kg: ten");
  replace(text, "size_m: [0.12, 0.12, 0.12]", "size_m: [0.12, 0.12]");
  replace(text, "time_s: 1.0,", "time_s: -1.0,");
  const auto path = write("numbers.yaml", text);
  const auto out = run_mrs("check " + path);
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.out.find("'payload_kg' must be a number (kg), not 'ten'"), std::string::npos)
      << out.out;
  EXPECT_NE(out.out.find("size_m must be a list of 3 numbers"), std::string::npos) << out.out;
  EXPECT_NE(out.out.find("time_s must be >= 0"), std::string::npos) << out.out;
}

}  // namespace
}  // namespace mrs::config
