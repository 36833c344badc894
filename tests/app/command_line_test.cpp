// The command line's parser on its own: what each invocation becomes, and the exit codes of
// --help, --version and usage errors, with nothing run.

#include "command_line.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace mrs::app {
namespace {

struct Parsed {
  std::variant<CommandLine, int> result;
  std::string out, err;
};

Parsed parse(std::vector<const char*> args) {
  args.insert(args.begin(), "mrs");
  std::ostringstream out, err;
  auto r = parse_command_line(static_cast<int>(args.size()), args.data(), out, err);
  return {std::move(r), out.str(), err.str()};
}

int exit_code(const Parsed& p) {
  return std::holds_alternative<int>(p.result) ? std::get<int>(p.result) : -1;
}

TEST(CommandLineTest, NoSubcommandGivesTheHelpToPrint) {
  const auto p = parse({});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(p.result));
  const auto& cl = std::get<CommandLine>(p.result);
  EXPECT_EQ(cl.command, CommandLine::Command::kNone);
  EXPECT_NE(cl.help.find("Exit codes"), std::string::npos);
}

TEST(CommandLineTest, HelpAndVersionExitZeroAndUsageErrorsTwo) {
  EXPECT_EQ(exit_code(parse({"--help"})), kExitOk);
  const auto version = parse({"--version"});
  EXPECT_EQ(exit_code(version), kExitOk);
  EXPECT_NE(version.out.find("mrs "), std::string::npos);
  EXPECT_EQ(exit_code(parse({"nets"})), kExitBadInput);
  EXPECT_EQ(exit_code(parse({"frobnicate"})), kExitBadInput);
  EXPECT_EQ(exit_code(parse({"run", "--realtime", "--deterministic"})), kExitBadInput);
  EXPECT_EQ(exit_code(parse({"run", "--threads", "0"})), kExitBadInput);
  EXPECT_EQ(exit_code(parse({"generate", "--robots", "many"})), kExitBadInput);
}

