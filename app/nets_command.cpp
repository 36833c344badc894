#include "nets_command.hpp"

#include <fmt/format.h>

#include <malloc.h>

#include <fstream>
#include <iostream>

#include "mrs/deduction/deadlock.hpp"
#include "mrs/deduction/dot.hpp"
#include "mrs/deduction/net_report.hpp"
#include "mrs/deduction/pnml.hpp"
#include "mrs/deduction/reachability.hpp"
#include "mrs/deduction/task_net_yaml.hpp"

namespace mrs::app {
namespace {

struct LoadedNet {
  deduction::PtNet net;
  std::optional<deduction::TaskNet> task_net;  // when the file is a YAML task net
};

bool is_yaml(const std::string& path) { return path.ends_with(".yaml") || path.ends_with(".yml"); }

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

}  // namespace

int nets_check(const NetsCheckArgs& args) {
  auto loaded = load(args.file);
  if (!loaded) return kExitBadInput;
  // Reading a large PNML file leaves megabytes of freed heap (NeoElection-PT-3's 960 KB: about
  // 5 MiB) that the exploration's tables, mapped on their own, never reuse: give it back first.
  malloc_trim(0);
  if (args.deadlock) {
    const auto report = deduction::find_deadlock(loaded->net, {.max_states = args.max_states});
    if (args.json) {
      std::cout << deduction::deadlock_json(loaded->net, report).dump(2) << '\n';
    } else {
      std::cout << deduction::deadlock_text(loaded->net, report);
    }
    return 0;
  }
  const auto report = deduction::analyse_reachability(
      loaded->net, {.max_states = args.max_states, .threads = args.threads});
  std::optional<deduction::TaskNetReport> task;
  if (loaded->task_net) task = deduction::analyse_task_net(*loaded->task_net, loaded->net, report);
  if (args.json) {
    auto j = deduction::reachability_json(loaded->net, report);
    if (task) j["task_net"] = deduction::task_net_json(*task);
    std::cout << j.dump(2) << '\n';
  } else {
    std::cout << deduction::reachability_text(loaded->net, report);
    if (task) std::cout << deduction::task_net_text(*task);
  }
  return 0;
}

int nets_export(const NetsExportArgs& args) {
  auto loaded = load(args.file);
  if (!loaded) return kExitBadInput;
  std::string text;
  if (args.to == "pnml") {
    text = deduction::write_pnml(loaded->net);
  } else {
    text = loaded->task_net ? deduction::task_net_dot(*loaded->task_net)
                            : deduction::pt_net_dot(loaded->net);
  }
  if (args.output.empty() || args.output == "-") {
    std::cout << text;
    return 0;
  }
  std::ofstream out(args.output, std::ios::binary);
  if (!out || !(out << text)) {
    std::cerr << args.output << ": cannot write the file\n";
    return kExitBadInput;
  }
  std::cerr << "wrote " << args.output << '\n';
  return 0;
}

}  // namespace mrs::app
