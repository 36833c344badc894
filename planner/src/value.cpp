#include "mrs/planner/value.hpp"

#include <charconv>
#include <cstdio>

namespace mrs::planner {

std::string Value::to_string() const {
  switch (v_.index()) {
    case 0:
      return "none";
    case 1:
      return id();
    case 2: {
      // As "[%.3f, %.3f, %.3f]" would write it (to_chars: the same digits, no locale, fast;
      // plans write many of these).
      const auto& t = pose().translation();
      char buf[96];
      char* at = buf;
      char* const end = buf + sizeof buf;
      *at++ = '[';
      for (int i = 0; i < 3; ++i) {
        if (i) *at++ = ',', *at++ = ' ';
        at = std::to_chars(at, end - 2, t[i], std::chars_format::fixed, 3).ptr;
      }
      *at++ = ']';
      return std::string(buf, at);
    }
    case 3:
      return flag() ? "true" : "false";
    case 4: {
      char buf[48];
      std::snprintf(buf, sizeof buf, "%g", number());
      return buf;
    }
    default: {
      std::string out = "[";
      for (const auto& s : ids()) out += (out.size() > 1 ? ", " : "") + s;
      return out + "]";
    }
  }
}

}  // namespace mrs::planner
