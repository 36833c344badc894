#include "mrs/planner/pattern.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>

#include "mrs/core/spelling.hpp"
#include "mrs/core/yaml_reader.hpp"

namespace mrs::planner {
namespace {

using core::Error;
using core::Failure;

/// Parses expression text; variables resolve through `var` (-1: unknown).
class ExprParser {
 public:
  ExprParser(const std::string& text, const Library& lib,
             std::function<int(const std::string&)> var)
      : s_(text), lib_(lib), var_(std::move(var)) {}

  core::Result<Expr, std::string> parse() {
    auto e = term();
    if (!e) return e;
    skip();
    if (i_ != s_.size())
      return Failure{std::string("unexpected '") + s_.substr(i_) + "' in '" + s_ + "'"};
    return e;
  }

 private:
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  static bool word_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '?' || c == '.' ||
           c == '-' || c == '+' || c == '/';
  }
  core::Result<Expr, std::string> term() {
    skip();
    const std::size_t start = i_;
    if (i_ < s_.size() && (s_[i_] == '\'' || s_[i_] == '"')) {
      const char q = s_[i_++];
      const auto end = s_.find(q, i_);
      if (end == std::string::npos) return Failure{"unterminated quote in '" + s_ + "'"};
      Expr e;
      e.literal = Value(s_.substr(i_, end - i_));
      e.text = s_.substr(start, end + 1 - start);
      i_ = end + 1;
      return e;
    }
    while (i_ < s_.size() && word_char(s_[i_])) ++i_;
    const std::string word = s_.substr(start, i_ - start);
    if (word.empty()) return Failure{"expected a value in '" + s_ + "'"};
    Expr e;
    e.text = word;
    skip();
    if (i_ < s_.size() && s_[i_] == '(') {
      ++i_;
      e.kind = Expr::Kind::kCall;
      e.function = lib_.function(word);
      if (!e.function) {
        std::string msg = "unknown function '" + word + "'";
        if (auto near = core::closest_match(word, lib_.function_names()))
          msg += "; did you mean '" + *near + "'?";
        return Failure{msg};
      }
      skip();
      if (i_ < s_.size() && s_[i_] == ')') {
        ++i_;
      } else {
        for (;;) {
          auto a = term();
          if (!a) return a;
          e.args.push_back(std::move(*a));
          skip();
          if (i_ < s_.size() && s_[i_] == ',') {
            ++i_;
            continue;
          }
          if (i_ < s_.size() && s_[i_] == ')') {
            ++i_;
            break;
          }
          return Failure{"expected ',' or ')' in '" + s_ + "'"};
        }
      }
      if (e.args.size() != e.function->params.size()) {
        return Failure{word + " takes " + std::to_string(e.function->params.size()) +
                       " argument(s), not " + std::to_string(e.args.size())};
      }
      e.text = s_.substr(start, i_ - start);
      return e;
    }
    if (word[0] == '?') {
      e.kind = Expr::Kind::kVariable;
      e.variable = var_(word);
      if (e.variable < 0)
        return Failure{"variable '" + word + "' is not declared (above this use)"};
      return e;
    }
    e.kind = Expr::Kind::kLiteral;
    char* end = nullptr;
    const double d = std::strtod(word.c_str(), &end);
    if (end && *end == '\0' &&
        (std::isdigit(static_cast<unsigned char>(word[0])) || word[0] == '-')) {
      e.literal = Value(d);
    } else if (word == "true" || word == "false") {
      e.literal = Value(word == "true");
    } else {
      e.literal = Value(word);
    }
    return e;
  }

  std::string s_;
  std::size_t i_ = 0;
  const Library& lib_;
  std::function<int(const std::string&)> var_;
};

void collect_vars(const Expr& e, std::vector<int>& out) {
  if (e.kind == Expr::Kind::kVariable &&
      std::find(out.begin(), out.end(), e.variable) == out.end()) {
    out.push_back(e.variable);
  }
  for (const auto& a : e.args) collect_vars(a, out);
}

/// Reads one pattern file. References to other patterns are checked by the set.
class PatternReader {
 public:
  PatternReader(std::string file, const Library& lib) : r_(std::move(file)), lib_(lib) {}

