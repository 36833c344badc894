#include "mrs/session/protocol.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "mrs/core/workcell_model.hpp"
#include "mrs/planner/library.hpp"
#include "mrs/planner/plan_json.hpp"

namespace mrs::session {
namespace {

using nlohmann::json;

/// Reads the fields of one message, checking each; the first problem is kept.
class Fields {
 public:
  Fields(const json& j, std::string type) : j_(j), type_(std::move(type)) {}

  [[nodiscard]] bool ok() const noexcept { return error_.empty(); }
  [[nodiscard]] const std::string& error() const noexcept { return error_; }
  void fail(std::string why) {
    if (error_.empty()) error_ = std::move(why);
  }

  void allow(std::initializer_list<const char*> keys) {
    std::set<std::string> allowed{"type", "ref", "operator"};
    for (const char* k : keys) allowed.insert(k);
    for (const auto& [k, v] : j_.items()) {
      if (!allowed.count(k)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(
            fmt::format("unknown field '{}' in a '{}' message (it has: {})", clip(k), type_, list));
        return;
      }
    }
  }
  [[nodiscard]] bool has(const char* key) const { return j_.contains(key); }

  std::string text(const char* key, bool required) {
    if (!j_.contains(key)) {
      if (required) fail(fmt::format("a '{}' message needs \"{}\"", type_, key));
      return {};
    }
    const auto& v = j_.at(key);
    if (!v.is_string()) {
      fail(fmt::format("\"{}\" is a string, not {}", key, v.type_name()));
      return {};
    }
    auto s = v.get<std::string>();
    if (s.size() > kMaxStringBytes) {
      fail(fmt::format("\"{}\" is {} bytes long; at most {}", key, s.size(), kMaxStringBytes));
      return {};
    }
    for (unsigned char c : s) {
      if (c < 0x20 || c == 0x7f) {
        fail(fmt::format("\"{}\" has a control character", key));
        return {};
      }
    }
    if (required && s.empty()) fail(fmt::format("\"{}\" is empty", key));
    return s;
  }
  std::optional<bool> flag(const char* key, bool required) {
    if (!j_.contains(key)) {
      if (required) fail(fmt::format("a '{}' message needs \"{}\"", type_, key));
      return std::nullopt;
    }
    const auto& v = j_.at(key);
    if (!v.is_boolean()) {
      fail(fmt::format("\"{}\" is true or false, not {}", key, v.type_name()));
      return std::nullopt;
    }
    return v.get<bool>();
  }
  /// A whole number >= 1 (ids, ranks).
  std::uint64_t count(const char* key, bool required) {
    if (!j_.contains(key)) {
      if (required) fail(fmt::format("a '{}' message needs \"{}\"", type_, key));
      return 0;
    }
    const auto& v = j_.at(key);
    if (v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() > 0)) {
      const auto n = v.get<std::uint64_t>();
      if (n >= 1 && n <= (std::uint64_t{1} << 53)) return n;
    }
    fail(fmt::format("\"{}\" is a whole number from 1, not {}", key, clip(v.dump())));
    return 0;
  }
  std::optional<Eigen::Vector3d> vec3(const char* key) {
    if (!j_.contains(key)) return std::nullopt;
    const auto& v = j_.at(key);
    if (!v.is_array() || v.size() != 3 ||
        std::any_of(v.begin(), v.end(), [](const json& x) { return !x.is_number(); })) {
      fail(fmt::format("\"{}\" is three numbers [x, y, z] in metres", key));
      return std::nullopt;
    }
    Eigen::Vector3d out(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    if (!out.allFinite() || out.cwiseAbs().maxCoeff() > 1e4) {
      fail(fmt::format("\"{}\" is out of range (finite, within 10 km)", key));
      return std::nullopt;
    }
    return out;
  }

  /// An angle in radians: a finite number within 1000 rad (none: the field is absent).
  std::optional<double> angle(const char* key) {
    if (!j_.contains(key)) return std::nullopt;
    const auto& v = j_.at(key);
    if (!v.is_number()) {
      fail(fmt::format("\"{}\" must be a number (radians)", key));
      return std::nullopt;
    }
    const double a = v.get<double>();
    if (!std::isfinite(a) || std::abs(a) > 1000) {
      fail(fmt::format("\"{}\" is out of range (finite radians, within 1000)", key));
      return std::nullopt;
    }
    return a;
  }

  /// At most 40 bytes of `s`, cut before a character, not inside one.
  static std::string clip(const std::string& s) {
    if (s.size() <= 40) return s;
    std::size_t n = 40;
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
    return s.substr(0, n) + "...";
  }

 private:
  const json& j_;
  std::string type_;
  std::string error_;
};

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
/// A pose as [x, y, z, qx, qy, qz, qw].
json pose7(const Eigen::Isometry3d& p) {
  const Eigen::Quaterniond q(p.linear());
  const auto& t = p.translation();
  return json::array({t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()});
}
const char* joint_name(sim::RobotModel::Segment::Joint j) {
  switch (j) {
    case sim::RobotModel::Segment::Joint::kRevolute:
      return "revolute";
    case sim::RobotModel::Segment::Joint::kPrismatic:
      return "prismatic";
    case sim::RobotModel::Segment::Joint::kFixed:
      break;
  }
  return "fixed";
}

/// `s` with every byte that is not part of a well-formed UTF-8 sequence replaced by '?': an
/// error message quotes what it was sent (a clipped string, the parser's last token), and the
/// reply must be valid JSON whatever the client sent.
std::string utf8_clean(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = c < 0x80           ? 1
                    : (c >> 5) == 0x6  ? 2
                    : (c >> 4) == 0xE  ? 3
                    : (c >> 3) == 0x1E ? 4
                                       : 0;
    bool good = n > 0 && i + n <= s.size();
    for (std::size_t k = 1; good && k < n; ++k)
      good = (static_cast<unsigned char>(s[i + k]) & 0xC0) == 0x80;
    if (good && n == 2) good = c >= 0xC2;  // no overlong forms
    if (good && n == 3) {
      const auto c1 = static_cast<unsigned char>(s[i + 1]);
      good = !(c == 0xE0 && c1 < 0xA0) && !(c == 0xED && c1 >= 0xA0);  // overlong, surrogates
    }
    if (good && n == 4) {
      const auto c1 = static_cast<unsigned char>(s[i + 1]);
      good = !(c == 0xF0 && c1 < 0x90) && !(c == 0xF4 && c1 >= 0x90) && c <= 0xF4;
    }
    if (!good) {
      out += '?';
      ++i;
      continue;
    }
    out.append(s, i, n);
    i += n;
  }
  return out;
}

}  // namespace

