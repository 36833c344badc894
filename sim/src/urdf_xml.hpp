#pragma once

// Inside mrs_sim: the URDF read as XML, for what urdfdom lets through (robot_model.cpp's loader)
// and for the joints' names under a prefix.

#include <string>

#include "mrs/core/diagnostics.hpp"

namespace mrs::sim {

/// Every problem of the URDF `xml` that urdfdom does not report (a joint's limits or axis, a
/// link with two parents, a cycle, a link without mass), each at its line of `file`.
void check_urdf_xml(const std::string& xml, const std::string& file, core::Diagnostics& diags);

}  // namespace mrs::sim