  std::optional<Pattern> read(const std::string& text) {
    auto doc = r_.parse(text);
    if (!doc) return std::nullopt;
    const YAML::Node root = *doc;
    if (!root.IsMap()) {
      r_.diagnostics().add(
          r_.file(), 1, 1,
          "a pattern file is a mapping with pattern, variables, unary, binary and steps");
      return std::nullopt;
    }
    r_.check_keys(root,
                  {"pattern", "description", "variables", "reserve", "unary", "binary", "steps"},
                  "a pattern");
    p_.file = r_.file();
    p_.name = r_.text(root, "pattern");
    p_.description = r_.text(root, "description", false);
    read_variables(root["variables"], root);
    for (const auto& v : r_.texts(root, "reserve")) {
      const int i = p_.variable(v);
      if (i < 0) {
        r_.error(root["reserve"], "reserve names '" + v + "', which is not a variable");
      } else {
        p_.reserve.push_back(i);
      }
    }
    if (const auto u = root["unary"]) {
      if (!u.IsSequence()) {
        r_.error(u, "unary must be a list of constraints");
      } else {
        for (const auto& c : u) read_constraint(c, "");
      }
    }
    if (const auto b = root["binary"]) {
      if (!b.IsSequence()) {
        r_.error(b, "binary must be a list of groups: {group: ?variable, constraints: [...]}");
      } else {
        for (const auto& g : b) {
          if (!g.IsMap()) {
            r_.error(g, "a group is {group: ?variable, constraints: [...]}");
            continue;
          }
          r_.check_keys(g, {"group", "constraints"}, "a binary group");
          const auto var = r_.text(g, "group");
          if (!var.empty() && p_.variable(var) < 0)
            r_.error(g["group"], "group variable '" + var + "' is not declared");
          const auto cs = g["constraints"];
          if (!cs || !cs.IsSequence()) {
            r_.error(g, "a group needs a list of constraints");
            continue;
          }
          for (const auto& c : cs) read_constraint(c, var.empty() ? "?" : var);
        }
      }
    }
    read_steps(root["steps"], root);
    if (!r_.ok()) return std::nullopt;
    return std::move(p_);
  }

  core::Diagnostics& diagnostics() { return r_.diagnostics(); }
  /// Invocations to check once every pattern is loaded: (node, pattern, bound names).
  struct Invocation {
    YAML::Node at;
    std::string pattern;
    std::vector<std::string> names;
  };
  std::vector<Invocation> invocations;
  core::YamlReader& reader() { return r_; }

  std::optional<Expr> expr(const YAML::Node& n, const std::string& what, int visible) {
    if (!n || !n.IsScalar()) {
      r_.error(n, what + " must be a value or an expression");
      return std::nullopt;
    }
    return expr_text(n.Scalar(), n, what, visible);
  }

  std::optional<Expr> expr_text(const std::string& text, const YAML::Node& at,
                                const std::string& what, int visible) {
    auto var = [&](const std::string& name) {
      const int i = p_.variable(name);
      return i >= 0 && i < visible ? i : -1;
    };
    auto e = ExprParser(text, lib_, var).parse();
    if (!e) {
      r_.error(at, what + ": " + e.error());
      return std::nullopt;
    }
    return std::move(*e);
  }

  /// "a, f(b, c)" -> {"a", "f(b, c)"}: commas inside parentheses do not split.
  static std::vector<std::string> split_top_level(const std::string& s) {
    std::vector<std::string> out;
    std::string item;
    int depth = 0;
    for (char c : s + ",") {
      if (c == ',' && depth == 0) {
        const auto b = item.find_first_not_of(" \t");
        const auto e = item.find_last_not_of(" \t");
        out.push_back(b == std::string::npos ? std::string() : item.substr(b, e - b + 1));
        item.clear();
        continue;
      }
      depth += c == '(' ? 1 : c == ')' ? -1 : 0;
      item += c;
    }
    return out;
  }

