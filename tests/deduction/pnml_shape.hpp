#pragma once

// A PT net in a form independent of ids and order, to compare nets read from different files.

#include <cctype>
#include <map>
#include <set>
#include <string>

#include "mrs/deduction/pnml.hpp"

namespace mrs::deduction::test_support {

struct Shape {
  std::map<std::string, std::uint32_t> initial;  // by place name or id
  std::multiset<std::string> arcs;
  friend bool operator==(const Shape&, const Shape&) = default;
};

inline Shape shape(const PtNet& net) {
  Shape s;
  const auto label = [](const auto& node) {
    std::string n = node.id;
    for (auto& c : n) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return n;
  };
  for (const auto& p : net.places) s.initial[label(p)] = p.initial;
  for (const auto& t : net.transitions) {
    for (const auto& a : t.pre) {
      s.arcs.insert(label(net.places[a.place]) + "->" + label(t) + "/" + std::to_string(a.weight));
    }
    for (const auto& a : t.post) {
      s.arcs.insert(label(t) + "->" + label(net.places[a.place]) + "/" + std::to_string(a.weight));
    }
  }
  return s;
}

}  // namespace mrs::deduction::test_support
