#include "mrs/sim/robot_model.hpp"

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/tree.hpp>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>

namespace mrs::sim {
namespace {

// urdfdom reports parse errors only through console_bridge, on stderr. While a URDF is parsed,
// this handler collects them instead, for the loader's diagnostics. console_bridge's handler is
// process-wide, hence the lock around a parse.
class CollectingHandler final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*file*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

std::mutex& console_mutex() {
  static std::mutex m;
  return m;
}

struct UrdfJoint {
  std::string name, type, parent, child;
  Eigen::Vector3d axis{1, 0, 0};
  bool has_limit = false;
  double lower = 0, upper = 0;
  int line = 0;
};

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
    UrdfJoint u;
    u.name = j->Attribute("name") ? j->Attribute("name") : "";
    u.type = j->Attribute("type") ? j->Attribute("type") : "";
    u.line = j->GetLineNum();
    if (const auto* p = j->FirstChildElement("parent"))
      u.parent = p->Attribute("link") ? p->Attribute("link") : "";
    if (const auto* c = j->FirstChildElement("child"))
      u.child = c->Attribute("link") ? c->Attribute("link") : "";
    if (const auto* a = j->FirstChildElement("axis")) {
      std::istringstream in(a->Attribute("xyz") ? a->Attribute("xyz") : "1 0 0");
      in >> u.axis.x() >> u.axis.y() >> u.axis.z();
    }
    if (const auto* lim = j->FirstChildElement("limit")) {
      u.has_limit = true;
      u.lower = lim->DoubleAttribute("lower", 0.0);
      u.upper = lim->DoubleAttribute("upper", 0.0);
    }
    const bool moving = u.type == "revolute" || u.type == "continuous" || u.type == "prismatic";
    if (moving && u.axis.norm() < 1e-12) {
      diags.add(file, u.line, 0, "joint '" + u.name + "': zero joint axis");
    }
    if (u.has_limit && (u.type == "revolute" || u.type == "prismatic") && u.lower > u.upper) {
      std::ostringstream msg;
      msg << "joint '" << u.name << "': lower limit " << u.lower << " is above upper limit "
          << u.upper;
      diags.add(file, u.line, 0, msg.str());
    }
    if (auto [it, fresh] = parent_joint_of.emplace(u.child, u.name); !fresh) {
      diags.add(file, u.line, 0,
                "link '" + u.child + "': has two parents (joints '" + it->second + "' and '" +
                    u.name + "')");
    }
    if (moving) {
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
        diags.add(
            file, u.line, 0,
            "joint '" + u.name + "' names link '" + *end + "', which the robot does not have");
      }
    }
    joints.push_back(std::move(u));
  }
  // A link that is its own ancestor: the tree has a cycle (urdfdom would build it, and leak it).
  std::map<std::string, std::string> parent_of;  // child link -> parent link
  for (const auto& j : joints) parent_of.emplace(j.child, j.parent);
  std::set<std::string> reported;
  for (const auto& j : joints) {
    std::string at = j.parent;
    for (std::size_t hops = 0; hops <= joints.size() && !at.empty(); ++hops) {
      if (at == j.child) {
        if (j.parent != j.child && !reported.contains(j.child)) {
          // One report per cycle: every link on it is marked.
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

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(
      KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
      KDL::Vector(p.position.x, p.position.y, p.position.z));
}

// The KDL tree from urdfdom's model (Debian's kdl_parser pulls in ROS; this is the short way).
void add_children(const urdf::LinkConstSharedPtr& link, KDL::Tree& tree) {
  for (const auto& child : link->child_links) {
    const auto& j = child->parent_joint;
    const KDL::Frame origin = to_kdl(j->parent_to_joint_origin_transform);
    const KDL::Vector axis(j->axis.x, j->axis.y, j->axis.z);
    KDL::Joint joint(j->name, KDL::Joint::None);
    switch (j->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
        joint = KDL::Joint(j->name, origin.p, origin.M * axis, KDL::Joint::RotAxis);
        break;
      case urdf::Joint::PRISMATIC:
        joint = KDL::Joint(j->name, origin.p, origin.M * axis, KDL::Joint::TransAxis);
        break;
      default:
        break;
    }
    KDL::RigidBodyInertia inertia = KDL::RigidBodyInertia::Zero();
    if (child->inertial) {
      const auto& in = *child->inertial;
      const KDL::Frame cog = to_kdl(in.origin);
      inertia = cog * KDL::RigidBodyInertia(
                          in.mass, KDL::Vector::Zero(),
                          KDL::RotationalInertia(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz));
    }
    tree.addSegment(KDL::Segment(child->name, joint, origin, inertia), link->name);
    add_children(child, tree);
  }
}

double wrap_into(double v, double lo, double hi) {
  constexpr double kTwoPi = 2 * std::numbers::pi;
  while (v > hi && v - kTwoPi >= lo) v -= kTwoPi;
  while (v < lo && v + kTwoPi <= hi) v += kTwoPi;
  return v;
}

// The solver's answer with revolute angles wrapped into the joint limits; nothing if a joint is
// still outside them (the LMA solver knows no limits).
std::optional<Eigen::VectorXd> within_limits(const KDL::JntArray& out,
                                             const std::vector<JointInfo>& joints) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(joints.size()));
  for (unsigned i = 0; i < joints.size(); ++i) {
    const auto& j = joints[i];
    q[i] = j.prismatic ? out(i) : wrap_into(out(i), j.lower, j.upper);
    if (q[i] < j.lower - 1e-9 || q[i] > j.upper + 1e-9) return std::nullopt;
  }
  return q;
}

}  // namespace

