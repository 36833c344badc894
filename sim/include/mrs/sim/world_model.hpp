#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>

#include "mrs/core/result.hpp"
#include "mrs/core/workcell_model.hpp"
#include "mrs/sim/robot_model.hpp"
#include "mrs/sim/workcell.hpp"

namespace mrs::sim {

/// Builds the physical workcell from the scenario's model: robots (URDF models at their bases,
/// joints at `home`), objects (boxes with their grip points and welding spots), locations.
core::Status populate(Workcell& w, const core::WorkcellModel& model,
                      const std::map<std::string, std::shared_ptr<const RobotModel>>& robot_models,
                      const std::map<std::string, Eigen::VectorXd>& home);

/// The workcell as the planner sees it, from the physics: the scenario's robots and objects
/// with their poses, holdings and tool poses of this instant, objects that were welded away
/// left out, and each composite described from its parts (its box, grip points with the tools
/// they admit, welding spots with their processes, named `part/point`). `composites` remembers
/// the composites described so far, so a composite welded from a composite can be described too.
[[nodiscard]] core::WorkcellModel describe(const Workcell& w, const core::WorkcellModel& scenario,
                                           std::map<std::string, core::ObjectSpec>& composites);

}  // namespace mrs::sim
