#pragma once

#include <Eigen/Geometry>
#include <string>
#include <variant>
#include <vector>

namespace mrs::planner {

using Pose = Eigen::Isometry3d;

/// What a pattern variable holds: an id (robot, object, tool, grip point, location), a pose, a
/// flag, a number or a set of ids (a set of welding spots).
class Value {
 public:
  using Ids = std::vector<std::string>;
  Value() = default;
  Value(std::string id) : v_(std::move(id)) {}    // NOLINT: implicit by design
  Value(const char* id) : v_(std::string(id)) {}  // NOLINT
  Value(const Pose& pose) : v_(pose) {}           // NOLINT
  Value(bool flag) : v_(flag) {}                  // NOLINT
  Value(double number) : v_(number) {}            // NOLINT
  Value(Ids ids) : v_(std::move(ids)) {}          // NOLINT

  [[nodiscard]] bool is_none() const noexcept { return v_.index() == 0; }
  [[nodiscard]] bool is_id() const noexcept { return v_.index() == 1; }
  [[nodiscard]] bool is_pose() const noexcept { return v_.index() == 2; }
  [[nodiscard]] bool is_bool() const noexcept { return v_.index() == 3; }
  [[nodiscard]] bool is_number() const noexcept { return v_.index() == 4; }
  [[nodiscard]] bool is_ids() const noexcept { return v_.index() == 5; }

  [[nodiscard]] const std::string& id() const { return std::get<1>(v_); }
  [[nodiscard]] const Pose& pose() const { return std::get<2>(v_); }
  [[nodiscard]] bool flag() const { return std::get<3>(v_); }
  [[nodiscard]] double number() const { return std::get<4>(v_); }
  [[nodiscard]] const Ids& ids() const { return std::get<5>(v_); }

  /// For a person and for reports: an id as is, a pose as its position "[x, y, z]" (metres,
  /// 3 decimals), a set as "[a, b]".
  [[nodiscard]] std::string to_string() const;

 private:
  std::variant<std::monostate, std::string, Pose, bool, double, Ids> v_;
};

}  // namespace mrs::planner
