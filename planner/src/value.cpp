#include "mrs/planner/value.hpp"

#include <cstdio>

namespace mrs::planner {

std::string Value::to_string() const {
  switch (v_.index()) {
    case 0:
      return "none";
    case 1:
      return id();
    case 2: {
      const auto& t = pose().translation();
      char buf[96];
      std::snprintf(buf, sizeof buf, "[%.3f, %.3f, %.3f]", t.x(), t.y(), t.z());
      return buf;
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