 private:
  int all() const { return static_cast<int>(p_.variables.size()); }

  void read_variables(const YAML::Node& list, const YAML::Node& root) {
    if (!list || !list.IsSequence()) {
      r_.error(list ? list : root,
               "variables must be a list of {name: ?x, input|value|candidates: ...}");
      return;
    }
    for (const auto& v : list) {
      if (!v.IsMap()) {
        r_.error(v, "a variable is {name: ?x, input: true | value: expr | candidates: expr}");
        continue;
      }
      r_.check_keys(v, {"name", "input", "default", "value", "candidates", "doc"}, "a variable");
      VariableDecl d;
      d.name = r_.text(v, "name");
      if (d.name.empty()) continue;
      if (d.name[0] != '?')
        r_.error(v["name"], "a variable's name starts with '?': '?" + d.name + "'");
      if (p_.variable(d.name) >= 0)
        r_.error(v["name"], "variable '" + d.name + "' is declared twice");
      const int sources = (v["input"] ? 1 : 0) + (v["value"] ? 1 : 0) + (v["candidates"] ? 1 : 0);
      if (sources != 1) {
        r_.error(v, "variable '" + d.name + "' needs exactly one of input, value, candidates");
        continue;
      }
      const int visible = all();
      if (v["input"]) {
        d.source = VariableDecl::Source::kInput;
        if (v["default"]) {
          if (auto e = expr(v["default"], "default of " + d.name, 0)) {
            if (e->kind != Expr::Kind::kLiteral) {
              r_.error(v["default"], "a default is a literal");
            } else {
              d.fallback = e->literal;
            }
          }
        }
      } else {
        d.source = v["value"] ? VariableDecl::Source::kValue : VariableDecl::Source::kCandidates;
        const auto node = v["value"] ? v["value"] : v["candidates"];
        if (auto e = expr(node, "variable " + d.name, visible)) {
          d.expr = std::move(*e);
          collect_vars(d.expr, d.depends_on);
          const bool is_set = d.expr.kind == Expr::Kind::kCall && d.expr.function->set;
          if (d.source == VariableDecl::Source::kCandidates && !is_set) {
            r_.error(node, "candidates of " + d.name + " must come from a set function (" +
                               d.expr.text + " gives one value)");
          }
          if (d.source == VariableDecl::Source::kValue && is_set) {
            r_.error(node, d.expr.text + " gives a set: use 'candidates:' for " + d.name);
          }
        }
      }
      p_.variables.push_back(std::move(d));
    }
  }

  void read_constraint(const YAML::Node& c, const std::string& group) {
    if (!c.IsMap()) {
      r_.error(c, "a constraint is {constraint: Name, args: [...], rule: {...}, bypass: false}");
      return;
    }
    r_.check_keys(c, {"constraint", "args", "rule", "bypass", "doc"}, "a constraint");
    ConstraintUse u;
    u.name = r_.text(c, "constraint");
    u.group = group;
    u.def = lib_.constraint(u.name);
    if (u.def) u.name = u.def->name;  // a thesis name reads as MRS's
    if (!u.name.empty() && !u.def) {
      std::string msg = "unknown constraint '" + u.name + "'";
      if (auto near = core::closest_match(u.name, lib_.constraint_names()))
        msg += "; did you mean '" + *near + "'?";
      r_.error(c["constraint"], msg);
    }
    const auto args = c["args"];
    if (!args || !(args.IsSequence() || args.IsScalar())) {
      r_.error(args ? args : c, "constraint " + u.name + " needs args: ?a, ?b");
    } else {
      std::vector<std::string> texts;
      if (args.IsScalar()) {
        texts = split_top_level(args.Scalar());
      } else {
        for (const auto& a : args) texts.push_back(a.IsScalar() ? a.Scalar() : std::string());
      }
      for (const auto& t : texts) {
        if (auto e = expr_text(t, args, "an argument of " + u.name, all())) {
          collect_vars(*e, u.reads);
          u.args.push_back(std::move(*e));
        }
      }
      if (u.def && u.args.size() != u.def->params.size()) {
        r_.error(args, u.name + " takes " + std::to_string(u.def->params.size()) +
                           " argument(s) (" + join(u.def->params) + "), not " +
                           std::to_string(u.args.size()));
      }
    }
    u.bypassable = r_.flag(c, "bypass", false);
    read_rule(c["rule"], c, u);
    p_.constraints.push_back(std::move(u));
  }