namespace {

/// What every message has: a JSON object, and its "ref" (a string, or a whole number).
struct Envelope {
  json j;
  std::string ref;
};

core::Result<Envelope, ProtocolError> read_envelope(std::string_view text) {
  using core::Failure;
  if (text.size() > kMaxMessageBytes) {
    return Failure{ProtocolError{
        fmt::format("a message of {} bytes is over the limit of {}", text.size(), kMaxMessageBytes),
        ""}};
  }
  Envelope e;
  try {
    e.j = json::parse(text);
  } catch (const json::exception& x) {
    // "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error ...", or
    // "[json.exception.out_of_range.406] number overflow parsing '1e999'".
    std::string what = x.what();
    if (const auto at = what.find("] "); at != std::string::npos) what = what.substr(at + 2);
    return Failure{ProtocolError{utf8_clean("not JSON: " + what), ""}};
  }
  if (!e.j.is_object()) {
    return Failure{ProtocolError{
        fmt::format("a message is a JSON object with a \"type\", not {}", e.j.type_name()), ""}};
  }
  if (e.j.contains("ref")) {
    const auto& r = e.j.at("ref");
    if (r.is_string() && r.get<std::string>().size() <= kMaxStringBytes) {
      e.ref = r.get<std::string>();
    } else if (r.is_number_integer()) {
      e.ref = r.dump();
    } else {
      return Failure{
          ProtocolError{"\"ref\" is a string of at most 256 bytes or a whole number", ""}};
    }
  }
  return e;
}

OperatorMessage hello_of(Fields& f, const std::string& ref, const std::string& op) {
  f.allow({"v", "approval"});
  Hello h;
  h.ref = ref;
  h.operator_id = op;
  h.approval = f.flag("approval", false);
  if (f.has("v")) {
    const auto v = f.count("v", true);
    if (f.ok() && v != static_cast<std::uint64_t>(kProtocolVersion)) {
      f.fail(fmt::format("protocol version {} is not spoken here; this session speaks {}", v,
                         kProtocolVersion));
    }
  }
  return h;
}

OperatorMessage move_by_hand_of(Fields& f, const std::string& ref, const std::string& op) {
  f.allow({"object", "position"});
  MoveByHand m;
  m.ref = ref;
  m.operator_id = op;
  m.object = f.text("object", true);
  if (f.ok() && !f.has("position")) f.fail("a 'move_by_hand' message needs \"position\"");
  if (auto p = f.vec3("position")) m.position = *p;
  return m;
}

/// A select, drag or release (`type`).
OperatorMessage event_of(Fields& f, const std::string& type, const std::string& ref,
                         const std::string& op) {
  OperatorEvent e;
  e.ref = ref;
  auto& ev = e.event;
  ev.time_s = -1;  // now
  ev.operator_id = op;
  if (type == "drag") {
    f.allow({"object", "to", "position", "offset_m", "yaw_rad"});
    ev.kind = core::PhysicalEvent::Kind::kDrag;
    ev.location = f.text("to", false);
    ev.position = f.vec3("position");
    ev.offset_m = f.vec3("offset_m").value_or(Eigen::Vector3d::Zero());
    ev.yaw_rad = f.angle("yaw_rad");
    if (f.ok() && ev.location.empty() == !ev.position)
      f.fail("a drag needs exactly one of \"to\" (a location) and \"position\" [x, y, z]");
  } else {
    f.allow({"object"});
    ev.kind =
        type == "select" ? core::PhysicalEvent::Kind::kSelect : core::PhysicalEvent::Kind::kRelease;
  }
  ev.object = f.text("object", true);
  return e;
}

/// The fields of command `kind` into `c`: its request and its action.
void read_command(Fields& f, core::OperatorCommand::Kind kind, core::OperatorCommand& c) {
  namespace cmd = core::command;
  using K = core::OperatorCommand::Kind;
  switch (kind) {
    case K::kRetry:
      f.allow({"request"});
      c.request = f.count("request", true);
      c.action = cmd::Retry{};
      return;
    case K::kRobotAvailable: {
      f.allow({"robot", "available", "request"});
      cmd::RobotAvailable r;
      r.robot = f.text("robot", true);
      r.available = f.flag("available", false).value_or(true);
      c.request = f.count("request", false);
      c.action = std::move(r);
      return;
    }
    case K::kBypass:
      f.allow({"request", "constraint"});
      c.request = f.count("request", true);
      c.action = cmd::Bypass{f.text("constraint", true)};
      return;
    case K::kCancel: {
      f.allow({"request", "task"});
      c.request = f.count("request", false);
      const auto task = f.count("task", false);
      if (f.ok() && (c.request == 0) == (task == 0))
        f.fail("a cancel names exactly one of \"request\" and \"task\"");
      c.action = cmd::Cancel{task};
      return;
    }
    case K::kApprove: {
      f.allow({"request", "alternative"});
      c.request = f.count("request", true);
      cmd::Approve approve;
      if (f.has("alternative"))
        approve.alternative =
            static_cast<int>(std::min<std::uint64_t>(f.count("alternative", true), 1000000));
      c.action = approve;
      return;
    }
    case K::kReject:
      f.allow({"request", "replan"});
      c.request = f.count("request", true);
      c.action = cmd::Reject{f.flag("replan", false).value_or(false)};
      return;
    case K::kInterrupt: {
      f.allow({"task", "then"});
      cmd::Interrupt interrupt;
      interrupt.task = f.count("task", true);
      if (f.has("then")) interrupt.then = f.text("then", true);
      if (f.ok() && interrupt.then != "ask" && interrupt.then != "replan" &&
          interrupt.then != "cancel")
        f.fail("\"then\" is \"ask\", \"replan\" or \"cancel\"");
      c.action = std::move(interrupt);
      return;
    }
    case K::kReload:
      f.allow({});
      c.action = cmd::Reload{};
      return;
    case K::kApproval:
      f.allow({"on"});
      c.action = cmd::Approval{f.flag("on", true).value_or(false)};
      return;
  }
}

}  // namespace