struct RobotModel::Impl {
  std::string name;
  KDL::Chain chain;
  std::vector<JointInfo> joints;
};

RobotModel::RobotModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;
RobotModel::~RobotModel() = default;

void RobotModel::mount_tool(const std::string& name, const Eigen::Isometry3d& tcp) {
  KDL::Frame f;
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 3; ++c) f.M(r, c) = tcp.linear()(r, c);
    f.p[r] = tcp.translation()[r];
  }
  impl_->chain.addSegment(KDL::Segment(name, KDL::Joint(name + "_mount", KDL::Joint::None), f));
}

const std::string& RobotModel::name() const noexcept { return impl_->name; }
std::size_t RobotModel::dof() const noexcept { return impl_->joints.size(); }
const std::vector<JointInfo>& RobotModel::joints() const noexcept { return impl_->joints; }

core::Result<RobotModel, core::Diagnostics> RobotModel::load(const std::string& urdf_path,
                                                             const std::string& base,
                                                             const std::string& tip) {
  auto text = core::read_text_file(urdf_path);
  if (!text) return core::Failure{std::move(text).error()};
  return parse(*text, urdf_path, base, tip);
}

core::Result<RobotModel, core::Diagnostics> RobotModel::parse(const std::string& xml,
                                                              const std::string& file,
                                                              const std::string& base,
                                                              const std::string& tip) {
  core::Diagnostics diags;
  check_urdf_xml(xml, file, diags);
  if (!diags.empty()) return core::Failure{std::move(diags)};

  urdf::ModelInterfaceSharedPtr model;
  {
    std::lock_guard lock(console_mutex());
    CollectingHandler handler;
    console_bridge::useOutputHandler(&handler);
    model = urdf::parseURDF(xml);
    console_bridge::restorePreviousOutputHandler();
    if (!model) {
      if (handler.messages.empty()) handler.messages.emplace_back("urdfdom could not read it");
      for (const auto& m : handler.messages) diags.add(file, 0, 0, m);
      return core::Failure{std::move(diags)};
    }
  }
  KDL::Tree tree(model->getRoot()->name);
  add_children(model->getRoot(), tree);
  auto impl = std::make_unique<Impl>();
  impl->name = model->getName();
  if (!tree.getChain(base, tip, impl->chain)) {
    diags.add(file, 0, 0, "no kinematic chain from link '" + base + "' to link '" + tip + "'");
    return core::Failure{std::move(diags)};
  }
  for (const auto& seg : impl->chain.segments) {
    const auto& kj = seg.getJoint();
    if (kj.getType() == KDL::Joint::None) continue;
    const auto uj = model->getJoint(kj.getName());
    JointInfo info;
    info.name = kj.getName();
    info.prismatic = uj->type == urdf::Joint::PRISMATIC;
    if (uj->type == urdf::Joint::CONTINUOUS || !uj->limits) {
      info.lower = -std::numbers::pi;
      info.upper = std::numbers::pi;
    } else {
      info.lower = uj->limits->lower;
      info.upper = uj->limits->upper;
    }
    info.max_velocity = uj->limits ? uj->limits->velocity : 0.0;
    impl->joints.push_back(std::move(info));
  }
  if (impl->joints.empty()) {
    diags.add(file, 0, 0, "the chain from '" + base + "' to '" + tip + "' has no moving joint");
    return core::Failure{std::move(diags)};
  }
  return RobotModel(std::move(impl));
}

namespace {

Eigen::Isometry3d to_eigen(const KDL::Frame& f) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 3; ++c) out.linear()(r, c) = f.M(r, c);
    out.translation()[r] = f.p[r];
  }
  return out;
}

KDL::JntArray to_kdl(const Eigen::VectorXd& q) {
  KDL::JntArray jq(static_cast<unsigned>(q.size()));
  for (Eigen::Index i = 0; i < q.size(); ++i) jq(static_cast<unsigned>(i)) = q[i];
  return jq;
}

}  // namespace

