// `mrs run --operator jsonl`: a live session driven through pipes, as a program or a person at
// a terminal would drive it (docs/operator-protocol.md).

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"

namespace mrs::testing {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// The case study as an operator does it live: the composite is moved once it exists.
const std::vector<std::string> kCaseStudy = {
    R"({"type":"hello","v":1,"operator":"operator_1","ref":"h"})",
    R"({"type":"select","object":"metal_part_1"})",
    R"({"type":"drag","object":"metal_part_1","to":"welding_location","offset_m":[0.08,0,0]})",
    R"({"type":"release","object":"metal_part_1","ref":"r1"})",
    R"({"type":"select","object":"metal_part_2"})",
    R"({"type":"drag","object":"metal_part_2","to":"welding_location","offset_m":[-0.08,0,0]})",
    R"({"type":"release","object":"metal_part_2"})",
};
const std::vector<std::string> kToPallet = {
    R"({"type":"select","object":"metal_part_1+metal_part_2"})",
    R"({"type":"drag","object":"metal_part_1+metal_part_2","to":"pallet_top"})",
    R"({"type":"release","object":"metal_part_1+metal_part_2"})",
};

/// Twenty lines a session must refuse, one error each, and survive.
std::vector<std::string> hostile() {
  return {
      "not json at all",
      R"({"type":)",
      "[]",
      R"("just a string")",
      "{}",
      R"({"type":42})",
      R"({"type":"teleport","object":"metal_part_1"})",
      R"({"type":"select"})",
      R"({"type":"select","object":7})",
      R"({"type":"select","object":"metal_part_1","extra":true})",
      R"({"type":"drag","object":"metal_part_1","to":"welding_location","position":[0,0,0]})",
      R"({"type":"drag","object":"metal_part_1","position":[1,"x",0]})",
      R"({"type":"drag","object":"metal_part_1","position":[1e300,0,0]})",
      R"({"type":"retry","request":0})",
      R"({"type":"retry","request":99,"ref":"stale"})",
      R"({"type":"hello","v":2})",
      R"({"type":"select","object":")" + std::string(300, 'x') + R"("})",
      R"({"type":"select","object":")" + std::string(70000, 'y') + R"("})",  // over the limit
      R"({"type":"robot_available","robot":"robot_9","ref":"r9"})",
      "{\"type\":\"select\",\"object\":\"\xff\xfe\"}",  // not UTF-8
  };
}

std::vector<json> parse_lines(const std::string& out) {
  std::vector<json> msgs;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    auto j = json::parse(line, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << "not JSON on standard output: " << line.substr(0, 200);
    if (!j.is_discarded()) msgs.push_back(std::move(j));
  }
  return msgs;
}

std::size_t count(const std::vector<json>& msgs, const std::string& type) {
  return static_cast<std::size_t>(std::count_if(
      msgs.begin(), msgs.end(), [&](const json& j) { return j.value("type", "") == type; }));
}

struct Replay {
  int exit_code;
  std::vector<json> messages;
  json report;
};

/// Pipes `lines` into a deterministic session (each message is taken once the cell is idle,
/// so the replay is the same every time).
Replay replay(const std::vector<std::string>& lines, const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("mrs_jsonl_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto input = (dir / (name + ".jsonl")).string();
  const auto report = (dir / (name + ".json")).string();
  {
    std::ofstream f(input);
    for (const auto& l : lines) f << l << "\n";
  }
  const auto r = run_command("(cat " + shell_quoted(input) + " | " + MRS_CLI +
                             " run --operator jsonl --deterministic -q --report " +
                             shell_quoted(report) + " 2>/dev/null)");
  Replay out{r.exit_code, parse_lines(r.out), json()};
  std::ifstream rep(report);
  if (rep) out.report = json::parse(rep, nullptr, false);
  return out;
}

TEST(OperatorJsonlTest, TheCaseStudyLiveAndTwentyHostileLinesEachRefused) {
  std::vector<std::string> plain = kCaseStudy;
  plain.insert(plain.end(), kToPallet.begin(), kToPallet.end());
  const auto clean = replay(plain, "clean");
  ASSERT_EQ(clean.exit_code, 0);
  ASSERT_FALSE(clean.messages.empty());
  const auto& welcome = clean.messages.front();
  EXPECT_EQ(welcome["type"], "welcome");
  EXPECT_EQ(welcome["ref"], "h");
  EXPECT_EQ(welcome["robots"].size(), 3u);
  EXPECT_EQ(welcome["objects"].size(), 4u);
  EXPECT_EQ(count(clean.messages, "error"), 0u);
  EXPECT_EQ(count(clean.messages, "plan"), 2u);
  EXPECT_EQ(count(clean.messages, "execution"), 2u);
  EXPECT_GT(count(clean.messages, "step"), 30u);
  EXPECT_EQ(clean.messages.back()["type"], "end");
  EXPECT_EQ(clean.messages.back()["exit_code"], 0);
  EXPECT_EQ(clean.report["execution"]["objects"]["metal_part_1+metal_part_2"]["state"],
            "on pallet_top");

  // The same session with the hostile lines spread through it.
  const auto bad = hostile();
  ASSERT_EQ(bad.size(), 20u);
  std::vector<std::string> mixed;
  std::size_t b = 0;
  for (std::size_t i = 0; i < plain.size(); ++i) {
    mixed.push_back(plain[i]);
    for (int k = 0; k < 2 && b < bad.size(); ++k) mixed.push_back(bad[b++]);
  }
  while (b < bad.size()) mixed.insert(mixed.end() - 1, bad[b++]);
  const auto hit = replay(mixed, "hostile");
  EXPECT_EQ(hit.exit_code, 0);
  EXPECT_EQ(count(hit.messages, "error"), 20u);
  // Each error names what was wrong; parse errors say where.
  std::size_t with_line = 0;
  for (const auto& m : hit.messages) {
    if (m.value("type", "") != "error") continue;
    EXPECT_FALSE(m.value("error", "").empty()) << m.dump();
    if (m.contains("line")) ++with_line;
  }
  EXPECT_EQ(with_line, 18u);  // the two the session refused (not the parser) carry their ref
  EXPECT_EQ(hit.messages.back()["operator_errors"], 20);
  // Nothing else changed: the same plans, executions and final state as without them.
  for (const char* key : {"deduced_tasks", "plans", "execution", "requests", "balance"}) {
    EXPECT_EQ(hit.report[key], clean.report[key]) << key;
  }
}

/// A child process with its standard input and output on pipes.
class Child {
 public:
  explicit Child(const std::vector<std::string>& argv) {
    int in[2], out[2];
    EXPECT_EQ(::pipe(in), 0);
    EXPECT_EQ(::pipe(out), 0);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(in[0], 0);
      ::dup2(out[1], 1);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 2);
      ::close(in[1]);
      ::close(out[0]);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    to_ = in[1];
    from_ = out[0];
  }
  ~Child() {
    if (to_ >= 0) ::close(to_);
    if (from_ >= 0) ::close(from_);
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  void send(const std::string& line) {
    const std::string l = line + "\n";
    ASSERT_EQ(::write(to_, l.data(), l.size()), static_cast<ssize_t>(l.size()));
  }
  void close_input() {
    ::close(to_);
    to_ = -1;
  }
  /// The next message, or a null json once the output ended or nothing came for `wait`.
  json next(std::chrono::seconds wait = std::chrono::seconds(300)) {
    for (;;) {
      if (auto nl = buf_.find('\n'); nl != std::string::npos) {
        auto j = json::parse(buf_.substr(0, nl), nullptr, false);
        buf_.erase(0, nl + 1);
        if (!j.is_discarded()) return j;
        continue;
      }
      pollfd p{from_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(wait.count() * 1000)) <= 0) return json();
      char chunk[4096];
      const auto n = ::read(from_, chunk, sizeof chunk);
      if (n <= 0) return json();
      buf_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  /// Reads until a message for which `want` holds (true), or the output ends (false).
  template <typename F>
  bool until(F want, std::vector<json>* seen = nullptr) {
    for (json j; !(j = next()).is_null();) {
      if (seen) seen->push_back(j);
      if (want(j)) return true;
    }
    return false;
  }
  int wait() {
    int status = 0;
    ::waitpid(pid_, &status, 0);
    reaped_ = true;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  void signal(int sig) { ::kill(pid_, sig); }
  /// Reads output until a line containing `text` (true), or the output ends (false).
  bool until_text(const std::string& text) {
    for (;;) {
      if (buf_.find(text) != std::string::npos) return true;
      pollfd p{from_, POLLIN, 0};
      if (::poll(&p, 1, 300'000) <= 0) return false;
      char chunk[4096];
      const auto n = ::read(from_, chunk, sizeof chunk);
      if (n <= 0) return false;
      buf_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  /// The exit code once the process has ended, reading (and dropping) its output meanwhile; -2
  /// if it is still running after `guard` (a hang: the test fails rather than waits forever).
  int wait_for(std::chrono::seconds guard) {
    const auto until = std::chrono::steady_clock::now() + guard;
    while (std::chrono::steady_clock::now() < until) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      pollfd p{from_, POLLIN, 0};
      if (::poll(&p, 1, 50) > 0) {
        char chunk[4096];
        if (::read(from_, chunk, sizeof chunk) > 0) continue;
      }
    }
    return -2;
  }

 private:
  pid_t pid_ = -1;
  int to_ = -1, from_ = -1;
  std::string buf_;
  bool reaped_ = false;
};

// A page that joins late is told the cell as it is now: a robot the operator took out is
// unavailable in its welcome (and in a scene), not as the scenario listed it.
TEST(OperatorJsonlTest, AWelcomeShowsTheRobotsAvailabilityNow) {
  const auto r = replay({R"({"type":"hello","v":1,"operator":"operator_1","ref":"h1"})",
                         R"({"type":"robot_available","robot":"robot_2","available":false})",
                         R"({"type":"hello","v":1,"operator":"operator_2","ref":"h2"})",
                         R"({"type":"state","ref":"s"})"},
                        "availability");
  auto available = [](const json& scene, const std::string& robot) {
    for (const auto& x : scene["robots"]) {
      if (x["id"] == robot) return x["available"].get<bool>();
    }
    ADD_FAILURE() << robot << " is not in " << scene.dump();
    return true;
  };
  std::vector<json> scenes;
  for (const auto& m : r.messages) {
    if (m.value("type", "") == "welcome" || m.value("type", "") == "scene") scenes.push_back(m);
  }
  ASSERT_EQ(scenes.size(), 3u);
  EXPECT_TRUE(available(scenes[0], "robot_2"));
  EXPECT_FALSE(available(scenes[1], "robot_2")) << "the second welcome";
  EXPECT_FALSE(available(scenes[2], "robot_2")) << "the scene";
  EXPECT_TRUE(available(scenes[2], "robot_1"));
}

TEST(OperatorJsonlTest, AProgramDrivesALiveSessionOnTheThreadPool) {
  // As a client program would: it waits for the weld to be executed before it moves the
  // composite, then closes its input; the session finishes the work in hand and exits.
  Child mrs({MRS_CLI, "run", "--operator", "jsonl", "--unpaced", "-q"});
  for (const auto& l : kCaseStudy) mrs.send(l);
  std::vector<json> seen;
  ASSERT_TRUE(mrs.until(
      [](const json& j) { return j.value("type", "") == "execution" && j.value("task", 0) == 1; },
      &seen));
  EXPECT_TRUE(seen.back()["ok"].get<bool>()) << seen.back().dump();
  ASSERT_EQ(seen.back()["composites"].size(), 1u);
  EXPECT_EQ(seen.back()["composites"][0]["id"], "metal_part_1+metal_part_2");
  for (const auto& l : kToPallet) mrs.send(l);
  mrs.send(R"({"type":"state","ref":"s"})");
  mrs.close_input();
  json end;
  ASSERT_TRUE(mrs.until(
      [&](const json& j) {
        if (j.value("type", "") == "end") end = j;
        return !end.is_null();
      },
      &seen));
  EXPECT_EQ(end["exit_code"], 0);
  EXPECT_EQ(end["tasks_done"], 2);
  EXPECT_EQ(end["operator_errors"], 0);
  EXPECT_EQ(mrs.wait(), 0);
  const auto scene = std::find_if(seen.begin(), seen.end(),
                                  [](const json& j) { return j.value("type", "") == "scene"; });
  ASSERT_NE(scene, seen.end());
  EXPECT_EQ((*scene)["ref"], "s");
}

json read_json(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in, nullptr, false);
}

// Ctrl-C in each state ends the process, with its report. The stop gives the work in hand
// RunOptions::stop_grace (2 s) and then stops where it is; the guard below only catches a hang.
struct Stopped {
  int exit_code;
  json report;
  double wall_s;
};
Stopped interrupt_in(const std::vector<std::string>& lines,
                     const std::function<bool(const json&)>& state,
                     const std::vector<std::string>& extra = {}) {
  const auto report =
      std::filesystem::temp_directory_path() / ("mrs_stop_" + std::to_string(::getpid()) + ".json");
  std::vector<std::string> argv{MRS_CLI, "run",      "--operator",   "jsonl",
                                "-q",    "--report", report.string()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  Child mrs(argv);
  for (const auto& l : lines) mrs.send(l);
  if (!mrs.until(state)) {
    ADD_FAILURE() << "the session never got to the state";
    return {-1, json(), 0};
  }
  const auto t0 = std::chrono::steady_clock::now();
  mrs.signal(SIGINT);
  Stopped out{mrs.wait_for(std::chrono::seconds(60)), json(), 0};
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "ended " << out.wall_s << " s after Ctrl-C, exit " << out.exit_code << "\n";
  out.report = read_json(report.string());
  std::filesystem::remove(report);
  return out;
}

bool type_is(const json& j, const char* type) { return j.value("type", "") == type; }

TEST(OperatorJsonlTest, CtrlCWhileTheRobotsWeldStopsWithTheReport) {
  // Paced to the wall clock: the weld takes about 10 s; Ctrl-C once its first step ran.
  const auto r = interrupt_in(kCaseStudy, [](const json& j) { return type_is(j, "step"); });
  EXPECT_EQ(r.exit_code, 130);
  ASSERT_TRUE(r.report.is_object());
  EXPECT_TRUE(r.report["stopped"].get<bool>());
  EXPECT_EQ(r.report["balance"]["tasks_stopped"], 1);
  EXPECT_EQ(r.report["balance"]["tasks_unaccounted"], 0);
}

TEST(OperatorJsonlTest, CtrlCWithARequestOpenEndsWithTheReport) {
  // metal_part_2 2.5 cm from aligned: the weld's request opens, and the operator stops.
  auto lines = kCaseStudy;
  for (auto& l : lines) {
    const auto at = l.find("[-0.08,0,0]");
    if (at != std::string::npos) l.replace(at, 11, "[-0.055,0,0]");
  }
  const auto r = interrupt_in(lines, [](const json& j) { return type_is(j, "request_opened"); });
  EXPECT_EQ(r.exit_code, 4);  // the task waits on the operator: nothing was cut short
  ASSERT_TRUE(r.report.is_object());
  EXPECT_FALSE(r.report["stopped"].get<bool>());
  EXPECT_EQ(r.report["balance"]["tasks_needing_operator"], 1);
  EXPECT_EQ(r.report["balance"]["requests_open"], 1);
}

TEST(OperatorJsonlTest, CtrlCWhileAPlanAwaitsApprovalEndsWithTheReport) {
  const auto r = interrupt_in(
      kCaseStudy, [](const json& j) { return type_is(j, "request_opened"); }, {"--approve"});
  EXPECT_EQ(r.exit_code, 4);
  ASSERT_TRUE(r.report.is_object());
  EXPECT_EQ(r.report["balance"]["tasks_needing_operator"], 1);
}

TEST(OperatorJsonlTest, CtrlCEndsMrsServeWithItsReport) {
  // A forked `mrs serve` on a free loopback port; once it prints its address, Ctrl-C.
  const auto report = std::filesystem::temp_directory_path() /
                      ("mrs_serve_stop_" + std::to_string(::getpid()) + ".json");
  Child serve({MRS_CLI, "serve", "--listen", "127.0.0.1:0", "-q", "--report", report.string()});
  ASSERT_TRUE(serve.until_text("Open this address"));
  serve.signal(SIGINT);
  EXPECT_EQ(serve.wait_for(std::chrono::seconds(60)), 0);  // nothing was under way
  const auto j = read_json(report.string());
  ASSERT_TRUE(j.is_object()) << "no report at " << report;
  EXPECT_FALSE(j["stopped"].get<bool>());
  EXPECT_TRUE(j.contains("serve"));
  std::filesystem::remove(report);
}

}  // namespace
}  // namespace mrs::testing