  static std::string join(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
    return out;
  }

  void read_rule(const YAML::Node& r, const YAML::Node& at, ConstraintUse& u) {
    if (!r || !r.IsMap()) {
      r_.error(r ? r : at, "constraint " + u.name +
                               " needs a rule: {reassign: [?var]}, {invoke: pattern, bind: {...}} "
                               "or {ask_user: message}");
      return;
    }
    r_.check_keys(r, {"reassign", "invoke", "bind", "ask_user"}, "a rule");
    const int kinds = (r["reassign"] ? 1 : 0) + (r["invoke"] ? 1 : 0) + (r["ask_user"] ? 1 : 0);
    if (kinds != 1) {
      r_.error(r, "a rule is exactly one of reassign, invoke, ask_user");
      return;
    }
    if (r["reassign"]) {
      u.rule.kind = Rule::Kind::kReassign;
      for (const auto& v : r_.texts(r, "reassign")) {
        const int i = p_.variable(v);
        if (i < 0) {
          r_.error(r["reassign"], "reassign names '" + v + "', which is not a variable");
        } else if (p_.variables[static_cast<std::size_t>(i)].source ==
                   VariableDecl::Source::kValue) {
          r_.error(r["reassign"],
                   v + " has a single value; only candidates and inputs can be reassigned");
        } else {
          u.rule.reassign.push_back(i);
        }
      }
    } else if (r["invoke"]) {
      u.rule.kind = Rule::Kind::kInvoke;
      u.rule.pattern = r_.text(r, "invoke");
      Invocation inv{r["invoke"], u.rule.pattern, {}};
      if (const auto b = r["bind"]) {
        if (!b.IsMap()) {
          r_.error(b, "bind maps the invoked pattern's inputs to expressions");
        } else {
          for (const auto& kv : b) {
            const auto name = kv.first.Scalar();
            if (auto e = expr(kv.second, "binding of " + name, all())) {
              inv.names.push_back(name);
              collect_vars(*e, u.rule.reads);
              u.rule.bind.emplace_back(name, std::move(*e));
            }
          }
        }
      }
      invocations.push_back(std::move(inv));
    } else {
      u.rule.kind = Rule::Kind::kAskUser;
      u.rule.message = r_.text(r, "ask_user");
    }
  }

  void read_steps(const YAML::Node& list, const YAML::Node& root) {
    if (!list || !list.IsSequence()) {
      r_.error(list ? list : root,
               "steps must be a list of {robot: ..., do: move_to|grasp|release|hold|weld, ...}");
      return;
    }
    std::set<std::string> labels;  // the ids of the steps read so far
    for (const auto& s : list) {
      if (!s.IsMap()) {
        r_.error(s, "a step is a mapping {robot: ..., do: ...}");
        continue;
      }
      read_step(s, labels);
    }
  }

  void read_step(const YAML::Node& s, std::set<std::string>& labels) {
    r_.check_keys(s,
                  {"id", "robot", "do", "object", "other", "composite", "duration_s", "at", "grip",
                   "weld_point", "home", "approach", "when", "after"},
                  "a step");
    StepTemplate t;
    t.label = r_.text(s, "id", false);
    const auto kind = r_.text(s, "do");
    const auto k = kind_of(s, kind);
    if (!k) return;
    t.kind = *k;
    need(s, kind, "robot", t.robot);
    read_step_arguments(s, kind, t);
    if (s["when"]) {
      if (auto e = expr(s["when"], "step when", all())) t.when = std::move(*e);
    }
    if (s["after"]) {
      t.after = r_.texts(s, "after");
      check_after(s["after"], *t.after, labels);
    }
    if (!t.label.empty() && !labels.insert(t.label).second)
      r_.error(s["id"], "step id '" + t.label + "' is used twice");
    p_.steps.push_back(std::move(t));
  }

