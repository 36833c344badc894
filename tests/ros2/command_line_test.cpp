// The command line of the cell for ROS 2 tools (docs/ros2.md): `--ros2` and `--record` of `run`
// and `serve` on the robots' `--domain`, and `mrs replay` with its listen address and speed;
// parsed, with nothing run.

#include "command_line.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace mrs::app {
namespace {

std::variant<CommandLine, int> parse(std::vector<const char*> args, std::string* err = nullptr) {
  args.insert(args.begin(), "mrs");
  std::ostringstream out, e;
  auto r = parse_command_line(static_cast<int>(args.size()), args.data(), out, e);
  if (err) *err = e.str();
  return r;
}

TEST(Ros2CommandLineTest, RunAndServeTakeRos2AndRecordOnTheRobotsDomain) {
  auto r = parse({"run", "--ros2", "--record", "bags/a", "--domain", "7"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(r));
  const auto& run = std::get<CommandLine>(r).run;
  EXPECT_TRUE(run.ros2.publish);
  EXPECT_EQ(run.ros2.record, "bags/a");
  EXPECT_EQ(run.robots.domain, 7U);
  auto s = parse({"serve", "--record", "bags/b"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(s));
  const auto& serve = std::get<CommandLine>(s).serve;
  EXPECT_FALSE(serve.ros2.publish);
  EXPECT_EQ(serve.ros2.record, "bags/b");
  EXPECT_TRUE(serve.ros2.any());
  auto none = parse({"run"});
  EXPECT_FALSE(std::get<CommandLine>(none).run.ros2.any());
}

TEST(Ros2CommandLineTest, ReplayTakesTheBagItsListenAddressAndSpeed) {
  auto r = parse({"replay", "bags/a", "--listen", ":0", "--speed", "5"});
  ASSERT_TRUE(std::holds_alternative<CommandLine>(r));
  const auto& cl = std::get<CommandLine>(r);
  EXPECT_EQ(cl.command, CommandLine::Command::kReplay);
  EXPECT_EQ(cl.replay.dir, "bags/a");
  EXPECT_EQ(cl.replay.host, "127.0.0.1");
  EXPECT_EQ(cl.replay.port, 0);
  EXPECT_EQ(cl.replay.speed, 5.0);
  auto d = parse({"replay", "x"});
  EXPECT_EQ(std::get<CommandLine>(d).replay.port, 8080);
  EXPECT_EQ(std::get<CommandLine>(d).replay.speed, 1.0);
  // Usage errors: no bag, a listen address that is none, a speed out of range.
  EXPECT_EQ(std::get<int>(parse({"replay"})), kExitBadInput);
  std::string err;
  EXPECT_EQ(std::get<int>(parse({"replay", "x", "--listen", "nowhere"}, &err)), kExitBadInput);
  EXPECT_NE(err.find("--listen wants HOST:PORT"), std::string::npos) << err;
  EXPECT_EQ(std::get<int>(parse({"replay", "x", "--speed", "0"})), kExitBadInput);
}

}  // namespace
}  // namespace mrs::app