TEST(CommandLineTest, ALiveOperatorsOptions) {
  const auto p =
      parse({"run", "--operator", "jsonl", "--unpaced", "--approve", "--max-attempts", "5"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(p.result)) << p.err;
  const auto& a = std::get<CommandLine>(p.result).run;
  EXPECT_EQ(a.operator_io, "jsonl");
  EXPECT_TRUE(a.unpaced);
  EXPECT_TRUE(a.approve);
  EXPECT_EQ(a.max_attempts, 5);
  EXPECT_EQ(exit_code(parse({"run", "--operator", "xml"})), kExitBadInput);
  EXPECT_EQ(exit_code(parse({"run", "--unpaced"})), kExitBadInput);  // only with --operator
  EXPECT_EQ(exit_code(parse({"run", "--max-attempts", "0"})), kExitBadInput);
  EXPECT_EQ(exit_code(parse({"run", "--operator", "jsonl", "--dry-run-alternatives"})),
            kExitBadInput);  // a dry run replays the script, not a live operator
  const auto dry = parse({"run", "--dry-run-alternatives"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(dry.result)) << dry.err;
  EXPECT_TRUE(std::get<CommandLine>(dry.result).run.dry_run_alternatives);
}

TEST(CommandLineTest, RunOptionsBecomeValues) {
  const auto p = parse({"run", "cell.yaml", "--deterministic", "--seed", "7", "--alternatives", "2",
                        "--inject-crash", "task_interpreter:3", "-q"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(p.result)) << p.err;
  const auto& cl = std::get<CommandLine>(p.result);
  EXPECT_EQ(cl.command, CommandLine::Command::kRun);
  EXPECT_EQ(cl.run.scenario, "cell.yaml");
  EXPECT_TRUE(cl.run.deterministic);
  EXPECT_EQ(cl.run.seed, std::optional<std::uint64_t>(7));
  EXPECT_EQ(cl.run.alternatives, 2);
  ASSERT_EQ(cl.run.crashes.size(), 1U);
  EXPECT_EQ(cl.run.crashes[0], (std::pair<std::string, std::uint64_t>{"task_interpreter", 3}));
  EXPECT_TRUE(cl.quiet);
}

TEST(CommandLineTest, ABadInjectCrashIsAUsageErrorWithItsForm) {
  for (const char* bad : {"x", ":3", "a:0", "a:", "a:3b"}) {
    const auto p = parse({"run", "--deterministic", "--inject-crash", bad});
    EXPECT_EQ(exit_code(p), kExitBadInput) << bad;
    EXPECT_NE(p.err.find("--inject-crash wants ACTOR:N"), std::string::npos)
        << bad << ": " << p.err;
  }
  EXPECT_EQ(exit_code(parse({"run", "--inject-crash", "a:3"})),
            kExitBadInput);  // needs --deterministic
}

TEST(CommandLineTest, ServeTakesWhereToListenAndTheToken) {
  const auto d = parse({"serve"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(d.result)) << d.err;
  const auto& def = std::get<CommandLine>(d.result);
  EXPECT_EQ(def.command, CommandLine::Command::kServe);
  EXPECT_EQ(def.serve.host, "127.0.0.1");
  EXPECT_EQ(def.serve.port, 8080);
  EXPECT_FALSE(def.serve.token) << "none given: a random one is made when it starts";
  const auto p = parse(
      {"serve", "cell.yaml", "--listen", "[::1]:0", "--token", "t0k", "--speed", "4", "--approve"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(p.result)) << p.err;
  const auto& cl = std::get<CommandLine>(p.result);
  EXPECT_EQ(cl.serve.scenario, "cell.yaml");
  EXPECT_EQ(cl.serve.host, "::1");
  EXPECT_EQ(cl.serve.port, 0);
  EXPECT_EQ(cl.serve.token.value_or(""), "t0k");
  EXPECT_DOUBLE_EQ(cl.serve.speed, 4.0);
  EXPECT_TRUE(cl.serve.approve);
  const auto any = parse({"serve", "--listen", ":9000"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(any.result));
  EXPECT_EQ(std::get<CommandLine>(any.result).serve.port, 9000);
  for (const char* bad : {"nonsense", "127.0.0.1:", "127.0.0.1:70000", "host:8x"}) {
    const auto b = parse({"serve", "--listen", bad});
    EXPECT_EQ(exit_code(b), kExitBadInput) << bad;
    EXPECT_NE(b.err.find("--listen wants HOST:PORT"), std::string::npos) << bad;
  }
  EXPECT_EQ(exit_code(parse({"serve", "--unpaced", "--speed", "2"})), kExitBadInput);
}

TEST(CommandLineTest, RobotsDrivenOverDdsAllOrSome) {
  const auto all = parse({"run", "--robots", "dds", "--domain", "7"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(all.result)) << all.err;
  const auto& a = std::get<CommandLine>(all.result).run.robots;
  EXPECT_TRUE(a.all_remote);
  EXPECT_TRUE(a.remote.empty());
  EXPECT_EQ(a.domain, 7u);
  EXPECT_EQ(a.lease_ms, 500);
  const auto some = parse({"serve", "--robots", "dds:robot_2,robot_3", "--lease-ms", "200"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(some.result)) << some.err;
  const auto& b = std::get<CommandLine>(some.result).serve.robots;
  EXPECT_FALSE(b.all_remote);
  EXPECT_EQ(b.remote, (std::vector<std::string>{"robot_2", "robot_3"}));
  EXPECT_EQ(b.lease_ms, 200);
  const auto local = parse({"run"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(local.result));
  EXPECT_EQ(std::get<CommandLine>(local.result).run.robots.mode, "sim");
  for (const char* bad : {"dds:", "dds:robot_1,,robot_2", "robots", "dds:robot_1,"}) {
    const auto p = parse({"run", "--robots", bad});
    EXPECT_EQ(exit_code(p), kExitBadInput) << bad;
    EXPECT_NE(p.err.find("--robots"), std::string::npos) << p.err;
  }
  EXPECT_EQ(exit_code(parse({"run", "--domain", "233"})), kExitBadInput);
}

TEST(CommandLineTest, ARobotsDriverNeedsItsRobot) {
  const auto p = parse({"robot", "--robot", "robot_2", "--domain", "3", "--rate", "50"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(p.result)) << p.err;
  const auto& cl = std::get<CommandLine>(p.result);
  EXPECT_EQ(cl.command, CommandLine::Command::kRobot);
  EXPECT_EQ(cl.robot.robot, "robot_2");
  EXPECT_EQ(cl.robot.domain, 3u);
  EXPECT_DOUBLE_EQ(cl.robot.rate_hz, 50);
  const auto missing = parse({"robot"});
  EXPECT_EQ(exit_code(missing), kExitBadInput);
  EXPECT_NE(missing.err.find("--robot"), std::string::npos) << missing.err;
}

TEST(CommandLineTest, RandomTokensAreUrlSafeAndFresh) {
  const auto a = random_token();
  const auto b = random_token();
  EXPECT_EQ(a.size(), 24U);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace mrs::app