  /// The kind the step's `do` names; an unknown one is an error that names the nearest.
  std::optional<StepKind> kind_of(const YAML::Node& s, const std::string& kind) {
    const auto k = core::step_kind(kind);
    if (!k && !kind.empty()) {
      const auto& kinds = core::step_kind_names();
      std::string msg =
          "unknown step '" + kind + "' (" + fmt::format("{}", fmt::join(kinds, ", ")) + ")";
      if (auto near = core::closest_match(kind, kinds)) msg += "; did you mean '" + *near + "'?";
      r_.error(s["do"], msg);
    }
    return k;
  }

  /// The expression under `key` of step `s` (a `kind` step) into `out`; an error if missing.
  void need(const YAML::Node& s, const std::string& kind, const char* key, Expr& out) {
    if (!s[key]) {
      r_.error(s, std::string("a ") + kind + " step needs '" + key + "'");
      return;
    }
    if (auto e = expr(s[key], std::string("step ") + key, all())) out = std::move(*e);
  }

  /// What a step of `t.kind` takes besides its robot.
  void read_step_arguments(const YAML::Node& s, const std::string& kind, StepTemplate& t) {
    switch (t.kind) {
      case StepKind::kMoveTo:
        t.weld_point = r_.flag(s, "weld_point", false);
        t.home = r_.flag(s, "home", false);
        t.approach = r_.flag(s, "approach", false);
        if (t.home) break;
        need(s, kind, "object", t.object);
        if (t.weld_point) {
          need(s, kind, "other", t.other);
        } else {
          need(s, kind, "at", t.at);
          need(s, kind, "grip", t.grip);
        }
        break;
      case StepKind::kGrasp:
        need(s, kind, "object", t.object);
        break;
      case StepKind::kRelease:
        break;
      case StepKind::kHold:
        t.duration_s = r_.number(s, "duration_s", 0, "s");
        break;
      case StepKind::kWeld:
        need(s, kind, "object", t.object);
        need(s, kind, "other", t.other);
        need(s, kind, "composite", t.composite);
        t.duration_s = r_.number(s, "duration_s", 0, "s");
        break;
    }
  }

  /// A step's `after` list (at node `at`): "repairs", "repairs:<constraint>" of the pattern, or
  /// the id of an earlier step (one of `labels`). A constraint named by an alias is renamed.
  void check_after(const YAML::Node& at, std::vector<std::string>& after,
                   const std::set<std::string>& labels) {
    for (auto& a : after) {
      if (a == "repairs") continue;
      if (a.rfind("repairs:", 0) == 0) {
        const auto* def = lib_.constraint(a.substr(8));
        if (def) a = "repairs:" + def->name;
        const auto c = a.substr(8);
        if (std::none_of(p_.constraints.begin(), p_.constraints.end(),
                         [&](const auto& u) { return u.name == c; })) {
          r_.error(at, "'" + a + "': the pattern has no constraint " + c);
        }
      } else if (!labels.count(a)) {
        r_.error(at, "'" + a + "' is not the id of an earlier step");
      }
    }
  }

