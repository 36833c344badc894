#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "mrs/core/strong_id.hpp"
#include "mrs/core/workcell_model.hpp"

namespace mrs::planner {

/// The planner's copy of the workcell (docs/patterns.md, "How a pattern is planned"): it starts as
/// a snapshot of the world and takes the effects of every step planned so far (an object moved, a
/// robot now holding a part, two parts welded into a composite), so constraints checked later in
/// the search see the world as it will be. Cheap to copy: the scenario's static data and a grid of
/// where objects stood at the start are shared; objects moved since are kept in a short list.
class Projection {
 public:
  explicit Projection(std::shared_ptr<const core::WorkcellModel> model);

  struct RobotState {
    const core::RobotSpec* spec = nullptr;
    Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
    int holding = -1;                                         ///< object index
    std::string grip_point;                                   ///< where it holds it
    Eigen::Isometry3d grasp = Eigen::Isometry3d::Identity();  ///< object in the tool frame
    bool reserved = false;  ///< bound by a pattern higher up the plan tree
  };
  struct ObjectState {
    const core::ObjectSpec* spec = nullptr;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d wireframe = Eigen::Isometry3d::Identity();
    bool exists = true;  ///< false once welded into a composite
  };

  [[nodiscard]] const core::WorkcellModel& model() const noexcept { return *model_; }
  [[nodiscard]] int robot_index(const std::string& id) const;
  [[nodiscard]] int object_index(const std::string& id) const;  ///< -1 if unknown or gone
  [[nodiscard]] int robot_index(const core::RobotId& id) const { return robot_index(id.str()); }
  [[nodiscard]] int object_index(const core::ObjectId& id) const { return object_index(id.str()); }
  [[nodiscard]] const std::vector<RobotState>& robots() const noexcept { return robots_; }
  /// Objects by index, composites made while planning included (check `exists`).
  [[nodiscard]] int object_count() const noexcept { return static_cast<int>(objects_.size()); }
  [[nodiscard]] const RobotState& robot(int i) const {
    return robots_.at(static_cast<std::size_t>(i));
  }
  [[nodiscard]] const ObjectState& object(int i) const {
    return objects_[static_cast<std::size_t>(i)];
  }
  [[nodiscard]] RobotState& robot(int i) { return robots_.at(static_cast<std::size_t>(i)); }
  /// Robots holding object `i`, in scenario order.
  [[nodiscard]] std::vector<int> holders(int object) const;
  /// The grip point `name` of object `i`, if it has one.
  [[nodiscard]] const core::GripPointSpec* grip_point(int object, const std::string& name) const;

  /// Existing objects other than `object` (and not fixed, when `include_fixed` is false) whose
  /// box would overlap `object`'s box at `pose` (boxes shrunk by 5 mm, so touching is free).
  [[nodiscard]] std::vector<int> blockers(int object, const Eigen::Isometry3d& pose,
                                          bool include_fixed = true) const;
  /// Whether boxes `a` at `pa` and `b` at `pb` overlap (each shrunk by 5 mm, so touching is
  /// free): the test `blockers` makes, for one pair.
  [[nodiscard]] static bool overlap(const core::ObjectSpec& a, const Eigen::Isometry3d& pa,
                                    const core::ObjectSpec& b, const Eigen::Isometry3d& pb);
  /// Existing, non-fixed objects other than `except` whose centre lies in location `loc`.
  [[nodiscard]] std::vector<int> objects_in(const core::LocationSpec& loc, int except) const;

  // Effects of steps.
  void move_tool(int robot, const Eigen::Isometry3d& tool);
  void grasp(int robot, int object, const std::string& grip_point);
  void release(int robot);
  /// Fuses `a` and `b` into a new composite `id` (frame: `a`'s orientation at the parts' centre
  /// of mass, as the simulation does); robots holding either now hold the composite.
  int weld(int a, int b, const std::string& id);
  void set_reserved(int robot, bool reserved) {
    robots_.at(static_cast<std::size_t>(robot)).reserved = reserved;
  }

 private:
  /// The objects as the snapshot had them, shared between copies, with the few a plan changed
  /// kept apart: copying a projection of a thousand objects copies a handful.
  class ObjectTable {
   public:
    void init(std::vector<ObjectState> base) {
      base_ = std::make_shared<const std::vector<ObjectState>>(std::move(base));
    }
    [[nodiscard]] std::size_t size() const noexcept { return base_->size() + extra_.size(); }
    const ObjectState& operator[](std::size_t i) const {
      if (i >= base_->size()) return extra_.at(i - base_->size());
      for (const auto& [k, v] : changed_) {
        if (k == i) return v;
      }
      return (*base_)[i];
    }
    ObjectState& edit(std::size_t i) {
      if (i >= base_->size()) return extra_.at(i - base_->size());
      for (auto& [k, v] : changed_) {
        if (k == i) return v;
      }
      return changed_.emplace_back(i, (*base_)[i]).second;
    }
    void push_back(ObjectState s) { extra_.push_back(std::move(s)); }

   private:
    std::shared_ptr<const std::vector<ObjectState>> base_;
    std::vector<std::pair<std::size_t, ObjectState>> changed_;
    std::vector<ObjectState> extra_;
  };

  std::shared_ptr<const core::WorkcellModel> model_;
  std::vector<RobotState> robots_;
  ObjectTable objects_;
  std::vector<std::shared_ptr<const core::ObjectSpec>> made_;  // composites made while planning
  std::shared_ptr<const std::unordered_map<std::string, int>> robot_ids_, object_ids_;
  std::unordered_map<std::string, int> made_ids_;

  /// Objects by floor cell (0.5 m), as they stood when the projection was made.
  struct Grid {
    double cell = 0.5;
    std::unordered_map<std::uint64_t, std::vector<int>> cells;
    [[nodiscard]] std::uint64_t key(long ix, long iy) const noexcept {
      return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) |
             static_cast<std::uint32_t>(iy);
    }
  };
  /// Objects near the box [lo, hi] (x, y): from the grid, and every object moved since.
  template <typename F>
  void near(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, F&& visit) const;
  void mark_moved(int object);
  std::shared_ptr<const Grid> grid_;
  std::vector<std::uint8_t> moved_;  // per object: not where the grid has it
  std::vector<int> moved_list_;
};

}  // namespace mrs::planner