core::Result<OperatorMessage, ProtocolError> parse_message(std::string_view text,
                                                           const std::string& default_operator) {
  auto envelope = read_envelope(text);
  if (!envelope) return core::Failure{envelope.error()};
  const json& j = envelope->j;
  const std::string& ref = envelope->ref;
  auto error = [&](const std::string& why) {
    return core::Failure{ProtocolError{utf8_clean(why), ref}};
  };
  if (!j.contains("type")) return error("a message needs \"type\"");
  if (!j.at("type").is_string()) return error("\"type\" is a string");
  const auto type = j.at("type").get<std::string>();
  Fields f(j, type);
  std::string op = f.text("operator", false);
  if (op.empty()) op = default_operator;

  std::optional<OperatorMessage> m;
  if (type == "hello") {
    m = hello_of(f, ref, op);
  } else if (type == "state") {
    f.allow({});
    m = StateQuery{ref};
  } else if (type == "move_by_hand") {
    m = move_by_hand_of(f, ref, op);
  } else if (type == "select" || type == "drag" || type == "release") {
    m = event_of(f, type, ref, op);
  } else if (const auto kind = core::operator_command_kind(type)) {
    core::OperatorCommand c;
    c.ref = ref;
    c.operator_id = op;
    read_command(f, *kind, c);
    m = std::move(c);
  } else {
    std::string known = "hello, state, select, drag, release, move_by_hand";
    for (const auto& n : core::operator_command_names()) known += ", " + n;
    return error(
        fmt::format("unknown message type '{}' (the types: {})", Fields::clip(type), known));
  }
  if (!f.ok()) return error(f.error());
  return std::move(*m);
}

