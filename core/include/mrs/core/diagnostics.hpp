#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mrs/core/result.hpp"

namespace mrs::core {

/// One problem found in an input file, located for a person: `file:line:column: message`.
/// Line and column are 1-based; 0 means unknown (and is left out of the text).
struct Diagnostic {
  std::string file;
  int line = 0;
  int column = 0;
  std::string message;

  [[nodiscard]] std::string to_string() const;
};

/// Every problem found in one load. Parsers collect all of them before giving up, so a person
/// fixes a file in one pass; a load that found any returns no partial result.
class Diagnostics {
 public:
  void add(std::string file, int line, int column, std::string message) {
    items_.push_back({std::move(file), line, column, std::move(message)});
  }
  void add(Diagnostic d) { items_.push_back(std::move(d)); }

  [[nodiscard]] bool empty() const noexcept { return items_.empty(); }
  [[nodiscard]] std::size_t size() const noexcept { return items_.size(); }
  [[nodiscard]] const std::vector<Diagnostic>& items() const noexcept { return items_; }
  /// All diagnostics, one per line.
  [[nodiscard]] std::string to_string() const;

 private:
  std::vector<Diagnostic> items_;
};

}  // namespace mrs::core

namespace mrs::core {

/// The largest text file a loader reads (scenarios, task nets, patterns, PNML, URDF): 64 MiB.
inline constexpr std::uintmax_t kMaxTextFileBytes = 64U << 20;

/// The whole content of a regular file of at most kMaxTextFileBytes, or a diagnostic saying why
/// it cannot be read (missing, a device or folder, too large, unreadable).
[[nodiscard]] Result<std::string, Diagnostics> read_text_file(const std::string& path);

}  // namespace mrs::core
