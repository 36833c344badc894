#include "mrs/core/diagnostics.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace mrs::core {

std::string Diagnostic::to_string() const {
  std::string out = file;
  if (line > 0) {
    out += ':' + std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  out += ": " + message;
  return out;
}

std::string Diagnostics::to_string() const {
  std::string out;
  for (const auto& d : items_) out += d.to_string() + '\n';
  return out;
}

}  // namespace mrs::core

namespace mrs::core {

Result<std::string, Diagnostics> read_text_file(const std::string& path) {
  const auto fail = [&](const std::string& why) {
    Diagnostics d;
    d.add(path, 0, 0, why);
    return Failure{std::move(d)};
  };
  // Only a regular file of a sensible size: a name such as /dev/zero or /dev/stdin in a
  // scenario must not make the loader read for ever or block.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    return fail("cannot open the file: it does not exist");
  if (!std::filesystem::is_regular_file(status)) return fail("cannot read it: not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return fail("cannot read the file's size");
  if (size > kMaxTextFileBytes) {
    return fail("the file has " + std::to_string(size) +
                " bytes; MRS reads text files of at most " + std::to_string(kMaxTextFileBytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace mrs::core