json error_message(const ProtocolError& e, std::uint64_t line) {
  json j{{"type", "error"}, {"error", e.message}};
  if (!e.ref.empty()) j["ref"] = e.ref;
  if (line) j["line"] = line;
  return j;
}

json reply_message(const CommandReply& r) {
  json j{{"type", r.ok ? "reply" : "error"}, {"command", r.command}, {"ok", r.ok}};
  if (!r.ref.empty()) j["ref"] = r.ref;
  if (!r.ok) j["error"] = r.error;
  if (!r.detail.empty()) j["detail"] = r.detail;
  return j;
}

json task_message(const TaskNotice& n, double time_s) {
  return {{"type", "task"},
          {"task", n.task},
          {"action", n.action},
          {"objects", n.objects},
          {"state", to_string(n.state)},
          {"detail", n.detail},
          {"time_s", time_s}};
}

json plan_message(const TaskRun& run, std::uint64_t task) {
  json p = planner::to_json(run.plan);
  return {{"type", "plan"},
          {"task", task},
          {"attempt", run.attempt},
          {"origin", run.origin},
          {"repairs", run.repairs},
          {"planned_at_s", run.planned_at_s},
          {"tree_text", planner::tree_text(run.plan.tree)},
          {"plan", std::move(p)}};
}

json execution_message(const TaskRun& run, std::uint64_t task) {
  json steps = json::array();
  const auto& e = *run.execution;
  for (const auto& s : e.steps) {
    steps.push_back({{"id", s.id},
                     {"robot", s.robot},
                     {"primitive", s.primitive},
                     {"ok", s.outcome.ok},
                     {"reason", s.outcome.reason},
                     {"start_s", s.outcome.start_s},
                     {"end_s", s.outcome.end_s}});
  }
  json composites = json::array();
  for (const auto& c : e.composites) composites.push_back({{"id", c.id}, {"parts", c.parts}});
  return {{"type", "execution"},          {"task", task},
          {"attempt", run.attempt},       {"ok", e.ok},
          {"failure", e.failure},         {"interrupted", e.interrupted},
          {"makespan_s", e.makespan_s},   {"steps", std::move(steps)},
          {"not_started", e.not_started}, {"composites", std::move(composites)}};
}

