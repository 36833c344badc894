// The URDF as XML (tinyxml2): the checks urdfdom does not make, and joint names under a prefix.

#include "urdf_xml.hpp"

#include <tinyxml2.h>

#include <Eigen/Core>
#include <map>
#include <set>
#include <string_view>
#include <utility>
#include <vector>

#include "mrs/sim/robot_model.hpp"

namespace mrs::sim {
namespace {

struct UrdfJoint {
  std::string name, type, parent, child;
  Eigen::Vector3d axis{1, 0, 0};
  bool has_limit = false;
  double lower = 0, upper = 0;
  int line = 0;
};

/// A <joint> element as written, with its line.
UrdfJoint read_joint(const tinyxml2::XMLElement& j) {
  UrdfJoint u;
  u.name = j.Attribute("name") ? j.Attribute("name") : "";
  u.type = j.Attribute("type") ? j.Attribute("type") : "";
  u.line = j.GetLineNum();
  if (const auto* p = j.FirstChildElement("parent"))
    u.parent = p->Attribute("link") ? p->Attribute("link") : "";
  if (const auto* c = j.FirstChildElement("child"))
    u.child = c->Attribute("link") ? c->Attribute("link") : "";
  if (const auto* a = j.FirstChildElement("axis")) {
    std::istringstream in(a->Attribute("xyz") ? a->Attribute("xyz") : "1 0 0");
    in >> u.axis.x() >> u.axis.y() >> u.axis.z();
  }
  if (const auto* lim = j.FirstChildElement("limit")) {
    u.has_limit = true;
    u.lower = lim->DoubleAttribute("lower", 0.0);
    u.upper = lim->DoubleAttribute("upper", 0.0);
  }
  return u;
}

bool moves(const UrdfJoint& u) {
  return u.type == "revolute" || u.type == "continuous" || u.type == "prismatic";
}

/// What is wrong with joint `u` alone: its axis, its limits.
void check_joint(const UrdfJoint& u, const std::string& file, core::Diagnostics& diags) {
  if (moves(u) && u.axis.norm() < 1e-12) {
    diags.add(file, u.line, 0, "joint '" + u.name + "': zero joint axis");
  }
  if (u.has_limit && (u.type == "revolute" || u.type == "prismatic") && u.lower > u.upper) {
    std::ostringstream msg;
    msg << "joint '" << u.name << "': lower limit " << u.lower << " is above upper limit "
        << u.upper;
    diags.add(file, u.line, 0, msg.str());
  }
}

/// What is wrong with the links joint `u` names (`links`, and the explicit masses `link_mass`
/// with their lines).
void check_joint_links(const UrdfJoint& u, const std::set<std::string>& links,
                       const std::map<std::string, std::pair<double, int>>& link_mass,
                       const std::string& file, core::Diagnostics& diags) {
  if (moves(u)) {
    if (auto m = link_mass.find(u.child); m != link_mass.end() && m->second.first <= 0) {
      std::ostringstream msg;
      msg << "link '" << u.child << "': mass " << m->second.first
          << " on a moving link (it must be positive)";
      diags.add(file, m->second.second, 0, msg.str());
    }
  }
  if (!u.parent.empty() && u.parent == u.child) {
    diags.add(file, u.line, 0,
              "joint '" + u.name + "': its parent and child are the same link '" + u.child + "'");
  }
  for (const auto* end : {&u.parent, &u.child}) {
    if (!end->empty() && !links.contains(*end)) {
      diags.add(file, u.line, 0,
                "joint '" + u.name + "' names link '" + *end + "', which the robot does not have");
    }
  }
}

/// A link that is its own ancestor: the tree has a cycle (urdfdom would build it, and leak it).
/// One report per cycle.
void check_cycles(const std::vector<UrdfJoint>& joints, const std::string& file,
                  core::Diagnostics& diags) {
  std::map<std::string, std::string> parent_of;  // child link -> parent link
  for (const auto& j : joints) parent_of.emplace(j.child, j.parent);
  std::set<std::string> reported;
  for (const auto& j : joints) {
    std::string at = j.parent;
    for (std::size_t hops = 0; hops <= joints.size() && !at.empty(); ++hops) {
      if (at == j.child) {
        if (j.parent != j.child && !reported.contains(j.child)) {
          // Every link on the cycle is marked.
          for (std::string l = j.parent; reported.insert(l).second && l != j.child;) {
            l = parent_of[l];
          }
          reported.insert(j.child);
          diags.add(
              file, j.line, 0,
              "joint '" + j.name + "' closes a cycle: link '" + j.child + "' is its own ancestor");
        }
        break;
      }
      const auto p = parent_of.find(at);
      at = p == parent_of.end() ? std::string() : p->second;
    }
  }
}

}  // namespace

// What urdfdom lets through, found on the XML itself: every problem, with its line.
void check_urdf_xml(const std::string& xml, const std::string& file, core::Diagnostics& diags) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    diags.add(file, doc.ErrorLineNum(), 0, std::string("not well-formed XML: ") + doc.ErrorName());
    return;
  }
  const auto* robot = doc.RootElement();
  if (!robot || std::string(robot->Name()) != "robot") {
    diags.add(file, robot ? robot->GetLineNum() : 1, 0,
              "not a URDF: the root element is not <robot>");
    return;
  }
  std::map<std::string, std::pair<double, int>> link_mass;  // explicit masses
  std::set<std::string> links;
  for (auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    const char* name = l->Attribute("name");
    if (!name) continue;
    links.insert(name);
    if (const auto* in = l->FirstChildElement("inertial")) {
      if (const auto* m = in->FirstChildElement("mass")) {
        link_mass[name] = {m->DoubleAttribute("value", 0.0), m->GetLineNum()};
      }
    }
  }
  std::vector<UrdfJoint> joints;
  std::map<std::string, std::string> parent_joint_of;  // child link -> joint
  for (auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    UrdfJoint u = read_joint(*j);
    check_joint(u, file, diags);
    if (auto [it, fresh] = parent_joint_of.emplace(u.child, u.name); !fresh) {
      diags.add(file, u.line, 0,
                "link '" + u.child + "': has two parents (joints '" + it->second + "' and '" +
                    u.name + "')");
    }
    check_joint_links(u, links, link_mass, file, diags);
    joints.push_back(std::move(u));
  }
  check_cycles(joints, file, diags);
}

std::string urdf_with_joint_prefix(const std::string& xml, const std::string& prefix) {
  if (prefix.empty()) return xml;
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) return xml;
  const auto rename = [&](tinyxml2::XMLElement* e, const char* attribute) {
    if (const char* v = e->Attribute(attribute)) e->SetAttribute(attribute, (prefix + v).c_str());
  };
  // Every element that names a joint: the joints, their mimics, and transmissions' joints.
  const auto walk = [&](auto&& self, tinyxml2::XMLElement* e) -> void {
    for (; e != nullptr; e = e->NextSiblingElement()) {
      const std::string_view tag = e->Name();
      if (tag == "joint") rename(e, "name");
      if (tag == "mimic") rename(e, "joint");
      self(self, e->FirstChildElement());
    }
  };
  walk(walk, doc.FirstChildElement());
  tinyxml2::XMLPrinter out;
  doc.Print(&out);
  return out.CStr();
}

}  // namespace mrs::sim
