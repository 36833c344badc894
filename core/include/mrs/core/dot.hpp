#pragma once

#include <string>
#include <string_view>

namespace mrs::core {

/// `text` as a Graphviz DOT double-quoted string: quotes and backslashes escaped, and each line
/// break of `text` written as DOT's centred line break `\n`. Build a multi-line label with real
/// '\n' characters and quote it once here; an escape written into the text before quoting would
/// be escaped again and shown literally.
[[nodiscard]] std::string dot_quoted(std::string_view text);

/// `text` escaped for a Graphviz HTML-like label (`<...>`): `&`, `<`, `>` and `"` as entities.
[[nodiscard]] std::string dot_html_escaped(std::string_view text);

}  // namespace mrs::core