  core::YamlReader r_;
  const Library& lib_;
  Pattern p_;
};

core::Result<std::vector<DispatchRule>, core::Diagnostics> read_dispatch(const std::string& file,
                                                                         const std::string& text,
                                                                         const Library& lib) {
  core::YamlReader r(file);
  std::vector<DispatchRule> out;
  auto doc = r.parse(text);
  if (doc) {
    const YAML::Node root = *doc;
    if (!root.IsMap() || !root["dispatch"] || !root["dispatch"].IsSequence()) {
      r.error(root, "a dispatch file is {dispatch: [{task: ..., pattern: ..., bind: {...}}, ...]}");
    } else {
      r.check_keys(root, {"dispatch"}, "a dispatch file");
      for (const auto& d : root["dispatch"]) {
        if (!d.IsMap()) {
          r.error(d, "a dispatch rule is {task, kind, destination, pattern, bind}");
          continue;
        }
        r.check_keys(d, {"task", "kind", "destination", "pattern", "bind"}, "a dispatch rule");
        DispatchRule rule;
        rule.task = r.text(d, "task");
        rule.kind = r.text(d, "kind", false);
        rule.destination = r.text(d, "destination", false);
        rule.pattern = r.text(d, "pattern");
        {
          const auto at = d["pattern"] ? d["pattern"] : d;
          if (!at.Mark().is_null()) {
            rule.line = at.Mark().line + 1;
            rule.column = at.Mark().column + 1;
          }
        }
        if (const auto b = d["bind"]; b && b.IsMap()) {
          for (const auto& kv : b) {
            if (!kv.second.IsScalar()) {
              r.error(kv.second, "a binding is an expression");
              continue;
            }
            auto e =
                ExprParser(kv.second.Scalar(), lib, [](const std::string&) { return -1; }).parse();
            if (!e) {
              r.error(kv.second, "binding of " + kv.first.Scalar() + ": " + e.error());
              continue;
            }
            rule.bind.emplace_back(kv.first.Scalar(), std::move(*e));
          }
        } else if (b) {
          r.error(b, "bind maps the pattern's inputs to expressions");
        }
        out.push_back(std::move(rule));
      }
    }
  }
  if (!r.ok()) return Failure{std::move(r.diagnostics())};
  return out;
}

}  // namespace

int Pattern::variable(const std::string& var) const {
  for (std::size_t i = 0; i < variables.size(); ++i) {
    if (variables[i].name == var) return static_cast<int>(i);
  }
  return -1;
}

core::Result<PatternSet, core::Diagnostics> PatternSet::parse(
    const std::vector<std::pair<std::string, std::string>>& pattern_texts,
    const std::pair<std::string, std::string>& dispatch_text, const Library& lib) {
  core::Diagnostics diags;
  PatternSet set;
  std::vector<std::pair<std::string, std::vector<PatternReader::Invocation>>> pending;
  std::map<std::string, std::string> where;
  for (const auto& [file, text] : pattern_texts) {
    PatternReader reader(file, lib);
    auto p = reader.read(text);
    for (const auto& d : reader.diagnostics().items()) diags.add(d);
    if (!p) continue;
    if (set.patterns_.count(p->name)) {
      diags.add(file, 0, 0, "pattern '" + p->name + "' is also defined in " + where[p->name]);
      continue;
    }
    where[p->name] = file;
    pending.emplace_back(file, std::move(reader.invocations));
    auto name = p->name;
    set.patterns_.emplace(std::move(name), std::make_shared<const Pattern>(std::move(*p)));
  }
  auto check_target = [&](const std::string& file, const YAML::Node* at, int line, int col,
                          const std::string& pattern, const std::vector<std::string>& names) {
    auto pos = [&]() {
      if (at && !at->Mark().is_null()) return std::pair{at->Mark().line + 1, at->Mark().column + 1};
      return std::pair{line, col};
    }();
    const auto* target = set.find(pattern);
    if (!target) {
      std::string msg = "no pattern '" + pattern + "' is loaded";
      if (auto near = core::closest_match(pattern, set.names()))
        msg += "; did you mean '" + *near + "'?";
      diags.add(file, pos.first, pos.second, msg);
      return;
    }
    for (const auto& n : names) {
      const int i = target->variable(n);
      if (i < 0 ||
          target->variables[static_cast<std::size_t>(i)].source != VariableDecl::Source::kInput) {
        diags.add(file, pos.first, pos.second, "pattern " + pattern + " has no input '" + n + "'");
      }
    }
    for (const auto& v : target->variables) {
      if (v.source == VariableDecl::Source::kInput && !v.fallback &&
          std::find(names.begin(), names.end(), v.name) == names.end()) {
        diags.add(file, pos.first, pos.second,
                  "pattern " + pattern + " needs input '" + v.name + "'");
      }
    }
  };
  for (const auto& [file, invs] : pending) {
    for (const auto& inv : invs) check_target(file, &inv.at, 0, 0, inv.pattern, inv.names);
  }
  auto dispatch = read_dispatch(dispatch_text.first, dispatch_text.second, lib);
  if (!dispatch) {
    for (const auto& d : dispatch.error().items()) diags.add(d);
  } else {
    for (const auto& rule : *dispatch) {
      std::vector<std::string> names;
      for (const auto& [n, e] : rule.bind) names.push_back(n);
      check_target(dispatch_text.first, nullptr, rule.line, rule.column, rule.pattern, names);
    }
    set.dispatch_ = std::move(*dispatch);
  }
  if (!diags.empty()) return Failure{std::move(diags)};
  return set;
}

