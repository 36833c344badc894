// The case study with three `mrs robot` processes over a loopback that loses 5 % of UDP
// datagrams: DDS's reliable topics resend what was lost, and the outcome is the in-process
// run's. The kernel has no netem; the loss is an nftables input rule in a network namespace the
// test makes for itself (`numgen random mod 100 < 5 drop`), so nothing outside it is touched.
//
// The test runs itself again in a child process (the child makes the namespace before any DDS
// thread exists, and the drivers it starts inherit it) and waits for it. It needs root and nft;
// without them it skips, saying so.

#include <net/if.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "mrs/dds/cyclone_link.hpp"
#include "mrs/dds/driver.hpp"
#include "mrs/session/report.hpp"
#include "mrs/session/session.hpp"
#include "processes.hpp"
#include "same_run.hpp"
#include "support/case_study.hpp"

namespace mrs::session {
namespace {

constexpr const char* kInside = "MRS_LOSSY_NETNS";
constexpr int kLossPercent = 5;
constexpr int kCannot = 77;  // the child's exit code when the system allows no namespace

// Brings the namespace's loopback up (a new network namespace has it down).
bool loopback_up() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
  bool ok = ::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP | IFF_RUNNING);
  ok = ok && ::ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
  ::close(fd);
  return ok;
}

bool drop_udp_at_random(int percent) {
  FILE* nft = ::popen("nft -f -", "w");
  if (nft == nullptr) return false;
  std::fprintf(nft,
               "table inet mrs_loss {\n"
               "  chain input {\n"
               "    type filter hook input priority 0; policy accept;\n"
               "    meta l4proto udp numgen random mod 100 < %d counter drop\n"
               "  }\n"
               "}\n",
               percent);
  return ::pclose(nft) == 0;
}

/// The datagrams the rule has dropped so far (its counter), or -1.
long dropped() {
  FILE* nft = ::popen("nft list chain inet mrs_loss input", "r");
  if (nft == nullptr) return -1;
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, nft) != nullptr) out += buf;
  ::pclose(nft);
  const auto at = out.find("packets ");
  return at == std::string::npos ? -1 : std::atol(out.c_str() + at + 8);
}

TEST(DdsLossTest, TheCaseStudyOverALoopbackThatLosesFivePercentIsTheInProcessRun) {
  if (std::getenv(kInside) != nullptr) GTEST_SKIP() << "the child's own run";
  if (::geteuid() != 0) GTEST_SKIP() << "needs root for a network namespace of its own";
  if (std::system("command -v nft >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "needs nft (Debian package nftables; scripts/install-deps installs it)";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::setenv(kInside, "1", 1);
    const char* self = "/proc/self/exe";
    ::execl(self, self, "--gtest_filter=DdsLossTest.Inside*", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == kCannot)
    GTEST_SKIP() << "this system allows no network namespace (unshare(CLONE_NEWNET) failed)";
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the run in the lossy namespace failed (its output above)";
}

TEST(DdsLossTest, InsideTheLossyNamespace) {
  if (std::getenv(kInside) == nullptr) GTEST_SKIP() << "run by the test above, in its namespace";
  if (::unshare(CLONE_NEWNET) != 0) {
    std::printf("cannot make a network namespace: %s\n", std::strerror(errno));
    std::fflush(stdout);
    ::_exit(kCannot);
  }
  ASSERT_TRUE(loopback_up());
  ASSERT_TRUE(drop_udp_at_random(kLossPercent));

  const auto* scenario = &mrs::testing::case_study();
  const std::vector<std::string> robots = {"robot_1", "robot_2", "robot_3"};
  // A lease long enough that a resend under loss is not taken for a death.
  mrs::testing::DriverProcesses drivers(scenario->file, {"--lease-ms", "2000"});
  for (const auto& r : robots) ASSERT_TRUE(drivers.start(r));

  RunOptions local;
  local.threads = 2;
  const auto in_process = run(*scenario, local);
  ASSERT_TRUE(in_process) << in_process.error().message;

  RunOptions o;
  o.threads = 2;
  dds::CycloneOptions c;
  c.domain = drivers.domain();
  c.lease = std::chrono::milliseconds(2000);
  std::map<std::string, std::vector<std::string>> names;
  for (const auto& r : robots) names[r] = dds::joint_names(*scenario->robot_models.at(r));
  auto link = dds::make_session_link(c, robots, names);
  ASSERT_TRUE(link) << link.error().message;
  o.drivers = *link;
  o.remote_robots = {robots.begin(), robots.end()};
  o.driver_wait = std::chrono::seconds(60);
  const auto remote = run(*scenario, o);
  ASSERT_TRUE(remote) << remote.error().message;
  EXPECT_EQ(exit_code(*remote), 0) << summary_text(*remote);
  mrs::testing::expect_same_run(*in_process, *remote, "5 % of datagrams lost");
  // The rule did drop datagrams of the run, and the DDS sent them again.
  const long lost = dropped();
  EXPECT_GT(lost, 0);
  std::printf("datagrams dropped by the 5 %% rule: %ld\n", lost);
}

}  // namespace
}  // namespace mrs::session
