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

inline CommandOutput run_mrs(const std::string& args) {
  const std::string cmd = std::string(MRS_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (const auto n = fread(buf.data(), 1, buf.size(), pipe)) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace mrs::testing