json request_json(const Request& r) {
  json proposals = json::array();
  for (const auto& p : r.proposals) {
    proposals.push_back({{"rank", p.rank},
                         {"makespan_s", p.makespan_s},
                         {"robots", p.robots},
                         {"steps", p.steps},
                         {"differences", p.differences}});
  }
  json j{{"id", r.id},
         {"task", r.task},
         {"kind", to_string(r.kind)},
         {"action", r.action},
         {"pattern", r.pattern},
         {"constraint", r.constraint},
         {"variable", r.variable},
         {"objects", r.objects},
         {"message", r.message},
         {"chain", r.chain},
         {"bypassable", r.bypassable},
         {"accepts", r.accepts},
         {"opened_at_s", r.opened_at_s},
         {"open", r.open}};
  if (!r.proposals.empty()) j["proposals"] = std::move(proposals);
  if (!r.open) {
    j["closed_at_s"] = r.closed_at_s;
    j["closed_by"] = r.closed_by;
  }
  return j;
}

json request_opened_message(const Request& r) {
  return {{"type", "request_opened"}, {"request", request_json(r)}};
}

json request_closed_message(const RequestClosed& c, double time_s) {
  return {{"type", "request_closed"},
          {"request", c.id},
          {"task", c.task},
          {"how", c.how},
          {"time_s", time_s}};
}

json object_state_message(const core::ObjectTaskState& s) {
  json j = {{"type", "object_state"}, {"object", s.object}, {"net", s.net}, {"state", s.state}};
  if (s.time_s) j["time_s"] = *s.time_s;
  if (!s.gone.empty()) j["gone"] = s.gone;
  return j;
}

json rejected_message(const core::RejectedEvent& e) {
  return {{"type", "event_rejected"},  {"event_seq", e.event_seq}, {"time_s", e.time_s},
          {"operator", e.operator_id}, {"event", e.event},         {"object", e.object},
          {"reason", e.reason}};
}

