#pragma once

// The shipped case study for tests, and its operator as live messages: both parts to the
// welding location, then the composite to the pallet; and an operator source's item for one
// line.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mrs/session/protocol.hpp"
#include "mrs/session/session.hpp"
#include "support/case_study.hpp"

namespace mrs::testing {

inline const std::vector<std::string>& parts_to_welding_location() {
  static const std::vector<std::string> lines = {
      R"({"type":"hello","v":1})",
      R"({"type":"select","object":"metal_part_1"})",
      R"({"type":"drag","object":"metal_part_1","to":"welding_location","offset_m":[0.08,0,0]})",
      R"({"type":"release","object":"metal_part_1"})",
      R"({"type":"select","object":"metal_part_2"})",
      R"({"type":"drag","object":"metal_part_2","to":"welding_location","offset_m":[-0.08,0,0]})",
      R"({"type":"release","object":"metal_part_2"})",
  };
  return lines;
}

inline const std::vector<std::string>& composite_to_pallet() {
  static const std::vector<std::string> lines = {
      R"({"type":"select","object":"metal_part_1+metal_part_2"})",
      R"({"type":"drag","object":"metal_part_1+metal_part_2","to":"pallet_top"})",
      R"({"type":"release","object":"metal_part_1+metal_part_2"})",
  };
  return lines;
}

/// `line` (the source's `n`th) as an operator source hands it to the session.
inline session::OperatorSource::Item operator_item(const std::string& line, std::uint64_t n) {
  auto m = session::parse_message(line, "operator_1");
  session::OperatorSource::Item item;
  item.line = n;
  if (m) {
    item.message = std::move(*m);
  } else {
    item.error = m.error();
  }
  return item;
}

}  // namespace mrs::testing
