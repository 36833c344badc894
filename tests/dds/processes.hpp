#pragma once

// `mrs robot` driver processes for a test: on a DDS domain of the test's own (one whose
// discovery port on loopback is free), with the project's loopback configuration; stopped when
// the test ends.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

extern char** environ;  // NOLINT: POSIX

namespace mrs::testing {

/// Whether UDP port `port` on 127.0.0.1 can be bound now.
inline bool udp_port_free(int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

/// Points Cyclone DDS at config/dds/loopback.xml (for this process and the drivers it starts)
/// and picks a domain id whose ports (7400 + 250 d, unicast discovery from + 10) are free.
inline std::uint32_t loopback_domain() {
  ::setenv("CYCLONEDDS_URI", "file://" MRS_SOURCE_DIR "/config/dds/loopback.xml", 1);
  const auto start = static_cast<std::uint32_t>(::getpid()) % 200;
  for (std::uint32_t i = 0; i < 200; ++i) {
    const std::uint32_t d = 1 + (start + i) % 200;
    const int base = 7400 + 250 * static_cast<int>(d);
    if (udp_port_free(base) && udp_port_free(base + 10) && udp_port_free(base + 11)) return d;
  }
  return 1 + start;
}

/// Ends process `pid` at once (SIGKILL: no goodbye on the network) and reaps it.
inline void kill_now(pid_t pid) {
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
}

/// SIGTERM, and SIGKILL if it has not ended within 5 s.
inline void stop(pid_t pid) {
  ::kill(pid, SIGTERM);
  for (int i = 0; i < 100; ++i) {
    if (::waitpid(pid, nullptr, WNOHANG) != 0) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill_now(pid);
}

/// Starts `args` (args[0] the program) as a process; 0 if it could not be started.
inline pid_t spawn(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (::posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return 0;
  return pid;
}

/// Processes known by name (a robot's id), each stopped when this ends.
class NamedProcesses {
 public:
  NamedProcesses() = default;
  ~NamedProcesses() {
    std::lock_guard lock(mu_);
    for (auto& [name, pid] : pids_) stop(pid);
  }
  NamedProcesses(const NamedProcesses&) = delete;
  NamedProcesses& operator=(const NamedProcesses&) = delete;

  /// Starts `args` as `name`'s process (again); false if it could not be started.
  bool start(const std::string& name, std::vector<std::string> args) {
    const pid_t pid = spawn(std::move(args));
    if (pid == 0) return false;
    std::lock_guard lock(mu_);
    pids_[name] = pid;
    return true;
  }
  /// Kills `name`'s process at once (SIGKILL: no goodbye on the network).
  void kill(const std::string& name) {
    std::lock_guard lock(mu_);
    auto it = pids_.find(name);
    if (it == pids_.end()) return;
    kill_now(it->second);
    pids_.erase(it);
  }
  [[nodiscard]] bool running(const std::string& name) {
    std::lock_guard lock(mu_);
    auto it = pids_.find(name);
    return it != pids_.end() && ::waitpid(it->second, nullptr, WNOHANG) == 0;
  }

 private:
  std::mutex mu_;
  std::map<std::string, pid_t> pids_;
};

/// `mrs robot` driver processes, one per robot, on a DDS domain of their own.
class DriverProcesses {
 public:
  explicit DriverProcesses(std::string scenario, std::vector<std::string> extra = {})
      : scenario_(std::move(scenario)), extra_(std::move(extra)), domain_(loopback_domain()) {}

  [[nodiscard]] std::uint32_t domain() const { return domain_; }

  /// Starts `robot`'s driver (again); false if it could not be started.
  bool start(const std::string& robot) {
    std::vector<std::string> args = {
        MRS_CLI, "robot", scenario_, "--robot", robot, "--domain", std::to_string(domain_), "-q"};
    args.insert(args.end(), extra_.begin(), extra_.end());
    return processes_.start(robot, std::move(args));
  }
  /// Kills `robot`'s driver at once (SIGKILL: no goodbye on the network).
  void kill(const std::string& robot) { processes_.kill(robot); }
  [[nodiscard]] bool running(const std::string& robot) { return processes_.running(robot); }

 private:
  std::string scenario_;
  std::vector<std::string> extra_;
  std::uint32_t domain_;
  NamedProcesses processes_;
};

}  // namespace mrs::testing
