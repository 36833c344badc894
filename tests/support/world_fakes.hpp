#pragma once

// The tests' world behind `core::WorldQuery` for deduction without a simulation (beside
// `core::EmptyWorld` and `core::OpenWorld`):
// - `PointWorld`: one welding location (a 10 cm sphere at x = 1), every robot's workspace
//   |x| < 2, and wireframes where the test puts them.

#include <Eigen/Core>

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "mrs/core/world_query.hpp"

namespace mrs::testing {

class PointWorld final : public core::EmptyWorld {
 public:
  static inline const Eigen::Vector3d kWelding{1.0, 0.0, 0.0};
  static inline const Eigen::Vector3d kPallet{-1.0, 0.0, 0.0};
  static inline const Eigen::Vector3d kOutside{5.0, 0.0, 0.0};
  static constexpr const char* kWeldingName = "welding";

  /// Where each object's wireframe is (the test moves them before sending the event).
  std::map<std::string, Eigen::Vector3d> wireframes;

  bool inside_any_workspace(const Eigen::Vector3d& p) const override {
    return std::abs(p.x()) < 2.0;
  }
  std::optional<std::string> welding_location_at(const Eigen::Vector3d& p) const override {
    if ((p - kWelding).norm() < 0.1) return kWeldingName;
    return std::nullopt;
  }
  std::vector<std::string> wireframes_at(const std::string& name) const override {
    std::vector<std::string> out;
    for (const auto& [o, p] : wireframes) {
      if (name == kWeldingName && (p - kWelding).norm() < 0.1) out.push_back(o);
    }
    return out;
  }
};

}  // namespace mrs::testing
