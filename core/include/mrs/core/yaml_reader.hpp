#pragma once

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <vector>

#include "mrs/core/diagnostics.hpp"

namespace mrs::core {

/// Reads a YAML input file for a person: every problem becomes a `file:line:column` diagnostic
/// (a missing key is reported at the mapping that lacks it), unknown keys get a "did you mean",
/// and reading goes on so one pass finds every problem. Used by the pattern and scenario loaders.
class YamlReader {
 public:
  explicit YamlReader(std::string file) : file_(std::move(file)) {}

  /// The document, or nothing (with a diagnostic) when the text is not YAML.
  std::optional<YAML::Node> parse(const std::string& text);

  /// Reports `message` at the place of `at`. A node with no place of its own (a key the map
  /// lacks: `map["name"]`) is reported at the last place the reader looked at, never thrown on.
  void error(const YAML::Node& at, const std::string& message);
  /// Reports each key of `map` not in `allowed`.
  void check_keys(const YAML::Node& map, const std::vector<std::string>& allowed,
                  const std::string& where);
  /// `map[key]` as a string; a missing required key is reported at `map`.
  std::string text(const YAML::Node& map, const std::string& key, bool required = true);
  /// `map[key]` as a number (`unit` names it in messages); `fallback` when absent.
  double number(const YAML::Node& map, const std::string& key, double fallback,
                const std::string& unit = "");
  bool flag(const YAML::Node& map, const std::string& key, bool fallback);
  /// A list of strings (a single string is a list of one).
  std::vector<std::string> texts(const YAML::Node& map, const std::string& key);
  /// A list of exactly `n` numbers, e.g. [x, y, z].
  std::optional<std::vector<double>> numbers(const YAML::Node& node, std::size_t n,
                                             const std::string& what);

  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] Diagnostics& diagnostics() noexcept { return diags_; }
  [[nodiscard]] bool ok() const noexcept { return diags_.empty(); }

 private:
  static YAML::Mark mark_of(const YAML::Node& n);
  void seen(const YAML::Node& n);  ///< remembers the place of a node the reader looked at

  std::string file_;
  Diagnostics diags_;
  YAML::Mark last_mark_ = YAML::Mark::null_mark();  ///< for errors at a node with no place
};

}  // namespace mrs::core
