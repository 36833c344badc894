#include "mrs/config/scenario.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>

#include "mrs/core/spelling.hpp"
#include "mrs/core/yaml_reader.hpp"
#include "mrs/deduction/task_net_yaml.hpp"

namespace mrs::config {
namespace {

namespace fs = std::filesystem;
using core::Failure;

class ScenarioReader {
 public:
  ScenarioReader(std::string file, std::string dir) : r_(std::move(file)), dir_(std::move(dir)) {}

  core::Result<Scenario, core::Diagnostics> read(const std::string& text) {
    auto doc = r_.parse(text);
    if (!doc) return Failure{std::move(r_.diagnostics())};
    const YAML::Node root = *doc;
    if (!root.IsMap()) {
      r_.diagnostics().add(r_.file(), 1, 1,
                           "a scenario file is a YAML mapping with scenario, robots, objects, "
                           "locations, task_nets, patterns and operator_script");
      return Failure{std::move(r_.diagnostics())};
    }
    r_.check_keys(root,
                  {"scenario", "description", "seed", "step_s", "robots", "objects", "locations",
                   "task_nets", "patterns", "operator_script", "faults"},
                  "a scenario");
    s_.file = r_.file();
    s_.name = r_.text(root, "scenario");
    s_.description = r_.text(root, "description", false);
    const double seed = r_.number(root, "seed", 1);
    if (seed < 0 || seed != static_cast<double>(static_cast<std::uint64_t>(seed))) {
      r_.error(root["seed"], "seed must be a whole number >= 0");
    }
    s_.seed = static_cast<std::uint64_t>(std::max(0.0, seed));
    s_.step_s = r_.number(root, "step_s", 0.001, "s");
    if (s_.step_s <= 0 || s_.step_s > 0.05)
      r_.error(root["step_s"], "step_s must be in (0, 0.05] s");
    each(root, "robots", [&](const YAML::Node& n) { robot(n); });
    each(root, "objects", [&](const YAML::Node& n) { object(n); });
    each(root, "locations", [&](const YAML::Node& n) { location(n); });
    task_nets(root);
    patterns(root);
    each(root, "operator_script", [&](const YAML::Node& n) {
      if (n.IsMap() && n["command"]) {
        command(n);
      } else {
        event(n);
      }
    });
    if (root["faults"]) each(root, "faults", [&](const YAML::Node& n) { fault(n); });
    std::stable_sort(s_.faults.begin(), s_.faults.end(),
                     [](const FaultEvent& a, const FaultEvent& b) { return a.time_s < b.time_s; });
    std::stable_sort(
        s_.script.begin(), s_.script.end(),
        [](const ScriptEvent& a, const ScriptEvent& b) { return a.time_s < b.time_s; });
    std::stable_sort(s_.commands.begin(), s_.commands.end(),
                     [](const ScriptCommand& a, const ScriptCommand& b) {
                       return a.time_s.value_or(INFINITY) < b.time_s.value_or(INFINITY);
                     });
    if (!r_.ok()) return Failure{std::move(r_.diagnostics())};
    return std::move(s_);
  }

 private:
  template <typename F>
  void each(const YAML::Node& root, const char* key, F f) {
    const auto n = root[key];
    if (!n) {
      r_.error(root, std::string("'") + key + "' is missing");
      return;
    }
    if (!n.IsSequence()) {
      r_.error(n, std::string("'") + key + "' must be a list");
      return;
    }
    for (const auto& e : n) {
      if (!e.IsMap()) {
        r_.error(e, std::string("each entry of '") + key + "' is a mapping");
        continue;
      }
      f(e);
    }
  }

  std::string resolve(const std::string& p) const {
    const fs::path path(p);
    return (path.is_absolute() ? path : fs::path(dir_) / path).lexically_normal().string();
  }