Eigen::Isometry3d RobotModel::forward(const Eigen::VectorXd& q) const {
  KDL::ChainFkSolverPos_recursive fk(impl_->chain);
  KDL::Frame f;
  fk.JntToCart(to_kdl(q), f);
  return to_eigen(f);
}

std::vector<Eigen::Isometry3d> RobotModel::segment_frames(const Eigen::VectorXd& q) const {
  // One pass down the chain (JntToCart per segment would redo the whole prefix each time).
  std::vector<Eigen::Isometry3d> out;
  out.reserve(impl_->chain.getNrOfSegments());
  KDL::Frame f = KDL::Frame::Identity();
  unsigned j = 0;
  for (const auto& seg : impl_->chain.segments) {
    const bool moving = seg.getJoint().getType() != KDL::Joint::None;
    f = f * seg.pose(moving ? q[j] : 0.0);
    if (moving) ++j;
    out.push_back(to_eigen(f));
  }
  return out;
}

std::vector<std::string> RobotModel::segment_names() const {
  std::vector<std::string> out;
  for (const auto& seg : impl_->chain.segments) out.push_back(seg.getName());
  return out;
}

std::vector<RobotModel::Segment> RobotModel::segments() const {
  std::vector<Segment> out;
  for (const auto& seg : impl_->chain.segments) {
    Segment s;
    s.link = seg.getName();
    s.origin = to_eigen(seg.pose(0.0));
    const auto& j = seg.getJoint();
    if (j.getType() != KDL::Joint::None) {
      s.joint = j.getType() == KDL::Joint::TransAxis ? Segment::Joint::kPrismatic
                                                     : Segment::Joint::kRevolute;
      const KDL::Vector a = j.JointAxis();  // in the parent's frame
      s.axis = s.origin.linear().transpose() * Eigen::Vector3d(a.x(), a.y(), a.z());
    }
    out.push_back(std::move(s));
  }
  return out;
}

bool RobotModel::can_reach_point(const Eigen::Vector3d& point, std::mt19937_64& rng,
                                 double tolerance_m) const {
  // Position only: the LMA solver with no weight on orientation.
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1, 1, 1, 0, 0, 0;
  KDL::ChainIkSolverPos_LMA ik(impl_->chain, weights, 1e-6, 500, 1e-15);
  KDL::Frame goal(KDL::Vector(point.x(), point.y(), point.z()));
  const auto n = static_cast<unsigned>(dof());
  KDL::JntArray out(n);
  for (int attempt = 0; attempt < 20; ++attempt) {
    const KDL::JntArray start = to_kdl(random_configuration(rng));
    if (ik.CartToJnt(start, goal, out) < 0) continue;
    const auto q = within_limits(out, impl_->joints);
    if (q && (forward(*q).translation() - point).norm() <= tolerance_m) return true;
  }
  return false;
}

Eigen::VectorXd RobotModel::random_configuration(std::mt19937_64& rng) const {
  Eigen::VectorXd q(static_cast<Eigen::Index>(dof()));
  for (std::size_t i = 0; i < dof(); ++i) {
    std::uniform_real_distribution<double> d(impl_->joints[i].lower, impl_->joints[i].upper);
    q[static_cast<Eigen::Index>(i)] = d(rng);
  }
  return q;
}

std::optional<Eigen::VectorXd> RobotModel::inverse(const Eigen::Isometry3d& target,
                                                   const Eigen::VectorXd& seed,
                                                   std::mt19937_64& rng,
                                                   const IkOptions& options) const {
  const auto n = static_cast<unsigned>(dof());
  KDL::ChainIkSolverPos_LMA ik(impl_->chain, 1e-6, 500, 1e-15);
  KDL::Frame goal;
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 3; ++c) goal.M(r, c) = target.linear()(r, c);
    goal.p[r] = target.translation()[r];
  }
  KDL::JntArray start(n), out(n);
  for (int attempt = 0; attempt <= options.restarts; ++attempt) {
    const Eigen::VectorXd s = attempt == 0 ? seed : random_configuration(rng);
    for (unsigned i = 0; i < n; ++i) start(i) = s[i];
    if (ik.CartToJnt(start, goal, out) < 0) continue;
    const auto q = within_limits(out, impl_->joints);
    if (!q) continue;
    // The solver's own convergence test is not ours: check the pose it found.
    const Eigen::Isometry3d got = forward(*q);
    const double dp = (got.translation() - target.translation()).norm();
    const double da = Eigen::AngleAxisd(got.linear().transpose() * target.linear()).angle();
    if (dp <= options.position_tolerance_m && da <= options.angle_tolerance_rad) return *q;
  }
  return std::nullopt;
}

}  // namespace mrs::sim
