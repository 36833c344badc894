#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mrs/core/diagnostics.hpp"
#include "mrs/core/plan.hpp"
#include "mrs/core/result.hpp"
#include "mrs/planner/library.hpp"
#include "mrs/planner/value.hpp"

namespace mrs::planner {

/// A term in a pattern file: a literal (`gripper`, `2.5`, `true`), a variable (`?object`) or a
/// call of a library function (`free_places(blocker_at(?object, ?goal_position))`).
struct Expr {
  enum class Kind { kLiteral, kVariable, kCall };
  Kind kind = Kind::kLiteral;
  Value literal;
  int variable = -1;  ///< index into the pattern's variables
  const FunctionDef* function = nullptr;
  std::vector<Expr> args;
  std::string text;  ///< as written
};

/// A constraint-net variable (thesis 4.3.1.1): assigned directly (an input bound by the
/// dispatcher or the invoking rule, or a single `value`) or indirectly (`candidates`, tried in
/// order; an input bound to a set becomes candidates too).
struct VariableDecl {
  enum class Source { kInput, kValue, kCandidates };
  std::string name;  ///< with its '?'
  Source source = Source::kInput;
  Expr expr;                      ///< value / candidates
  std::optional<Value> fallback;  ///< an input's default
  std::vector<int> depends_on;    ///< variables its expression reads
};

/// What the solver does about a constraint that does not hold (thesis 4.3.1.4).
struct Rule {
  enum class Kind { kReassign, kInvoke, kAskUser };
  Kind kind = Kind::kAskUser;
  std::vector<int> reassign;  ///< variables to advance, first to last (an odometer)
  std::string pattern;        ///< invoke: the pattern
  std::vector<std::pair<std::string, Expr>> bind;  ///< invoke: its inputs
  std::vector<int> reads;                          ///< invoke: variables its inputs read
  std::string message;                             ///< ask_user; `{?var}` is replaced by the value
};

struct ConstraintUse {
  const ConstraintDef* def = nullptr;
  std::string name;
  std::vector<Expr> args;
  Rule rule;
  bool bypassable = false;  ///< the operator may bypass it (thesis 6.1)
  std::string group;        ///< "" for unary, else the variable of the binary group
  std::vector<int> reads;   ///< variables its arguments read
};

using core::StepKind;  // core/plan.hpp
using core::to_string;

/// One step a pattern emits once its constraints hold.
struct StepTemplate {
  std::string label;
  StepKind kind = StepKind::kMoveTo;
  Expr robot;
  Expr object;            ///< grasp, weld: the object
  Expr other;             ///< weld: the second object
  Expr composite;         ///< weld: the new object's id
  double duration_s = 0;  ///< hold, weld
  // move_to targets: a grip point of `object` with the object at `at`, or the weld point of
  // `object` and `other` (`weld_point: true`); backed off when `approach`.
  Expr at;
  Expr grip;
  bool weld_point = false;
  bool home = false;  ///< move_to the robot's home tool pose (out of the way)
  bool approach = false;
  std::optional<Expr> when;  ///< emitted only when true
  /// Labels of this pattern's steps it waits for (default: the previous emitted step);
  /// "repairs" waits for every sub-plan, "repairs:<Constraint>" for those one caused.
  std::optional<std::vector<std::string>> after;
};

/// An action pattern (thesis 4.3.1): variables, unary constraints in order, binary constraints
/// in groups, a rule for each, and the steps it emits. Loaded from YAML (docs/patterns.md).
struct Pattern {
  std::string name;
  std::string description;
  std::string file;
  std::vector<VariableDecl> variables;
  std::vector<ConstraintUse> constraints;  ///< unary first, then the groups in order
  std::vector<int> reserve;                ///< robot variables reserved while sub-patterns plan
  std::vector<StepTemplate> steps;

  [[nodiscard]] int variable(const std::string& var) const;
};

/// Which pattern a task description goes to (the ActionDispatcher: by task, object kind,
/// destination; docs/patterns.md).
struct DispatchRule {
  std::string task;
  std::string kind;         ///< of the task's first object; "" for any
  std::string destination;  ///< a location kind the goal lies in; "" for any
  std::string pattern;
  std::vector<std::pair<std::string, Expr>> bind;
  int line = 0, column = 0;  ///< where its `pattern` is in dispatch.yaml (from 1)
};

/// Patterns by name and the dispatch table; references between them are checked on load.
class PatternSet {
 public:
  /// Loads every `*.yaml` pattern in `dir` and its `dispatch.yaml`.
  static core::Result<PatternSet, core::Diagnostics> load_dir(
      const std::string& dir, const Library& lib = Library::standard());
  /// Loads the given pattern files and dispatch file.
  static core::Result<PatternSet, core::Diagnostics> load(
      const std::vector<std::string>& pattern_files, const std::string& dispatch_file,
      const Library& lib = Library::standard());
  /// From texts (for tests): `files` maps a file name to its content.
  static core::Result<PatternSet, core::Diagnostics> parse(
      const std::vector<std::pair<std::string, std::string>>& pattern_texts,
      const std::pair<std::string, std::string>& dispatch_text,
      const Library& lib = Library::standard());

  [[nodiscard]] const Pattern* find(const std::string& name) const;
  [[nodiscard]] const std::vector<DispatchRule>& dispatch() const noexcept { return dispatch_; }
  [[nodiscard]] std::vector<std::string> names() const;

 private:
  std::map<std::string, std::shared_ptr<const Pattern>> patterns_;
  std::vector<DispatchRule> dispatch_;
};

/// Evaluates an expression; variables take `values` (one value each).
[[nodiscard]] core::Result<std::vector<Value>> evaluate(const Expr& e,
                                                        const std::vector<Value>& values,
                                                        const EvalContext& ctx);

}  // namespace mrs::planner
