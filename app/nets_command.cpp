#include "nets_command.hpp"

#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <thread>

#include "mrs/deduction/dot.hpp"
#include "mrs/deduction/net_report.hpp"
#include "mrs/deduction/pnml.hpp"
#include "mrs/deduction/reachability.hpp"
#include "mrs/deduction/task_net_yaml.hpp"

namespace mrs::app {
namespace {

constexpr int kExitBadInput = 2;

struct LoadedNet {
  deduction::PtNet net;
  std::optional<deduction::TaskNet> task_net;  // when the file is a YAML task net
};

bool is_yaml(const std::string& path) {
  return path.ends_with(".yaml") || path.ends_with(".yml");
}

std::optional<LoadedNet> load(const std::string& path) {
  if (is_yaml(path)) {
    auto tn = deduction::load_task_net_file(path);
    if (!tn) {
      std::cerr << tn.error().to_string();
      return std::nullopt;
    }
    LoadedNet out{tn->compile(), std::move(*tn)};
    return out;
  }
  auto net = deduction::read_pnml_file(path);
  if (!net) {
    std::cerr << net.error().to_string();
    return std::nullopt;
  }
  LoadedNet out{std::move(*net), std::nullopt};
  // A PNML file may carry a task net in its toolspecific elements.
  if (auto tn = deduction::TaskNet::from_pt_net(out.net); tn) out.task_net = std::move(*tn);
  return out;
}

struct CheckOptions {
  std::string file;
  bool json = false;
  std::uint64_t max_states = deduction::ReachabilityOptions{}.max_states;
  unsigned threads = std::max(1U, std::thread::hardware_concurrency());
};

int check(const CheckOptions& o) {
  auto loaded = load(o.file);
  if (!loaded) return kExitBadInput;
  const auto report = deduction::analyse_reachability(
      loaded->net, {.max_states = o.max_states, .threads = o.threads});
  std::optional<deduction::TaskNetReport> task;
  if (loaded->task_net) task = deduction::analyse_task_net(*loaded->task_net, loaded->net, report);
  if (o.json) {
    auto j = deduction::reachability_json(loaded->net, report);
    if (task) j["task_net"] = deduction::task_net_json(*task);
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << deduction::reachability_text(loaded->net, report);
    if (task) std::cout << deduction::task_net_text(*task);
  }
  return 0;
}

struct ExportOptions {
  std::string file;
  std::string to;
  std::string output;
};

int export_net(const ExportOptions& o) {
  auto loaded = load(o.file);
  if (!loaded) return kExitBadInput;
  std::string text;
  if (o.to == "pnml") {
    text = deduction::write_pnml(loaded->net);
  } else {
    text = loaded->task_net ? deduction::task_net_dot(*loaded->task_net)
                            : deduction::pt_net_dot(loaded->net);
  }
  if (o.output.empty() || o.output == "-") {
    std::cout << text;
    return 0;
  }
  std::ofstream out(o.output, std::ios::binary);
  if (!out || !(out << text)) {
    std::cerr << o.output << ": cannot write the file\n";
    return kExitBadInput;
  }
  std::cerr << "wrote " << o.output << '\n';
  return 0;
}

}  // namespace

void add_nets_commands(CLI::App& app, int& exit_code) {
  auto* nets = app.add_subcommand("nets", "Check and convert Petri nets (task nets and P/T nets)");
  nets->require_subcommand(1);

  auto check_opts = std::make_shared<CheckOptions>();
  auto* c = nets->add_subcommand(
      "check",
      "Explore the reachability graph of a net (PNML, or a YAML task net) and report states, "
      "edges, bounds, deadlocks, dead transitions, liveness and one-safety; for task nets also "
      "nondeterminism and unreachable states");
  c->add_option("file", check_opts->file, "Net file: .pnml, or .yaml/.yml task net")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_flag("--json", check_opts->json, "Print a JSON object instead of the text report");
  c->add_option("--max-states", check_opts->max_states,
                "Stop exploring after this many markings, at most 2^31 (the report then says it "
                "is incomplete)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 31));
  c->add_option("--threads", check_opts->threads,
                "Threads exploring the reachability graph (the answer does not depend on it)")
      ->capture_default_str()
      ->check(CLI::Range(1U, 64U));
  c->callback([check_opts, &exit_code] { exit_code = check(*check_opts); });

  auto export_opts = std::make_shared<ExportOptions>();
  auto* e = nets->add_subcommand("export", "Convert a net to strict standard PNML or Graphviz DOT");
  e->add_option("file", export_opts->file, "Net file: .pnml, or .yaml/.yml task net")
      ->required()
      ->check(CLI::ExistingFile);
  e->add_option("--to", export_opts->to, "Output format")
      ->required()
      ->check(CLI::IsMember({"pnml", "dot"}));
  e->add_option("-o,--output", export_opts->output, "Output file (default: standard output)");
  e->callback([export_opts, &exit_code] { exit_code = export_net(*export_opts); });
}

}  // namespace mrs::app