namespace {

/// A robot's URDF visuals, for a viewer: each in its segment's frame (-1: the base), with its
/// shape and, for a mesh, where a page fetches it (`url`, null when it may not).
json visuals_json(const config::Scenario& s, const std::string& urdf, const sim::RobotModel& m) {
  using Shape = sim::RobotModel::Visual::Shape;
  json out = json::array();
  for (const auto& v : m.visuals()) {
    json j = {{"segment", v.segment}, {"link", v.link}, {"origin", pose7(v.origin)}};
    switch (v.shape) {
      case Shape::kBox:
        j["shape"] = "box";
        j["size_m"] = vec(v.size);
        break;
      case Shape::kCylinder:
        j["shape"] = "cylinder";
        j["radius_m"] = v.size.x();
        j["length_m"] = v.size.z();
        break;
      case Shape::kSphere:
        j["shape"] = "sphere";
        j["radius_m"] = v.size.x();
        break;
      case Shape::kMesh: {
        j["shape"] = "mesh";
        j["mesh"] = v.mesh;
        j["scale"] = vec(v.scale);
        const auto url = mesh_url(s, urdf, v.mesh);
        j["url"] = url ? json(*url) : json(nullptr);
        break;
      }
    }
    if (v.rgba) j["rgba"] = {v.rgba->x(), v.rgba->y(), v.rgba->z(), v.rgba->w()};
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace

json scene_message(const config::Scenario& s, const sim::ReadCell::Reply& now, double time_s,
                   const char* type) {
  json robots = json::array();
  for (const auto& r : s.model.robots) {
    json tools = json::array();
    for (const auto& t : r.tools) tools.push_back(t.name);
    json robot = {{"id", r.id},
                  {"base", vec(r.base.translation())},
                  {"base_pose", pose7(r.base)},
                  {"available", now.unavailable.count(r.id) == 0},
                  {"tools", tools},
                  {"capabilities", r.capabilities}};
    // The arm as the simulation has it: the chain, and a capsule along each segment that has
    // one (sim::Workcell::arm_capsules); a viewer poses it from the joint values of `state`.
    if (auto m = s.robot_models.find(r.id); m != s.robot_models.end() && m->second) {
      json segments = json::array();
      for (const auto& seg : m->second->segments()) {
        segments.push_back({{"link", seg.link},
                            {"joint", joint_name(seg.joint)},
                            {"origin", pose7(seg.origin)},
                            {"axis", vec(seg.axis)}});
      }
      json capsules = json::array();
      for (const auto& c : sim::Workcell::arm_capsules(*m->second))
        capsules.push_back({{"segment", c.segment}, {"radius_m", c.radius_m}});
      json joints = json::array();
      json limits = json::array();  // [lower, upper] of each joint, rad or m, from the URDF
      for (const auto& j : m->second->joints()) {
        joints.push_back(j.name);
        limits.push_back({j.lower, j.upper});
      }
      robot["segments"] = std::move(segments);
      robot["capsules"] = std::move(capsules);
      robot["visuals"] = visuals_json(s, r.urdf, *m->second);
      robot["joints"] = std::move(joints);
      robot["joint_limits"] = std::move(limits);
    }
    robots.push_back(std::move(robot));
  }
  json objs = json::array();
  for (const auto& o : now.objects) {
    const auto* spec = s.model.object(o.id);
    // The welding spots, in the object's frame: with `weld_contact_m` below, what a page needs
    // to show where a part would meet another (its snapping targets).
    json spots = json::array();
    if (spec) {
      for (const auto& w : spec->welding_spots)
        spots.push_back({{"name", w.name}, {"xyz", vec(w.position)}, {"process", w.process}});
    }
    objs.push_back({{"id", o.id},
                    {"kind", spec ? spec->kind : std::string(core::kCompositeKind)},
                    {"size_m", spec ? vec(spec->size_m) : json(nullptr)},
                    {"solid", vec(o.solid)},
                    {"wireframe", vec(o.wireframe)},
                    {"welding_spots", std::move(spots)}});
  }
  json locations = json::array();
  for (const auto& l : s.model.locations) {
    locations.push_back({{"name", l.name},
                         {"kind", l.kind},
                         {"center", vec(l.center.translation())},
                         {"size_m", vec(l.size_m)}});
  }
  return {{"type", type},           {"v", kProtocolVersion},
          {"scenario", s.name},     {"time_s", time_s},
          {"robots", robots},       {"objects", objs},
          {"locations", locations}, {"weld_contact_m", planner::kWeldContactM}};
}

json step_message(const sim::StepDone& d, std::uint64_t task) {
  return {{"type", "step"},
          {"task", task},
          {"plan", d.plan},
          {"step", d.step_id},
          {"robot", d.robot},
          {"ok", d.outcome.ok},
          {"reason", d.outcome.reason},
          {"start_s", d.outcome.start_s},
          {"end_s", d.outcome.end_s}};
}

json driver_message(const std::string& robot, bool alive, const std::string& why, double time_s) {
  json j{{"type", "driver"}, {"robot", robot}, {"alive", alive}, {"time_s", time_s}};
  if (!alive) j["reason"] = why;
  return j;
}

json event_message(const core::PhysicalEvent& e, const std::string& ref) {
  json j = {{"type", "event"},
            {"seq", e.seq},
            {"time_s", e.time_s},
            {"operator", e.operator_id},
            {"kind", core::to_string(e.kind)},
            {"object", e.object},
            {"position", vec(e.position)},
            {"yaw_rad", core::yaw_of(e.orientation.toRotationMatrix())}};
  if (!ref.empty()) j["ref"] = ref;
  return j;
}

json state_frame(const sim::WorldSnapshot& w) {
  json robots = json::object();
  for (const auto& [id, r] : w.robots()) {
    json q = json::array();
    for (Eigen::Index i = 0; i < r.q.size(); ++i) q.push_back(r.q[i]);
    robots[id] = {{"q", std::move(q)},
                  {"tool", pose7(r.tool)},
                  {"holding", r.holding ? json(*r.holding) : json(nullptr)},
                  {"available", r.available}};
  }
  json objects = json::object();
  for (const auto& [id, o] : w.objects()) {
    objects[id] = {{"kind", o.kind},
                   {"parts", o.parts},
                   {"solid", pose7(o.solid)},
                   {"wireframe", pose7(o.wireframe)},
                   {"box", {{"center", vec(o.box.center)}, {"size_m", vec(o.box.size_m)}}}};
  }
  return {{"type", "state"}, {"time_s", w.time_s()}, {"robots", robots}, {"objects", objects}};
}

}  // namespace mrs::session
