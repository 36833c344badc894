#pragma once

/// A typed name (core/strong_id.hpp) in JSON is its string: `{"robot", step.robot}` writes
/// "robot_1", and a list of step ids is an array of strings.

#include <nlohmann/json.hpp>

#include "mrs/core/strong_id.hpp"

namespace mrs::core {

template <typename Tag>
void to_json(nlohmann::json& j, const Name<Tag>& name) {
  j = name.str();
}

template <typename Tag>
void from_json(const nlohmann::json& j, Name<Tag>& name) {
  name = Name<Tag>{j.get<std::string>()};
}

}  // namespace mrs::core
