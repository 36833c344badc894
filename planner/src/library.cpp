#include "mrs/planner/library.hpp"

#include <set>

#include "builtin.hpp"

namespace mrs::planner {

void Library::add(ConstraintDef c) {
  auto name = c.name;
  constraints_.insert_or_assign(std::move(name), std::move(c));
}
void Library::add(FunctionDef f) {
  auto name = f.name;
  functions_.insert_or_assign(std::move(name), std::move(f));
}
void Library::alias(std::string old_name, std::string name) {
  aliases_.insert_or_assign(std::move(old_name), std::move(name));
}
const ConstraintDef* Library::constraint(const std::string& name) const {
  const auto a = aliases_.find(name);
  auto it = constraints_.find(a == aliases_.end() ? name : a->second);
  return it == constraints_.end() ? nullptr : &it->second;
}
const FunctionDef* Library::function(const std::string& name) const {
  auto it = functions_.find(name);
  return it == functions_.end() ? nullptr : &it->second;
}
std::vector<std::string> Library::constraint_names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : constraints_) out.push_back(k);
  return out;
}
std::vector<std::string> Library::function_names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : functions_) out.push_back(k);
  return out;
}

const Library& Library::standard() {
  static const Library lib = [] {
    using namespace builtin;  // the bodies the table names
    Library l;
    // Constraints an answer of the operator can make hold: a robot made available again, or
    // the cell changed by hand (an object moved, a wireframe dragged where it belongs).
    const std::set<std::string> by_robot{"IsAgentAvailable"};
    const std::set<std::string> by_hand{"IsActualPositionFree",   "IsGoalPositionFree",
                                        "IsObjectMovable",        "IsPallet_InPosition",
                                        "IsPalletFree",           "Aligned",
                                        "Object1Object2_Matching"};
    auto c = [&](std::string name, std::vector<std::string> params, std::string doc, auto fn) {
      ConstraintDef d{std::move(name), std::move(params), std::move(doc), fn};
      if (by_robot.count(d.name)) d.fix = ConstraintDef::Fix::kRobotAvailable;
      if (by_hand.count(d.name)) d.fix = ConstraintDef::Fix::kByHand;
      l.add(std::move(d));
    };
    // Unary (thesis 5.3-5.5)
    c("IsAgentAvailable", {"robot"}, "the robot is available and not reserved by a pattern above",
      agent_available);
    c("IsActualPositionFree", {"object"}, "holds when nothing stands on or in the object",
      actual_position_free);
    c("IsGoalPositionFree", {"object", "goal"},
      "holds when the object's box at the goal overlaps nothing", goal_position_free);
    c("IsObjectMovable", {"object"}, "the object is not part of the cell (a pallet)",
      object_movable);
    for (const char* n : {"IsObj_1_InPosition", "IsObj_2_InPosition", "IsObjInPosition"}) {
      c(n, {"object"}, "the solid object is at its wireframe (1 cm, 0.05 rad)", obj_in_position);
    }
    c("IsCompound_Safe", {"object"}, "the object is a composite welded from two or more parts",
      compound_safe);
    c("IsPallet_InPosition", {"goal", "location"}, "the goal lies on the pallet location",
      pallet_in_position);
    c("IsPalletFree", {"object", "location"}, "holds when no other object is on the pallet",
      pallet_free);
    // Binary: moving (table 5-5) and placing on the pallet (table 5-9)
    c("AgentActualPos_WithinReach", {"robot", "object", "grip_point"},
      "inverse kinematics reaches the grip point, and the approach above it, where the object is",
      reach_actual);
    c("AgentGoalPos_WithinReach", {"robot", "object", "goal", "grip_point"},
      "inverse kinematics reaches the grip point, and the approach, with the object at the goal",
      reach_goal);
    c("AgentPallet_WithinReach", {"robot", "object", "goal", "grip_point"},
      "as AgentGoalPos_WithinReach, the goal being on the pallet", reach_goal);
    c("AgentGoalPos_Clear", {"robot", "object", "goal", "grip_point"},
      "the tool at the goal keeps 0.2 m from every other robot's tool (where the projection has "
      "it)",
      goal_clear);
    c("AgentObject_Suitable", {"robot", "object"},
      "the object's mass is within the robot's payload", can_carry);
    c("AgentCompound_CanCarry", {"robot", "object"},
      "the composite's mass (its parts') is within the payload", can_carry);
    c("AgentCompound_Safe", {"robot", "tool", "object"},
      "the composite's longest side is within what the tool carries", compound_fits_tool);
    c("AgentEndEffector_Attached", {"robot", "tool_kind"}, "the robot has a tool of that kind",
      has_tool_kind);
    c("EndEffectorAgent_Attached", {"tool", "robot"}, "the tool is mounted on the robot",
      tool_mounted);
    c("EndEffectorObject_Occupied", {"robot", "object"},
      "holds when the robot's gripper holds nothing else", tool_free);
    c("GripPointHeld_Kept", {"robot", "object", "grip_point"},
      "a robot that already holds the object keeps the grip point it holds it at", keeps_grip);
    c("EndEffectorGripPoint_Suitable", {"robot", "tool", "object", "grip_point"},
      "the grip point admits the tool's kind", tool_suits_grip);
    for (const char* n : {"GripPointEndEffector_AllowedPoint", "GripPointEndEffector_Suitable"}) {
      c(n, {"object", "grip_point", "robot"}, "no other robot holds the object at that grip point",
        grip_point_unused);
    }
    c("GripPointObject_AllowedPoint", {"object", "grip_point"}, "the object has that grip point",
      grip_point_of);
    // Binary: welding (table 5-6)
    for (const char* n : {"AgentWeldingSpots_1_WithinReach", "AgentWeldingSpots_2_WithinReach"}) {
      c(n, {"robot", "object"},
        "the torch reaches every welding spot of the object where it will be, from above",
        reach_spots);
    }
    for (const char* n : {"AgentWeldingSpots_1_Suitable", "AgentWeldingSpots_2_Suitable"}) {
      c(n, {"robot", "tool", "object"},
        "the torch does every welding process the object's spots need", spots_suitable);
    }
    c("Aligned", {"object", "object"}, "a welding spot of one is within 1 cm of one of the other",
      spots_aligned);
    for (const char* n :
         {"Object1Set_Welding_Spots_1_Allowed", "Object2Set_Welding_Spots_2_Allowed"}) {
      c(n, {"object"}, "the object has welding spots", has_spots);
    }
    c("Object1Object2_Matching", {"object", "object"},
      "two different objects sharing a welding process", objects_match);

    auto f = [&](std::string name, std::vector<std::string> params, std::string doc, bool set,
                 auto fn) {
      l.add(FunctionDef{std::move(name), std::move(params), std::move(doc), set, fn});
    };
    f("robots_with", {"capability"}, "robots with the capability, not reserved, in scenario order",
      true, robots_with);
    f("tools_of", {"robot", "tool_kind"}, "the robot's tools of that kind", true, tools_of);
    f("grip_points", {"object"}, "the object's grip points", true, grip_points);
    f("free_places", {"object"},
      "the 8 nearest parking locations where the object fits, nearest first", true, free_places);
    f("welding_spots", {"object"}, "the object's welding spots (one set)", false, welding_spots);
    f("solid_pose", {"object"}, "where the solid object is", false, solid_pose);
    f("wireframe_pose", {"object"}, "where the operator put its wireframe", false, wireframe_pose);
    f("blocker_on", {"object"}, "the first object standing on the object", false, blocker_on);
    f("blocker_at", {"object", "goal"}, "the first object in the way of the object at the goal",
      false, blocker_at);
    f("blocker_in", {"object", "location"}, "the first other object in the location", false,
      blocker_in);
    f("location_of_kind", {"kind"}, "the first location of that kind", false, location_of_kind);
    f("location_at", {"kind", "pose"},
      "the location of that kind the pose lies in, else the nearest", false, location_at);
    f("holder", {"object"}, "the first robot holding the object (none if nobody)", false, holder);
    f("holder_grip", {"object"}, "the grip point the first holder holds the object at", false,
      holder_grip);
    f("other_holder", {"object", "robot", "index"},
      "the index-th (from 1) robot other than the robot that holds the object (none if fewer)",
      false, other_holder);
    f("held_grip", {"robot"},
      "the grip point the robot holds its object at (none if it holds "
      "nothing)",
      false, held_grip);
    f("is_held", {"object"}, "whether a robot holds the object", false, is_held);
    f("not_held_by", {"robot", "object"}, "true unless the robot already holds the object", false,
      not_held_by);
    f("composite_of", {"object", "object"}, "the id a weld gives the composite", false,
      composite_of);
    f("task_object", {"index"}, "the task description's objects, from 0", false, task_object);
    // The thesis's names, which say the opposite of when they hold.
    l.alias("IsActualPositionBlocked", "IsActualPositionFree");
    l.alias("IsGoalPositionBlocked", "IsGoalPositionFree");
    l.alias("IsPalletBlocked", "IsPalletFree");
    return l;
  }();
  return lib;
}

}  // namespace mrs::planner
