#pragma once

#include <string>
#include <string_view>

// Escaping for the text formats MRS writes: Graphviz DOT and XML (PNML).

namespace mrs::core {

/// `text` as a Graphviz DOT double-quoted string: quotes and backslashes escaped, and each line
/// break of `text` written as DOT's centred line break `\n`. Build a multi-line label with real
/// '\n' characters and quote it once here; an escape written into the text before quoting would
/// be escaped again and shown literally.
[[nodiscard]] std::string dot_quoted(std::string_view text);

/// `text` escaped for XML character data or an attribute value, as in PNML files and
/// Graphviz HTML-like labels (`<...>`): `&`, `<`, `>` and `"` as entities.
[[nodiscard]] std::string xml_escaped(std::string_view text);

}  // namespace mrs::core
