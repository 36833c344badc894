#include "mrs/core/yaml_reader.hpp"

#include <algorithm>
#include <cmath>

#include "mrs/core/spelling.hpp"

namespace mrs::core {

std::optional<YAML::Node> YamlReader::parse(const std::string& text) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::string msg = "not valid YAML: " + e.msg;
    if (e.msg == "unknown token") {
      msg +=
          " (a value starting with '?' cannot stand inside [...] or {...}: quote it or write "
          "it in block style)";
    }
    diags_.add(file_, e.mark.is_null() ? 0 : e.mark.line + 1,
               e.mark.is_null() ? 0 : e.mark.column + 1, msg);
    return std::nullopt;
  }
}

YAML::Mark YamlReader::mark_of(const YAML::Node& n) {
  try {
    return n.Mark();
  } catch (const YAML::Exception&) {  // an invalid node
    return YAML::Mark::null_mark();
  }
}

void YamlReader::seen(const YAML::Node& n) {
  if (const auto m = mark_of(n); !m.is_null()) last_mark_ = m;
}

void YamlReader::error(const YAML::Node& at, const std::string& message) {
  // A key looked up in a map that lacks it, or in a scalar or list, gives an invalid node whose
  // Mark() throws. It has no place of its own: report at the last place this reader knew.
  YAML::Mark m = mark_of(at);
  if (m.is_null()) {
    m = last_mark_;
  } else {
    last_mark_ = m;
  }
  diags_.add(file_, m.is_null() ? 0 : m.line + 1, m.is_null() ? 0 : m.column + 1, message);
}

void YamlReader::check_keys(const YAML::Node& map, const std::vector<std::string>& allowed,
                            const std::string& where) {
  seen(map);
  if (!map.IsMap()) return;
  for (const auto& kv : map) {
    const auto key = kv.first.IsScalar() ? kv.first.Scalar() : std::string();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string msg = "unknown key '" + key + "' in " + where;
    if (auto near = closest_match(key, allowed)) msg += "; did you mean '" + *near + "'?";
    error(kv.first, msg);
  }
}

std::string YamlReader::text(const YAML::Node& map, const std::string& key, bool required) {
  seen(map);
  const auto n = map[key];
  if (!n || n.IsNull()) {
    if (required) error(map, "'" + key + "' is missing");
    return {};
  }
  if (!n.IsScalar()) {
    error(n, "'" + key + "' must be a single value");
    return {};
  }
  return n.Scalar();
}

double YamlReader::number(const YAML::Node& map, const std::string& key, double fallback,
                          const std::string& unit) {
  seen(map);
  const auto n = map[key];
  if (!n || n.IsNull()) return fallback;
  double v = fallback;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    error(n, "'" + key + "' must be a number" + (unit.empty() ? "" : " (" + unit + ")") +
                 ", not '" + (n.IsScalar() ? n.Scalar() : std::string("a list or map")) + "'");
    return fallback;
  }
  return v;
}

bool YamlReader::flag(const YAML::Node& map, const std::string& key, bool fallback) {
  seen(map);
  const auto n = map[key];
  if (!n || n.IsNull()) return fallback;
  bool v = fallback;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
    error(n, "'" + key + "' must be true or false");
    return fallback;
  }
  return v;
}

std::vector<std::string> YamlReader::texts(const YAML::Node& map, const std::string& key) {
  const auto n = map[key];
  std::vector<std::string> out;
  if (!n || n.IsNull()) return out;
  if (n.IsScalar()) {
    // "a, b, c" is a list too (how a list of ?variables is written in block style).
    std::string item;
    for (char c : n.Scalar() + ",") {
      if (c != ',') {
        item += c;
        continue;
      }
      const auto b = item.find_first_not_of(" \t");
      const auto e = item.find_last_not_of(" \t");
      if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
      item.clear();
    }
    return out;
  }
  if (!n.IsSequence()) {
    error(n, "'" + key + "' must be a list");
    return out;
  }
  for (const auto& e : n) {
    if (e.IsScalar()) {
      out.push_back(e.Scalar());
    } else {
      error(e, "each entry of '" + key + "' must be a single value");
    }
  }
  return out;
}

std::optional<std::vector<double>> YamlReader::numbers(const YAML::Node& node, std::size_t n,
                                                       const std::string& what) {
  if (!node.IsSequence() || node.size() != n) {
    error(node, what + " must be a list of " + std::to_string(n) + " numbers");
    return std::nullopt;
  }
  std::vector<double> out;
  for (const auto& e : node) {
    double v = 0;
    if (!e.IsScalar() || !YAML::convert<double>::decode(e, v) || !std::isfinite(v)) {
      error(e, what + ": '" + (e.IsScalar() ? e.Scalar() : std::string("?")) + "' is not a number");
      return std::nullopt;
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace mrs::core