core::Result<PatternSet, core::Diagnostics> PatternSet::load(
    const std::vector<std::string>& pattern_files, const std::string& dispatch_file,
    const Library& lib) {
  core::Diagnostics diags;
  std::vector<std::pair<std::string, std::string>> texts;
  for (const auto& f : pattern_files) {
    auto t = core::read_text_file(f);
    if (!t) {
      for (const auto& d : t.error().items()) diags.add(d);
      continue;
    }
    texts.emplace_back(f, std::move(*t));
  }
  auto d = core::read_text_file(dispatch_file);
  if (!d) {
    for (const auto& x : d.error().items()) diags.add(x);
  }
  if (!diags.empty()) return Failure{std::move(diags)};
  return parse(texts, {dispatch_file, *d}, lib);
}

core::Result<PatternSet, core::Diagnostics> PatternSet::load_dir(const std::string& dir,
                                                                 const Library& lib) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".yaml" && e.path().filename() != "dispatch.yaml")
      files.push_back(e.path().string());
  }
  if (ec) {
    core::Diagnostics d;
    d.add(dir, 0, 0, "cannot read the pattern directory: " + ec.message());
    return Failure{std::move(d)};
  }
  std::sort(files.begin(), files.end());
  return load(files, (std::filesystem::path(dir) / "dispatch.yaml").string(), lib);
}

const Pattern* PatternSet::find(const std::string& name) const {
  auto it = patterns_.find(name);
  return it == patterns_.end() ? nullptr : it->second.get();
}

std::vector<std::string> PatternSet::names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : patterns_) out.push_back(k);
  return out;
}

core::Result<std::vector<Value>> evaluate(const Expr& e, const std::vector<Value>& values,
                                          const EvalContext& ctx) {
  switch (e.kind) {
    case Expr::Kind::kLiteral:
      return std::vector<Value>{e.literal};
    case Expr::Kind::kVariable:
      return std::vector<Value>{values.at(static_cast<std::size_t>(e.variable))};
    case Expr::Kind::kCall:
      break;
  }
  Args args;
  args.reserve(e.args.size());
  for (const auto& a : e.args) {
    // Most arguments are variables or literals: no set to make for them.
    if (a.kind == Expr::Kind::kVariable) {
      args.push_back(values.at(static_cast<std::size_t>(a.variable)));
      continue;
    }
    if (a.kind == Expr::Kind::kLiteral) {
      args.push_back(a.literal);
      continue;
    }
    auto v = evaluate(a, values, ctx);
    if (!v) return v;
    if (v->size() != 1) return Failure{Error{a.text + " gives a set where one value is needed"}};
    args.push_back(std::move(v->front()));
  }
  return e.function->eval(args, ctx);
}

}  // namespace mrs::planner
