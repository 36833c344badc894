#include "mrs/deduction/task_net.hpp"

#include <fmt/format.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cctype>

#include "mrs/core/escape.hpp"

namespace mrs::deduction {
namespace {

constexpr const char* kTool = "TaskDeduction";

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

// "Grasp"/"GRASP"/"grasp" -> the canonical event name, or empty.
std::string canonical_event(std::string_view e) {
  if (iequals(e, "grasp")) return "Grasp";
  if (iequals(e, "release")) return "Release";
  return {};
}

using core::xml_escaped;

// Whether two quadruples from one state can both be enabled by the same situation.
bool may_hold_together(const TaskNet& net, const Quadruple& a, const Quadruple& b) {
  if (a.event != b.event) return false;  // different events (or one fires on its own)
  if (a.guard.empty() || b.guard.empty()) return true;
  if (a.guard == b.guard) return true;
  const auto* ca = net.condition(a.guard);
  const auto* cb = net.condition(b.guard);
  return !(ca && cb && !ca->exclusive_group.empty() && ca->exclusive_group == cb->exclusive_group);
}

}  // namespace

const char* to_string(LogicalEvent e) noexcept {
  return e == LogicalEvent::kGrasp ? "Grasp" : "Release";
}

std::set<std::string> TaskNet::actions() const {
  std::set<std::string> out;
  for (const auto& q : quadruples) {
    if (!q.action.empty()) out.insert(q.action);
  }
  return out;
}

std::vector<std::string> TaskNet::states() const {
  std::set<std::string> s;
  if (!initial_state.empty()) s.insert(initial_state);
  for (const auto& q : quadruples) {
    s.insert(q.start);
    s.insert(q.end);
  }
  return {s.begin(), s.end()};
}

const ConditionDecl* TaskNet::condition(const std::string& n) const {
  for (const auto& c : conditions) {
    if (c.name == n) return &c;
  }
  return nullptr;
}

void TaskNet::validate(const std::string& file, core::Diagnostics& diags) const {
  const auto states_list = states();
  if (initial_state.empty()) diags.add(file, 0, 0, "task net '" + name + "' has no initial state");
  if (!composite_initial_state.empty() &&
      !std::binary_search(states_list.begin(), states_list.end(), composite_initial_state)) {
    diags.add(file, 0, 0,
              "composite initial state '" + composite_initial_state +
                  "' is not a state of task net '" + name + "'");
  }
  if (quadruples.empty()) diags.add(file, 0, 0, "task net '" + name + "' has no quadruples");
  if (conditions.size() > 64)
    diags.add(file, 0, 0, "task net '" + name + "' declares more than 64 conditions");
  for (const auto& q : quadruples) {
    const std::string where = fmt::format("quadruple <{}, {}{}{}, {}, {}>", q.start, q.event,
                                          q.event.empty() || q.guard.empty() ? "" : " & ", q.guard,
                                          q.action.empty() ? "-" : q.action, q.end);
    if (q.start.empty() || q.end.empty()) diags.add(file, 0, 0, where + ": a state is missing");
    if (q.event.empty() && q.guard.empty()) {
      diags.add(file, 0, 0, where + ": no transition condition");
    }
    if (!q.event.empty() && q.event != "Grasp" && q.event != "Release") {
      diags.add(file, 0, 0, where + ": unknown event '" + q.event + "' (Grasp or Release)");
    }
    if (!q.guard.empty()) {
      const auto* c = condition(q.guard);
      if (!c) {
        diags.add(file, 0, 0, where + ": condition '" + q.guard + "' is not declared");
      } else if (c->kind != ConditionDecl::Kind::kPosition) {
        diags.add(file, 0, 0, where + ": '" + q.guard + "' is an event, not a position condition");
      }
    }
  }
}

bool operator==(const TaskNet& a, const TaskNet& b) {
  auto qa = a.quadruples;
  auto qb = b.quadruples;
  std::sort(qa.begin(), qa.end());
  std::sort(qb.begin(), qb.end());
  return a.initial_state == b.initial_state && a.conditions == b.conditions && qa == qb;
}

PtNet TaskNet::compile() const {
  PtNet net;
  net.id = name;
  net.name = name;
  std::string conds =
      std::string("<toolspecific tool=\"") + kTool + "\" version=\"1\"><conditions>";
  for (const auto& c : conditions) {
    conds += "<condition id=\"" + xml_escaped(c.name) + "\"";
    if (c.kind == ConditionDecl::Kind::kEvent) conds += " kind=\"event\"";
    if (!c.exclusive_group.empty())
      conds += " exclusiveGroup=\"" + xml_escaped(c.exclusive_group) + "\"";
    if (c.fallback) conds += " default=\"true\"";
    conds += "/>";
  }
  conds += "</conditions>";
  if (!composite_initial_state.empty()) {
    conds += "<compositeInitialState>" + xml_escaped(composite_initial_state) +
             "</compositeInitialState>";
  }
  for (const auto& k : object_kinds) conds += "<objectKind>" + xml_escaped(k) + "</objectKind>";
  conds += "</toolspecific>";
  net.tool_specific.push_back({kTool, "1", conds});
  for (const auto& s : states()) net.add_place(s, s == initial_state ? 1 : 0, s);
  for (std::size_t i = 0; i < quadruples.size(); ++i) {
    const auto& q = quadruples[i];
    const auto t = net.add_transition("q" + std::to_string(i + 1),
                                      q.action.empty() ? "q" + std::to_string(i + 1) : q.action);
    net.add_input(t, *net.find_place(q.start));
    net.add_output(t, *net.find_place(q.end));
    std::string ts = std::string("<toolspecific tool=\"") + kTool + "\" version=\"1\">";
    if (!q.event.empty()) ts += "<event>" + xml_escaped(q.event) + "</event>";
    if (!q.guard.empty()) ts += "<guard>" + xml_escaped(q.guard) + "</guard>";
    if (!q.action.empty()) ts += "<action>" + xml_escaped(q.action) + "</action>";
    ts += "</toolspecific>";
    net.transitions[t].tool_specific.push_back({kTool, "1", ts});
    if (q.action.empty()) {
      // Generic tools (ProM, pm4py) then treat a quadruple without an action as silent.
      net.transitions[t].tool_specific.push_back(
          {"ProM", "6.4", R"(<toolspecific tool="ProM" version="6.4" activity="$invisible$"/>)"});
    }
  }
  return net;
}

namespace {

std::string text_of(const tinyxml2::XMLElement* e) {
  return std::string(e && e->GetText() ? e->GetText() : "");
}

/// The net's own TaskDeduction data: its conditions, the state of a new composite, the kinds
/// of objects it is for.
void read_net_data(const PtNet& net, TaskNet& tn) {
  for (const auto& ts : net.tool_specific) {
    if (ts.tool != kTool) continue;
    tinyxml2::XMLDocument doc;
    if (doc.Parse(ts.xml.c_str()) != tinyxml2::XML_SUCCESS) continue;
    const auto* root = doc.RootElement();
    if (const auto* cs = root->FirstChildElement("conditions")) {
      for (auto* c = cs->FirstChildElement("condition"); c;
           c = c->NextSiblingElement("condition")) {
        ConditionDecl d;
        d.name = c->Attribute("id") ? c->Attribute("id") : "";
        d.kind = c->Attribute("kind", "event") ? ConditionDecl::Kind::kEvent
                                               : ConditionDecl::Kind::kPosition;
        d.exclusive_group = c->Attribute("exclusiveGroup") ? c->Attribute("exclusiveGroup") : "";
        d.fallback = c->Attribute("default", "true") != nullptr;
        tn.conditions.push_back(std::move(d));
      }
    }
    tn.composite_initial_state = text_of(root->FirstChildElement("compositeInitialState"));
    for (auto* k = root->FirstChildElement("objectKind"); k;
         k = k->NextSiblingElement("objectKind")) {
      tn.object_kinds.push_back(text_of(k));
    }
  }
}

/// Each transition's quadruple (start, event, guard, action, end); false if none carries
/// TaskDeduction data.
bool read_quadruples(const PtNet& net, const std::string& file, TaskNet& tn,
                     core::Diagnostics& diags) {
  bool any = false;
  for (const auto& t : net.transitions) {
    const ToolSpecific* mine = nullptr;
    for (const auto& ts : t.tool_specific) {
      if (ts.tool == kTool) mine = &ts;
    }
    if (!mine) {
      diags.add(file, 0, 0, "transition " + t.id + " carries no TaskDeduction data");
      continue;
    }
    any = true;
    if (t.pre.size() != 1 || t.post.size() != 1 || t.pre[0].weight != 1 || t.post[0].weight != 1) {
      diags.add(file, 0, 0,
                "transition " + t.id +
                    " is not a quadruple: it must take one token from one state "
                    "and put one in one state");
      continue;
    }
    tinyxml2::XMLDocument doc;
    doc.Parse(mine->xml.c_str());
    const auto* root = doc.RootElement();
    Quadruple q;
    q.start = net.places[t.pre[0].place].id;
    q.end = net.places[t.post[0].place].id;
    const std::string event = text_of(root ? root->FirstChildElement("event") : nullptr);
    q.event = canonical_event(event);
    if (!event.empty() && q.event.empty()) {
      diags.add(file, 0, 0, "transition " + t.id + ": unknown event '" + event + "'");
    }
    q.guard = text_of(root ? root->FirstChildElement("guard") : nullptr);
    q.action = text_of(root ? root->FirstChildElement("action") : nullptr);
    tn.quadruples.push_back(std::move(q));
  }
  return any;
}

}  // namespace

core::Result<TaskNet, core::Diagnostics> TaskNet::from_pt_net(const PtNet& net) {
  core::Diagnostics diags;
  const std::string file = net.id.empty() ? "net" : net.id;
  TaskNet tn;
  tn.name = net.name.empty() ? net.id : net.name;
  read_net_data(net, tn);
  if (!read_quadruples(net, file, tn, diags)) {
    core::Diagnostics none;
    none.add(file, 0, 0, "not a task net: no transition carries TaskDeduction data");
    return core::Failure{std::move(none)};
  }
  // States are the places; the initial state is the one marked place.
  std::vector<std::string> marked;
  for (const auto& p : net.places) {
    if (p.initial == 1) marked.push_back(p.id);
    if (p.initial > 1) diags.add(file, 0, 0, "place " + p.id + " holds more than one token");
  }
  if (marked.size() != 1) {
    diags.add(file, 0, 0,
              fmt::format("a task net marks exactly one state; this one marks {}", marked.size()));
  } else {
    tn.initial_state = marked[0];
  }
  for (auto& c : tn.conditions) {
    if (c.kind == ConditionDecl::Kind::kEvent) c.name = canonical_event(c.name);
  }
  tn.validate(file, diags);
  if (!diags.empty()) return core::Failure{std::move(diags)};
  return tn;
}

TaskNetReport analyse_task_net(const TaskNet& net, const PtNet& compiled,
                               const ReachabilityReport& r) {
  TaskNetReport out;
  out.name = net.name;
  const auto acts = net.actions();
  out.actions.assign(acts.begin(), acts.end());
  for (std::size_t i = 0; i < net.quadruples.size(); ++i) {
    for (std::size_t j = i + 1; j < net.quadruples.size(); ++j) {
      const auto& a = net.quadruples[i];
      const auto& b = net.quadruples[j];
      if (a.start == b.start && may_hold_together(net, a, b)) out.nondeterminism.push_back({a, b});
    }
  }
  // A state is a place; never marked means never reached.
  if (r.complete && r.place_bounds.size() == compiled.places.size()) {
    for (std::size_t p = 0; p < compiled.places.size(); ++p) {
      if (r.place_bounds[p] == 0) out.unreachable_states.push_back(compiled.places[p].id);
    }
  }
  return out;
}

namespace {

std::string describe(const Quadruple& q) {
  std::string cond = q.event;
  if (!q.guard.empty()) cond += (cond.empty() ? "" : " & ") + q.guard;
  return fmt::format("<{}, {}, {}, {}>", q.start, cond, q.action.empty() ? "-" : q.action, q.end);
}

}  // namespace

nlohmann::json task_net_json(const TaskNetReport& r) {
  nlohmann::json conflicts = nlohmann::json::array();
  for (const auto& c : r.nondeterminism) conflicts.push_back({describe(c.a), describe(c.b)});
  return {{"name", r.name},
          {"actions", r.actions},
          {"nondeterminism", conflicts},
          {"unreachable_states", r.unreachable_states}};
}

std::string task_net_text(const TaskNetReport& r) {
  std::string out =
      fmt::format("task net {}: generates {}\n", r.name,
                  r.actions.empty() ? "no action" : fmt::format("{}", fmt::join(r.actions, ", ")));
  if (r.nondeterminism.empty()) {
    out += "nondeterminism: none (every choice is between exclusive conditions)\n";
  }
  for (const auto& c : r.nondeterminism) {
    out += "nondeterminism: " + describe(c.a) + " and " + describe(c.b) +
           " can both fire: declare their conditions exclusive\n";
  }
  out += r.unreachable_states.empty()
             ? std::string("unreachable states: none\n")
             : fmt::format("unreachable states: {}\n", fmt::join(r.unreachable_states, ", "));
  return out;
}

// ---- CompiledTaskNet

core::Result<std::shared_ptr<const CompiledTaskNet>, core::Diagnostics> CompiledTaskNet::build(
    TaskNet net) {
  core::Diagnostics diags;
  net.validate(net.name, diags);
  if (!diags.empty()) return core::Failure{std::move(diags)};
  auto c = std::shared_ptr<CompiledTaskNet>(new CompiledTaskNet());
  c->states_ = net.states();
  const auto index_of = [&](const std::string& s) {
    return static_cast<StateId>(std::lower_bound(c->states_.begin(), c->states_.end(), s) -
                                c->states_.begin());
  };
  c->initial_ = index_of(net.initial_state);
  c->on_grasp_.resize(c->states_.size());
  c->on_release_.resize(c->states_.size());
  c->automatic_.resize(c->states_.size());
  for (std::size_t i = 0; i < net.quadruples.size(); ++i) {
    const auto& q = net.quadruples[i];
    Edge e{};
    e.quadruple = static_cast<std::uint16_t>(i);
    e.end = index_of(q.end);
    e.guard = -1;
    for (std::size_t k = 0; k < net.conditions.size(); ++k) {
      if (net.conditions[k].name == q.guard) e.guard = static_cast<std::int16_t>(k);
    }
    e.event = q.event.empty() ? -1 : static_cast<std::int8_t>(q.event == "Grasp" ? 0 : 1);
    e.has_action = !q.action.empty();
    auto& list = e.event < 0    ? c->automatic_[index_of(q.start)]
                 : e.event == 0 ? c->on_grasp_[index_of(q.start)]
                                : c->on_release_[index_of(q.start)];
    list.push_back(e);
  }
  c->net_ = std::move(net);
  for (const auto& d : c->net_.conditions) c->condition_decl_.push_back(&d);
  // Priority: guarded edges by their condition's declaration order, fallbacks after the rest of
  // their group, unguarded last.
  const auto rank = [&](const Edge& e) {
    if (e.guard < 0) return std::pair{2, 0};
    return std::pair{c->condition_decl_[static_cast<std::size_t>(e.guard)]->fallback ? 1 : 0,
                     static_cast<int>(e.guard)};
  };
  for (auto* lists : {&c->on_grasp_, &c->on_release_, &c->automatic_}) {
    for (auto& l : *lists) {
      std::stable_sort(l.begin(), l.end(),
                       [&](const Edge& a, const Edge& b) { return rank(a) < rank(b); });
    }
  }
  return std::shared_ptr<const CompiledTaskNet>(std::move(c));
}

std::optional<CompiledTaskNet::StateId> CompiledTaskNet::state(const std::string& name) const {
  const auto it = std::lower_bound(states_.begin(), states_.end(), name);
  if (it == states_.end() || *it != name) return std::nullopt;
  return static_cast<StateId>(it - states_.begin());
}

const CompiledTaskNet::Edge* CompiledTaskNet::choose(const std::vector<Edge>& edges,
                                                     ConditionEvaluator& eval, std::uint64_t& asked,
                                                     std::uint64_t& held) const {
  const auto ask = [&](std::size_t k) {
    const std::uint64_t bit = std::uint64_t{1} << k;
    if (!(asked & bit)) {
      asked |= bit;
      if (eval.holds(condition_decl_[k]->name)) held |= bit;
    }
    return (held & bit) != 0;
  };
  for (const auto& e : edges) {
    if (e.guard < 0) return &e;
    const auto k = static_cast<std::size_t>(e.guard);
    const ConditionDecl& d = *condition_decl_[k];
    if (!d.fallback) {
      if (ask(k)) return &e;
      continue;
    }
    // A fallback holds when no other condition of its group does.
    bool other = false;
    for (std::size_t j = 0; j < condition_decl_.size() && !other; ++j) {
      if (j != k && condition_decl_[j]->exclusive_group == d.exclusive_group &&
          condition_decl_[j]->kind == ConditionDecl::Kind::kPosition) {
        other = ask(j);
      }
    }
    if (!other) return &e;
  }
  return nullptr;
}

CompiledTaskNet::Trace CompiledTaskNet::on_event(StateId state, LogicalEvent event,
                                                 ConditionEvaluator& eval) const {
  Trace t;
  t.state = state;
  std::uint64_t asked = 0;
  std::uint64_t held = 0;
  const auto& first = event == LogicalEvent::kGrasp ? on_grasp_[state] : on_release_[state];
  const Edge* e = choose(first, eval, asked, held);
  if (!e) return t;
  t.accepted = true;
  // Each quadruple fires at most once per event, so a cycle of automatic quadruples ends.
  for (std::size_t n = 0; e && n <= net_.quadruples.size(); ++n) {
    t.state = e->end;
    ++t.steps;
    if (e->has_action && t.action_count < kMaxActionsPerEvent)
      t.actions[t.action_count++] = e->quadruple;
    e = choose(automatic_[t.state], eval, asked, held);
  }
  return t;
}

}  // namespace mrs::deduction