  Eigen::Vector3d vec3(const YAML::Node& map, const char* key, const Eigen::Vector3d& fallback,
                       bool required = false) {
    const auto n = map[key];
    if (!n) {
      if (required) r_.error(map, std::string("'") + key + "' is missing");
      return fallback;
    }
    auto v = r_.numbers(n, 3, key);
    return v ? Eigen::Vector3d((*v)[0], (*v)[1], (*v)[2]) : fallback;
  }

  Eigen::Isometry3d pose(const YAML::Node& map, const char* key, bool required) {
    const auto n = map[key];
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    if (!n) {
      if (required)
        r_.error(map, std::string("'") + key + "' is missing ({xyz: [x, y, z], rpy: [r, p, y]})");
      return out;
    }
    if (!n.IsMap()) {
      r_.error(n, std::string(key) + " is {xyz: [x, y, z] (m), rpy: [roll, pitch, yaw] (rad)}");
      return out;
    }
    r_.check_keys(n, {"xyz", "rpy"}, key);
    out.translation() = vec3(n, "xyz", Eigen::Vector3d::Zero(), true);
    out.linear() = rpy(vec3(n, "rpy", Eigen::Vector3d::Zero()));
    return out;
  }

  static Eigen::Matrix3d rpy(const Eigen::Vector3d& a) {
    return (Eigen::AngleAxisd(a.z(), Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(a.y(), Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(a.x(), Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }

  bool fresh_id(const YAML::Node& n, const std::string& id, const char* what) {
    if (id.empty()) return false;
    if (!ids_.insert(id).second) {
      r_.error(n["id"] ? n["id"] : n["name"],
               std::string(what) + " '" + id + "': the name is already used");
      return false;
    }
    return true;
  }

  void robot(const YAML::Node& n) {
    r_.check_keys(n,
                  {"id", "urdf", "base", "home", "tools", "payload_kg", "capabilities", "available",
                   "base_link", "tip_link"},
                  "a robot");
    core::RobotSpec spec;
    spec.id = r_.text(n, "id");
    fresh_id(n, spec.id, "robot");
    spec.base = pose(n, "base", false);
    spec.payload_kg = r_.number(n, "payload_kg", 0, "kg");
    if (spec.payload_kg < 0) r_.error(n["payload_kg"], "payload_kg must be >= 0");
    spec.available = r_.flag(n, "available", true);
    spec.capabilities = r_.texts(n, "capabilities");
    static const std::vector<std::string> known_caps = {"grasp", "weld"};
    for (const auto& c : spec.capabilities) {
      if (std::find(known_caps.begin(), known_caps.end(), c) == known_caps.end()) {
        std::string msg = "unknown capability '" + c + "' (grasp, weld)";
        if (auto near = core::closest_match(c, known_caps))
          msg += "; did you mean '" + *near + "'?";
        r_.error(n["capabilities"], msg);
      }
    }
    if (const auto tools = n["tools"]; tools && tools.IsSequence()) {
      for (const auto& t : tools) tool(t, spec);
    } else if (tools) {
      r_.error(tools, "tools must be a list of {name, kind, processes, max_object_m, tcp}");
    }
    for (const auto& [cap, tool_kind] :
         {std::pair{"grasp", "gripper"}, std::pair{"weld", "welding_torch"}}) {
      const std::string kind = tool_kind;  // a structured binding cannot be captured by clang 14
      if (spec.can(cap) && std::none_of(spec.tools.begin(), spec.tools.end(),
                                        [&](const core::ToolSpec& t) { return t.kind == kind; })) {
        r_.error(n["capabilities"], spec.id + " may " + cap + " but has no " + kind);
      }
    }
    spec.urdf = r_.text(n, "urdf");
    if (!spec.urdf.empty()) {
      const auto path = resolve(spec.urdf);
      if (!fs::exists(path)) {
        r_.error(n["urdf"], "URDF file '" + path + "' does not exist");
      } else {
        const auto base_link = r_.text(n, "base_link", false);
        const auto tip_link = r_.text(n, "tip_link", false);
        auto m = sim::RobotModel::load(path, base_link.empty() ? "base_link" : base_link,
                                       tip_link.empty() ? "tool0" : tip_link);
        // The tools' centre point: MRS plans one tool frame per robot (no tool changer), so
        // the tools of a robot that declare one agree on it.
        if (m && !spec.tools.empty() &&
            !spec.tools.front().tcp.isApprox(Eigen::Isometry3d::Identity()))
          m->mount_tool(spec.tools.front().name + "_tcp", spec.tools.front().tcp);
        if (!m) {
          r_.error(n["urdf"], "robot " + spec.id + ": the URDF cannot be used:");
          for (const auto& d : m.error().items()) r_.diagnostics().add(d);
        } else {
          auto model = std::make_shared<const sim::RobotModel>(std::move(*m));
          Eigen::VectorXd q = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(model->dof()));
          if (const auto h = n["home"]) {
            if (auto v = r_.numbers(h, model->dof(), "home (rad, one per joint)")) {
              for (std::size_t i = 0; i < model->dof(); ++i) {
                q[static_cast<Eigen::Index>(i)] = (*v)[i];
                const auto& j = model->joints()[i];
                if ((*v)[i] < j.lower - 1e-9 || (*v)[i] > j.upper + 1e-9) {
                  r_.error(h, "home: joint " + j.name + " = " + std::to_string((*v)[i]) +
                                  " is outside [" + std::to_string(j.lower) + ", " +
                                  std::to_string(j.upper) + "]");
                }
              }
            }
          }
          spec.tool_pose = spec.base * model->forward(q);
          spec.home_tool_pose = spec.tool_pose;
          s_.robot_models[spec.id] = std::move(model);
          s_.home[spec.id] = q;
        }
      }
    }
    s_.model.robots.push_back(std::move(spec));
  }

  void tool(const YAML::Node& t, core::RobotSpec& spec) {
    if (!t.IsMap()) {
      r_.error(t, "a tool is {name, kind: gripper|welding_torch, processes, max_object_m, tcp}");
      return;
    }
    r_.check_keys(t, {"name", "kind", "processes", "max_object_m", "tcp"}, "a tool");
    core::ToolSpec tool;
    tool.name = r_.text(t, "name");
    tool.kind = r_.text(t, "kind");
    static const std::vector<std::string> kinds = {"gripper", "welding_torch"};
    if (!tool.kind.empty() && std::find(kinds.begin(), kinds.end(), tool.kind) == kinds.end()) {
      std::string msg = "unknown tool kind '" + tool.kind + "' (gripper, welding_torch)";
      if (auto near = core::closest_match(tool.kind, kinds))
        msg += "; did you mean '" + *near + "'?";
      r_.error(t["kind"], msg);
    }
    tool.processes = r_.texts(t, "processes");
    tool.max_object_m = r_.number(t, "max_object_m", 1.0, "m");
    if (tool.max_object_m <= 0) r_.error(t["max_object_m"], "max_object_m must be > 0");
    if (spec.tool(tool.name))
      r_.error(t["name"], "robot " + spec.id + " has two tools named '" + tool.name + "'");
    tool.tcp = pose(t, "tcp", false);
    if (!spec.tools.empty() && !tool.tcp.isApprox(spec.tools.front().tcp, 1e-9)) {
      r_.error(t["tcp"] ? t["tcp"] : t,
               "robot " + spec.id + ": tool '" + tool.name +
                   "' has another tool centre point than '" + spec.tools.front().name +
                   "'; MRS plans one tool frame per robot, so its tools declare the same tcp");
    }
    spec.tools.push_back(std::move(tool));
  }

  void object(const YAML::Node& n) {
    r_.check_keys(
        n, {"id", "kind", "size_m", "mass_kg", "pose", "grip_points", "welding_spots", "fixed"},
        "an object");
    core::ObjectSpec o;
    o.id = r_.text(n, "id");
    fresh_id(n, o.id, "object");
    if (o.id.find('+') != std::string::npos) r_.error(n["id"], "'+' is kept for composites' ids");
    o.kind = r_.text(n, "kind");
    o.size_m = vec3(n, "size_m", Eigen::Vector3d::Constant(0.1), true);
    if ((o.size_m.array() <= 0).any()) r_.error(n["size_m"], "size_m must be > 0 on every axis");
    o.mass_kg = r_.number(n, "mass_kg", 1.0, "kg");
    if (o.mass_kg <= 0) r_.error(n["mass_kg"], "mass_kg must be > 0");
    o.fixed = r_.flag(n, "fixed", false);
    o.pose = pose(n, "pose", true);
    o.wireframe = o.pose;
    if (const auto gps = n["grip_points"]; gps && gps.IsSequence()) {
      for (const auto& g : gps) {
        if (!g.IsMap()) {
          r_.error(g, "a grip point is {name, xyz, approach: down|up|+x|-x|+y|-y, tools}");
          continue;
        }
        r_.check_keys(g, {"name", "xyz", "approach", "tools"}, "a grip point");
        core::GripPointSpec gp;
        gp.name = r_.text(g, "name");
        gp.pose.translation() = vec3(g, "xyz", Eigen::Vector3d::Zero(), true);
        const auto approach = r_.text(g, "approach", false);
        static const std::map<std::string, Eigen::Vector3d> dirs = {
            {"down", -Eigen::Vector3d::UnitZ()}, {"up", Eigen::Vector3d::UnitZ()},
            {"+x", Eigen::Vector3d::UnitX()},    {"-x", -Eigen::Vector3d::UnitX()},
            {"+y", Eigen::Vector3d::UnitY()},    {"-y", -Eigen::Vector3d::UnitY()}};
        auto it = dirs.find(approach.empty() ? "down" : approach);
        if (it == dirs.end()) {
          r_.error(g["approach"], "approach must be down, up, +x, -x, +y or -y");
        } else {
          // Tool x along the approach; z chosen so a top grasp matches the tool pointing down.
          gp.pose.linear() =
              Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), it->second)
                  .toRotationMatrix();
          if (approach.empty() || approach == "down") {
            gp.pose.linear() =
                Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
          }
        }
        gp.tools = r_.texts(g, "tools");
        o.grip_points.push_back(std::move(gp));
      }
    } else if (gps) {
      r_.error(gps, "grip_points must be a list");
    }
    if (const auto ws = n["welding_spots"]; ws && ws.IsSequence()) {
      for (const auto& w : ws) {
        if (!w.IsMap()) {
          r_.error(w, "a welding spot is {name, xyz, process}");
          continue;
        }
        r_.check_keys(w, {"name", "xyz", "process"}, "a welding spot");
        core::WeldingSpotSpec spot;
        spot.name = r_.text(w, "name");
        spot.position = vec3(w, "xyz", Eigen::Vector3d::Zero(), true);
        const auto process = r_.text(w, "process", false);
        if (!process.empty()) spot.process = process;
        o.welding_spots.push_back(std::move(spot));
      }
    } else if (ws) {
      r_.error(ws, "welding_spots must be a list");
    }
    s_.model.objects.push_back(std::move(o));
  }

  void location(const YAML::Node& n) {
    r_.check_keys(n, {"name", "kind", "at", "size_m"}, "a location");
    core::LocationSpec l;
    l.name = r_.text(n, "name");
    if (!l.name.empty() && !locations_.insert(l.name).second)
      r_.error(n["name"], "location '" + l.name + "' is declared twice");
    l.kind = r_.text(n, "kind");
    const Eigen::Vector3d at = vec3(n, "at", Eigen::Vector3d::Zero(), true);
    l.size_m = vec3(n, "size_m", Eigen::Vector3d(0.3, 0.3, 0.3), false);
    if ((l.size_m.array() <= 0).any()) r_.error(n["size_m"], "size_m must be > 0 on every axis");
    l.center.translation() = at + Eigen::Vector3d(0, 0, l.size_m.z() / 2);
    s_.model.locations.push_back(std::move(l));
  }

  void task_nets(const YAML::Node& root) {
    for (const auto& f : r_.texts(root, "task_nets")) {
      const auto path = resolve(f);
      auto net = deduction::load_task_net_file(path);
      if (!net) {
        r_.error(root["task_nets"], "task net '" + path + "' cannot be loaded:");
        for (const auto& d : net.error().items()) r_.diagnostics().add(d);
        continue;
      }
      s_.task_nets.push_back(std::move(*net));
      s_.task_net_files.push_back(path);
    }
    if (!root["task_nets"])
      r_.error(root, "'task_nets' is missing (e.g. [../nets/metal_part.yaml])");
  }

  void patterns(const YAML::Node& root) {
    const auto dir = r_.text(root, "patterns");
    if (dir.empty()) return;
    s_.patterns_dir = resolve(dir);
    if (!fs::is_directory(s_.patterns_dir)) {
      r_.error(root["patterns"], "pattern directory '" + s_.patterns_dir + "' does not exist");
      return;
    }
    auto set = planner::PatternSet::load_dir(s_.patterns_dir);
    if (!set) {
      r_.error(root["patterns"],
               "the action patterns in '" + s_.patterns_dir + "' cannot be loaded:");
      for (const auto& d : set.error().items()) r_.diagnostics().add(d);
      return;
    }
    s_.patterns = std::make_shared<const planner::PatternSet>(std::move(*set));
  }

  bool known_object(const std::string& id) const {
    if (s_.model.object(id)) return true;
    const auto plus = id.find('+');
    return plus != std::string::npos && known_object(id.substr(0, plus)) &&
           known_object(id.substr(plus + 1));
  }

  void fault(const YAML::Node& n) {
    r_.check_keys(n, {"time_s", "robot", "event", "after_steps", "object", "to"}, "a fault");
    FaultEvent f;
    f.line = n.Mark().line + 1;
    f.time_s = r_.number(n, "time_s", 0, "s");
    if (f.time_s < 0) r_.error(n["time_s"], "time_s must be >= 0");
    f.kind = r_.text(n, "event");
    if (f.kind == "unavailable") {
      f.robot = r_.text(n, "robot");
      if (!f.robot.empty() && !s_.model.robot(f.robot)) {
        std::vector<std::string> ids;
        for (const auto& r : s_.model.robots) ids.push_back(r.id);
        std::string msg = "unknown robot '" + f.robot + "'";
        if (auto near = core::closest_match(f.robot, ids)) msg += "; did you mean '" + *near + "'?";
        r_.error(n["robot"], msg);
      }
      const double steps = r_.number(n, "after_steps", 0, "primitives");
      if (steps < 0 || steps != static_cast<double>(static_cast<int>(steps))) {
        r_.error(n["after_steps"], "after_steps must be a whole number >= 1");
      }
      f.after_steps = static_cast<int>(steps);
      if (!n["time_s"] == !n["after_steps"]) {
        r_.error(n, "an 'unavailable' fault needs exactly one of time_s and after_steps");
      }
    } else if (f.kind == "grasp_fails" || f.kind == "moved_by_hand") {
      f.object = r_.text(n, "object");
      if (!f.object.empty() && !known_object(f.object))
        r_.error(n["object"], "unknown object '" + f.object + "'");
      if (f.kind == "moved_by_hand") {
        f.to = vec3(n, "to", Eigen::Vector3d::Zero(), true);
        if (!n["time_s"]) r_.error(n, "a 'moved_by_hand' fault needs time_s");
      }
    } else if (!f.kind.empty()) {
      std::string msg = "unknown fault '" + f.kind + "' (unavailable, grasp_fails, moved_by_hand)";
      if (auto near =
              core::closest_match(f.kind, {"unavailable", "grasp_fails", "moved_by_hand"})) {
        msg += "; did you mean '" + *near + "'?";
      }
      r_.error(n["event"], msg);
    }
    if (f.kind != "moved_by_hand" && n["to"])
      r_.error(n["to"], "'to' belongs to a 'moved_by_hand' fault");
    s_.faults.push_back(std::move(f));
  }

  /// A whole number >= 1 under `key` (0 when absent or wrong, which is reported).
  std::uint64_t count(const YAML::Node& n, const char* key) {
    if (!n[key]) return 0;
    const double v = r_.number(n, key, 0, "");
    if (v < 1 || v != std::floor(v)) {
      r_.error(n[key], std::string(key) + " is a number: 1, 2, 3, ...");
      return 0;
    }
    return static_cast<std::uint64_t>(v);
  }

  /// When a script command is given: at `time_s`, or when request `when_request` opens.
  void command_when(const YAML::Node& n, ScriptCommand& c) {
    if (n["time_s"]) {
      c.time_s = r_.number(n, "time_s", 0, "s");
      if (*c.time_s < 0) r_.error(n["time_s"], "time_s must be >= 0");
    }
    if (n["when_request"]) {
      const double w = r_.number(n, "when_request", 0, "");
      if (w < 1 || w != std::floor(w)) {
        r_.error(n["when_request"], "when_request is a request number: 1, 2, 3, ...");
      } else {
        c.when_request = static_cast<std::uint64_t>(w);
      }
    }
    if (c.time_s.has_value() == (n["when_request"].IsDefined()))
      r_.error(n, "a script command needs exactly one of 'time_s' and 'when_request'");
  }

  /// The command named under `command` (unknown: reported, with the nearest name).
  std::optional<core::OperatorCommand::Kind> command_kind(const YAML::Node& n,
                                                          const std::string& name) {
    const auto kind = core::operator_command_kind(name);
    if (!kind && !name.empty()) {
      std::string msg = "unknown command '" + name + "' (" +
                        fmt::format("{}", fmt::join(core::operator_command_names(), ", ")) + ")";
      if (auto near = core::closest_match(name, core::operator_command_names()))
        msg += "; did you mean '" + *near + "'?";
      r_.error(n["command"], msg);
    }
    return kind;
  }

  /// The robot under `robot`, which must be the scenario's ("" when absent).
  std::string command_robot(const YAML::Node& n) {
    auto robot = r_.text(n, "robot", false);
    if (!robot.empty() && !s_.model.robot(robot)) {
      std::vector<std::string> ids;
      for (const auto& r : s_.model.robots) ids.push_back(r.id);
      std::string msg = "unknown robot '" + robot + "'";
      if (auto near = core::closest_match(robot, ids)) msg += "; did you mean '" + *near + "'?";
      r_.error(n["robot"], msg);
    }
    return robot;
  }

  /// The action of command `kind` (`name` in the file) from its fields, each it needs checked.
  void command_action(const YAML::Node& n, const std::string& name,
                      std::optional<core::OperatorCommand::Kind> kind, core::OperatorCommand& cmd) {
    const auto task = count(n, "task");
    const auto robot = command_robot(n);
    const bool on = r_.flag(n, n["available"] ? "available" : "on", true);
    const auto constraint = r_.text(n, "constraint", false);
    const int alternative = n["alternative"] ? static_cast<int>(count(n, "alternative")) : 1;
    const bool replan = r_.flag(n, "replan", false);
    const std::string then = n["then"] ? r_.text(n, "then") : "ask";
    auto need = [&](bool ok, const char* what) {
      if (!ok) r_.error(n, fmt::format("'{}' needs {}", name, what));
    };
    const char* answers = "the request it answers ('request' or 'when_request')";
    namespace command = core::command;
    using K = core::OperatorCommand::Kind;
    switch (kind.value_or(K::kReload)) {
      case K::kRetry:
        need(cmd.request != 0, answers);
        cmd.action = command::Retry{};
        break;
      case K::kApprove:
        need(cmd.request != 0, answers);
        cmd.action = command::Approve{alternative};
        break;
      case K::kReject:
        need(cmd.request != 0, answers);
        cmd.action = command::Reject{replan};
        break;
      case K::kBypass:
        need(cmd.request != 0, answers);
        need(!constraint.empty(), "'constraint'");
        cmd.action = command::Bypass{constraint};
        break;
      case K::kRobotAvailable:
        need(!robot.empty(), "'robot'");
        cmd.action = command::RobotAvailable{robot, on};
        break;
      case K::kCancel:
        need(cmd.request != 0 || task != 0, "'request', 'when_request' or 'task'");
        cmd.action = command::Cancel{task};
        break;
      case K::kInterrupt:
        need(task != 0, "'task'");
        cmd.action = command::Interrupt{task, then};
        break;
      case K::kReload:
        cmd.action = command::Reload{};
        break;
      case K::kApproval:
        cmd.action = command::Approval{on};
        break;
    }
  }

  void command(const YAML::Node& n) {
    r_.check_keys(n,
                  {"time_s", "when_request", "operator", "command", "request", "task", "robot",
                   "available", "constraint", "alternative", "replan", "then", "on"},
                  "a script command");
    ScriptCommand c;
    c.line = n.Mark().line + 1;
    command_when(n, c);
    auto& cmd = c.command;
    cmd.operator_id = r_.text(n, "operator", false);
    if (cmd.operator_id.empty()) cmd.operator_id = "operator_1";
    const auto name = r_.text(n, "command");
    const auto kind = command_kind(n, name);
    cmd.request = n["request"] ? count(n, "request") : c.when_request;
    command_action(n, name, kind, cmd);
    s_.commands.push_back(std::move(c));
  }

  void event(const YAML::Node& n) {
    r_.check_keys(n, {"time_s", "operator", "event", "object", "to", "offset_m", "position"},
                  "a script event");
    ScriptEvent e;
    e.line = n.Mark().line + 1;
    e.time_s = r_.number(n, "time_s", 0, "s");
    if (!n["time_s"]) r_.error(n, "'time_s' is missing");
    if (e.time_s < 0) r_.error(n["time_s"], "time_s must be >= 0");
    e.operator_id = r_.text(n, "operator");
    const auto kind = r_.text(n, "event");
    static const std::vector<std::string> kinds = {"select", "drag", "release"};
    if (kind == "select") {
      e.kind = core::PhysicalEvent::Kind::kSelect;
    } else if (kind == "drag") {
      e.kind = core::PhysicalEvent::Kind::kDrag;
    } else if (kind == "release") {
      e.kind = core::PhysicalEvent::Kind::kRelease;
    } else if (!kind.empty()) {
      std::string msg = "unknown event '" + kind + "' (select, drag, release)";
      if (auto near = core::closest_match(kind, kinds)) msg += "; did you mean '" + *near + "'?";
      r_.error(n["event"], msg);
    }
    e.object = r_.text(n, "object");
    if (!e.object.empty() && !known_object(e.object)) {
      std::vector<std::string> ids;
      for (const auto& o : s_.model.objects) ids.push_back(o.id);
      std::string msg = "unknown object '" + e.object + "'";
      if (auto near = core::closest_match(e.object, ids)) msg += "; did you mean '" + *near + "'?";
      r_.error(n["object"], msg);
    }
    if (e.kind == core::PhysicalEvent::Kind::kDrag) {
      e.location = r_.text(n, "to", false);
      if (n["position"]) e.position = vec3(n, "position", Eigen::Vector3d::Zero());
      e.offset_m = vec3(n, "offset_m", Eigen::Vector3d::Zero());
      if (e.location.empty() == !e.position)
        r_.error(n, "a drag needs exactly one of 'to' (a location) and 'position'");
      if (!e.location.empty() && !s_.model.location(e.location)) {
        std::vector<std::string> names;
        for (const auto& l : s_.model.locations) names.push_back(l.name);
        std::string msg = "unknown location '" + e.location + "'";
        if (auto near = core::closest_match(e.location, names))
          msg += "; did you mean '" + *near + "'?";
        r_.error(n["to"], msg);
      }
    } else if (n["to"] || n["position"] || n["offset_m"]) {
      r_.error(n, "only a drag has 'to', 'position' or 'offset_m'");
    }
    s_.script.push_back(std::move(e));
  }

  core::YamlReader r_;
  std::string dir_;
  Scenario s_;
  std::set<std::string> ids_, locations_;
};

}  // namespace

Eigen::Vector3d Scenario::drag_position(const ScriptEvent& e, const core::ObjectSpec& o) const {
  if (e.position) return core::drag_destination(*e.position, e.offset_m);
  return core::drag_destination(*model.location(e.location), e.offset_m, o.pose.linear(), o.size_m);
}

core::Result<Scenario, core::Diagnostics> parse_scenario(const std::string& text,
                                                         const std::string& file,
                                                         const std::string& dir) {
  return ScenarioReader(file, dir).read(text);
}

core::Result<Scenario, core::Diagnostics> load_scenario(const std::string& path) {
  auto text = core::read_text_file(path);
  if (!text) return Failure{std::move(text).error()};
  const auto dir = fs::path(path).parent_path().string();
  return parse_scenario(*text, path, dir.empty() ? "." : dir);
}

core::Result<Rules, core::Diagnostics> reload_rules(const Scenario& s) {
  Rules out;
  core::Diagnostics diags;
  for (const auto& path : s.task_net_files) {
    auto net = deduction::load_task_net_file(path);
    if (!net) {
      for (const auto& d : net.error().items()) diags.add(d);
      continue;
    }
    out.task_nets.push_back(std::move(*net));
  }
  if (!s.patterns_dir.empty()) {
    auto set = planner::PatternSet::load_dir(s.patterns_dir);
    if (!set) {
      for (const auto& d : set.error().items()) diags.add(d);
    } else {
      out.patterns = std::make_shared<const planner::PatternSet>(std::move(*set));
    }
  }
  if (!diags.items().empty()) return Failure{std::move(diags)};
  if (!out.patterns) out.patterns = s.patterns;
  return out;
}

std::unique_ptr<sim::KinematicsCache> make_kinematics(const Scenario& s,
                                                      std::optional<std::uint64_t> seed) {
  std::map<std::string, sim::KinematicsCache::Arm> arms;
  for (const auto& r : s.model.robots) {
    auto m = s.robot_models.find(r.id);
    if (m == s.robot_models.end()) continue;
    arms[r.id] = {m->second, r.base, s.home.at(r.id)};
  }
  return std::make_unique<sim::KinematicsCache>(std::move(arms), seed.value_or(s.seed));
}

std::shared_ptr<const core::WorkcellModel> model_after_drags(const Scenario& s, double until_s) {
  auto m = std::make_shared<core::WorkcellModel>(s.model);
  for (const auto& e : s.script) {
    if (e.time_s > until_s || e.kind != core::PhysicalEvent::Kind::kDrag) continue;
    if (auto* o = m->object(e.object)) o->wireframe.translation() = s.drag_position(e, *o);
  }
  return m;
}

std::vector<DraggedPair> dragged_pairs(const Scenario& s) {
  std::vector<DraggedPair> out;
  std::string pending;
  for (const auto& e : s.script) {
    if (e.kind != core::PhysicalEvent::Kind::kDrag || !s.model.object(e.object)) continue;
    if (pending.empty()) {
      pending = e.object;
      continue;
    }
    out.push_back({pending, e.object, e.location, e.time_s});
    pending.clear();
  }
  return out;
}

std::string shipped_scenario(const std::string& source_dir) {
  return (fs::path(source_dir) / "config" / "scenarios" / "weld_cell.yaml").string();
}

}  // namespace mrs::config
