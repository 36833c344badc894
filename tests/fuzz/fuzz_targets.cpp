// The loaders that the fuzz targets and the fuzz regression test run (fuzz_targets.hpp).
#include "fuzz_targets.hpp"

#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "command_line.hpp"
#include "mrs/config/scenario.hpp"
#include "mrs/deduction/pnml.hpp"
#include "mrs/deduction/task_net_yaml.hpp"
#include "mrs/planner/pattern.hpp"
#include "mrs/session/jsonl.hpp"
#include "mrs/sim/robot_model.hpp"

namespace mrs::fuzz {
namespace {

/// A scenario file; the names it gives (robots, nets, patterns) resolve against the shipped
/// config folder, as a user's scenario next to the shipped ones would.
void scenario(std::string_view text) {
  (void)config::parse_scenario(std::string(text), "fuzz.yaml",
                               std::string(MRS_SOURCE_DIR) + "/config/scenarios");
}

void task_net(std::string_view text) {
  if (auto net = deduction::load_task_net(std::string(text), "fuzz.yaml")) (void)net->compile();
}

/// An action pattern, and after a line "%%" a dispatch file naming it (else an empty dispatch).
void pattern(std::string_view text) {
  std::string pattern_text(text);
  std::string dispatch_text = "dispatch: []\n";
  if (const auto split = pattern_text.find("\n%%\n"); split != std::string::npos) {
    dispatch_text = pattern_text.substr(split + 4);
    pattern_text.resize(split);
  }
  (void)planner::PatternSet::parse({{"fuzz_pattern.yaml", pattern_text}},
                                   {"fuzz_dispatch.yaml", dispatch_text});
}

void pnml(std::string_view text) {
  if (auto net = deduction::read_pnml(std::string(text), "fuzz.pnml")) {
    (void)deduction::write_pnml(*net);
    (void)deduction::TaskNet::from_pt_net(*net);
  }
}

void urdf(std::string_view text) {
  if (auto robot = sim::RobotModel::parse(std::string(text), "fuzz.urdf")) {
    // Forward kinematics at the zero configuration of whatever chain was accepted.
    (void)robot->forward(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot->dof())));
  }
}

/// The arguments of `mrs`, one per line (at most 64).
void command_line(std::string_view text) {
  std::vector<std::string> args{"mrs"};
  std::string current;
  for (const char c : text) {
    if (c == '\n') {
      args.push_back(current);
      current.clear();
      if (args.size() > 64) break;
    } else {
      current += c;
    }
  }
  if (!current.empty() && args.size() <= 64) args.push_back(current);
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  (void)app::parse_command_line(static_cast<int>(argv.size()), argv.data(), out, err);
}

/// A live operator's input: JSON Lines, each line a message of the operator protocol, read as
/// `mrs run --operator jsonl` reads standard input.
void operator_lines(std::string_view text) {
  std::istringstream in{std::string(text)};
  session::JsonlSource source(in);
  while (auto item = source.next()) {
    if (item->message) continue;
    (void)session::error_message(*item->error, item->line).dump();
  }
}

}  // namespace

void run(Target t, std::string_view input) {
  switch (t) {
    case Target::kScenario:
      return scenario(input);
    case Target::kTaskNet:
      return task_net(input);
    case Target::kPattern:
      return pattern(input);
    case Target::kPnml:
      return pnml(input);
    case Target::kUrdf:
      return urdf(input);
    case Target::kCommandLine:
      return command_line(input);
    case Target::kOperator:
      return operator_lines(input);
  }
}

}  // namespace mrs::fuzz
