#pragma once

// Runs the `mrs` command line (the build's own, MRS_CLI) for tests of what a user sees.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace mrs::testing {

struct CommandOutput {
  int exit_code;
  std::string out;  // stdout and stderr
};

/// Runs `cmd` in a shell; its standard output and error together, and its exit code (-1 when
/// it did not exit normally or could not start).
inline CommandOutput run_command(const std::string& cmd) {
  FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return {-1, "cannot start: " + cmd};
  std::string out;
  std::array<char, 4096> buf{};
  while (const auto n = fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// Runs the build's own `mrs` with `args`.
inline CommandOutput run_mrs(const std::string& args) {
  return run_command(std::string(MRS_CLI) + " " + args);
}

/// `path` quoted for the shell.
inline std::string shell_quoted(const std::string& path) {
  std::string out = "'";
  for (const char c : path) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace mrs::testing
