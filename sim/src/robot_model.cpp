#include "mrs/sim/robot_model.hpp"

#include "mrs/sim/closed_form_ik.hpp"
#include "mrs/sim/workcell.hpp"
#include "segment_distance.hpp"
#include "urdf_xml.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/tree.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <set>
#include <sstream>
#include <string_view>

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

Eigen::Isometry3d to_eigen(const urdf::Pose& p) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() =
      Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  out.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return out;
}

/// One `<visual>` of link `link`, drawn in the frame of segment `segment` (-1: the base); none
/// for a visual without a geometry.
std::optional<RobotModel::Visual> visual_of(const urdf::Visual& v, int segment,
                                            const std::string& link) {
  if (!v.geometry) return std::nullopt;
  RobotModel::Visual out;
  out.segment = segment;
  out.link = link;
  out.origin = to_eigen(v.origin);
  switch (v.geometry->type) {
    case urdf::Geometry::BOX: {
      const auto& d = static_cast<const urdf::Box&>(*v.geometry).dim;
      out.shape = RobotModel::Visual::Shape::kBox;
      out.size = Eigen::Vector3d(d.x, d.y, d.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(*v.geometry);
      out.shape = RobotModel::Visual::Shape::kCylinder;
      out.size = Eigen::Vector3d(c.radius, c.radius, c.length);
      break;
    }
    case urdf::Geometry::SPHERE: {
      const double r = static_cast<const urdf::Sphere&>(*v.geometry).radius;
      out.shape = RobotModel::Visual::Shape::kSphere;
      out.size = Eigen::Vector3d(r, r, r);
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(*v.geometry);
      out.shape = RobotModel::Visual::Shape::kMesh;
      out.mesh = m.filename;
      out.scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
      break;
    }
  }
  if (v.material) {
    const auto& c = v.material->color;
    out.rgba = Eigen::Vector4d(c.r, c.g, c.b, c.a);
  }
  return out;
}

/// The visuals of the base link and of each segment's link, in chain order.
std::vector<RobotModel::Visual> visuals_of(const urdf::ModelInterface& model,
                                           const std::string& base, const KDL::Chain& chain) {
  std::vector<RobotModel::Visual> out;
  const auto add = [&](const std::string& name, int segment) {
    const auto link = model.getLink(name);
    if (!link) return;
    auto all = link->visual_array;
    if (all.empty() && link->visual) all.push_back(link->visual);
    for (const auto& v : all) {
      if (!v) continue;
      if (auto x = visual_of(*v, segment, name)) out.push_back(std::move(*x));
    }
  };
  add(base, -1);
  for (unsigned i = 0; i < chain.getNrOfSegments(); ++i)
    add(chain.getSegment(i).getName(), static_cast<int>(i));
  return out;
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

namespace {
/// A number no other chain has had: a thread's copy of a chain is known by it.
std::uint64_t next_chain_id() {
  static std::atomic<std::uint64_t> next{0};
  return ++next;
}
}  // namespace

struct RobotModel::Impl {
  std::string name;
  std::string xml;  ///< the URDF as read
  /// Only ever read through here(), on the thread of the call: KDL's joints keep their last
  /// pose in mutable members, so two threads posing one KDL::Chain at once race on them.
  KDL::Chain chain;
  std::uint64_t chain_id = next_chain_id();  ///< a new one whenever `chain` changes
  /// This thread's copy of `chain`, made on its first use here.
  [[nodiscard]] const KDL::Chain& here() const {
    struct Copy {
      std::uint64_t id;
      KDL::Chain chain;
    };
    thread_local std::vector<std::unique_ptr<Copy>> copies;  // the newest last
    for (auto it = copies.rbegin(); it != copies.rend(); ++it) {
      if ((*it)->id == chain_id) return (*it)->chain;
    }
    if (copies.size() >= 256) copies.erase(copies.begin());  // the longest unused
    copies.push_back(std::make_unique<Copy>(Copy{chain_id, chain}));
    return copies.back()->chain;
  }
  std::vector<JointInfo> joints;
  std::optional<ClosedFormIk> closed_form;
  std::string solver_note;
  ReachBounds bounds;
  std::vector<Workcell::ArmCapsule> capsules;  ///< the simulation's, for self_contact()
  std::vector<RobotModel::Visual> visuals;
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
  impl_->chain_id = next_chain_id();
  fit_solver();
}

const std::vector<RobotModel::Visual>& RobotModel::visuals() const noexcept {
  return impl_->visuals;
}

const std::string& RobotModel::name() const noexcept { return impl_->name; }
const std::string& RobotModel::urdf_xml() const noexcept { return impl_->xml; }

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
  impl->xml = xml;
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
  impl->visuals = visuals_of(*model, base, impl->chain);
  RobotModel out(std::move(impl));
  out.fit_solver();
  return out;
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

KDL::Frame to_kdl(const Eigen::Isometry3d& t) {
  KDL::Frame f;
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 3; ++c) f.M(r, c) = t.linear()(r, c);
    f.p[r] = t.translation()[r];
  }
  return f;
}

/// Walks `chain` at `q` once from the frame `f`, calling `at(k, frame)` with the frame at the end
/// of each segment k; returns the last.
template <typename At>
KDL::Frame walk_chain(const KDL::Chain& chain, const Eigen::VectorXd& q, KDL::Frame f, At&& at) {
  unsigned j = 0;
  std::size_t k = 0;
  for (const auto& seg : chain.segments) {
    const bool moving = seg.getJoint().getType() != KDL::Joint::None;
    f = f * seg.pose(moving ? q[j] : 0.0);
    if (moving) ++j;
    at(k++, f);
  }
  return f;
}

KDL::JntArray to_kdl(const Eigen::VectorXd& q) {
  KDL::JntArray jq(static_cast<unsigned>(q.size()));
  for (Eigen::Index i = 0; i < q.size(); ++i) jq(static_cast<unsigned>(i)) = q[i];
  return jq;
}

}  // namespace

Eigen::Isometry3d RobotModel::forward(const Eigen::VectorXd& q) const {
  KDL::ChainFkSolverPos_recursive fk(impl_->here());
  KDL::Frame f;
  fk.JntToCart(to_kdl(q), f);
  return to_eigen(f);
}

std::vector<Eigen::Isometry3d> RobotModel::segment_frames(const Eigen::VectorXd& q) const {
  // One pass down the chain (JntToCart per segment would redo the whole prefix each time).
  std::vector<Eigen::Isometry3d> out;
  const auto& chain = impl_->here();
  out.reserve(chain.getNrOfSegments());
  walk_chain(chain, q, KDL::Frame::Identity(),
             [&](std::size_t, const KDL::Frame& f) { out.push_back(to_eigen(f)); });
  return out;
}

Eigen::Isometry3d RobotModel::segment_origins(const Eigen::Isometry3d& base,
                                              const Eigen::VectorXd& q,
                                              std::vector<Eigen::Vector3d>& out) const {
  const auto& chain = impl_->here();
  out.resize(chain.getNrOfSegments());
  return to_eigen(walk_chain(chain, q, to_kdl(base), [&](std::size_t k, const KDL::Frame& f) {
    out[k] = Eigen::Vector3d(f.p.x(), f.p.y(), f.p.z());
  }));
}

std::vector<std::string> RobotModel::segment_names() const {
  std::vector<std::string> out;
  for (const auto& seg : impl_->chain.segments) out.push_back(seg.getName());
  return out;
}

std::vector<RobotModel::Segment> RobotModel::segments() const {
  std::vector<Segment> out;
  for (const auto& seg : impl_->here().segments) {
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
  // Outside the reach bounds no configuration puts the tool there (a proof, and the common
  // answer for the far robots of a large cell).
  const double d = (point - impl_->bounds.centre).norm();
  if (d > impl_->bounds.outer_m + tolerance_m || d < impl_->bounds.inner_m - tolerance_m)
    return false;
  // Position only: the LMA solver with no weight on orientation.
  Eigen::Matrix<double, 6, 1> weights;
  weights << 1, 1, 1, 0, 0, 0;
  KDL::ChainIkSolverPos_LMA ik(impl_->here(), weights, 1e-6, 500, 1e-15);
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

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kLimitSlack = 1e-9;  // rad or m: a value this far past a limit is at it

/// How far from `preferred` a configuration is: the squared joint distance (a wrist turned
/// over costs what it turns, even where the shoulder's motion takes longer), then the time the
/// slowest joint needs at its velocity limit.
std::pair<double, double> distance(const Eigen::VectorXd& q, const Eigen::VectorXd& preferred,
                                   const std::vector<JointInfo>& joints) {
  double t = 0, d2 = 0;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const double d = std::abs(q[k] - preferred[k]);
    const double v = joints[i].max_velocity > 0 ? joints[i].max_velocity : 1.0;
    t = std::max(t, d / v);
    d2 += d * d;
  }
  return {d2, t};
}

/// Every value of a revolute joint equal to `raw` modulo 2 pi within [lo, hi].
void turns_within(double raw, const JointInfo& j, std::vector<double>& out) {
  out.clear();
  const double first = std::ceil((j.lower - kLimitSlack - raw) / kTwoPi);
  const double last = std::floor((j.upper + kLimitSlack - raw) / kTwoPi);
  for (double k = first; k <= last; ++k)
    out.push_back(std::clamp(raw + k * kTwoPi, j.lower, j.upper));
}

/// Calls `f` with every configuration within the limits equal to `raw` modulo 2 pi at each
/// joint (almost always one); false, without calling, when a joint has none (`*outside` set to
/// the first such joint).
template <typename F>
bool for_each_turn(const Eigen::Matrix<double, 6, 1>& raw, const std::vector<JointInfo>& joints,
                   F&& f, std::size_t* outside = nullptr) {
  std::array<std::vector<double>, 6> turns;
  for (std::size_t j = 0; j < 6; ++j) {
    turns_within(raw[static_cast<Eigen::Index>(j)], joints[j], turns[j]);
    if (turns[j].empty()) {
      if (outside) *outside = j;
      return false;
    }
  }
  std::array<std::size_t, 6> at{};
  Eigen::VectorXd q(6);
  for (;;) {
    for (std::size_t j = 0; j < 6; ++j) q[static_cast<Eigen::Index>(j)] = turns[j][at[j]];
    f(q);
    std::size_t j = 0;
    while (j < 6 && ++at[j] == turns[j].size()) at[j++] = 0;
    if (j == 6) return true;
  }
}

std::array<double, 4> wrist_limits(const std::vector<JointInfo>& joints) {
  return {joints[3].lower, joints[3].upper, joints[5].lower, joints[5].upper};
}

double pose_error_m(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}
double pose_error_rad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

}  // namespace

RobotModel::IkSolver RobotModel::ik_solver() const noexcept {
  return impl_->closed_form ? IkSolver::kClosedForm : IkSolver::kNumerical;
}
const std::string& RobotModel::ik_solver_note() const noexcept { return impl_->solver_note; }
const RobotModel::ReachBounds& RobotModel::reach_bounds() const noexcept { return impl_->bounds; }

void RobotModel::fit_solver() {
  auto& m = *impl_;
  m.capsules = Workcell::arm_capsules(*this);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dof()));
  const auto frames = segment_frames(zero);
  const auto segs = segments();
  // The reach bounds: from the first moving joint's frame (no joint moves it) on, the lengths
  // between consecutive frames are fixed; a prismatic joint adds its travel.
  {
    std::size_t first = 0;
    while (first < segs.size() && segs[first].joint == Segment::Joint::kFixed) ++first;
    ReachBounds b;
    if (first < frames.size()) b.centre = frames[first].translation();
    double sum = 0, longest = 0;
    bool prismatic = false;
    for (std::size_t i = first + 1; i < frames.size(); ++i) {
      const double l = (frames[i].translation() - frames[i - 1].translation()).norm();
      sum += l;
      longest = std::max(longest, l);
    }
    for (const auto& j : m.joints) {
      if (j.prismatic) {
        prismatic = true;
        sum += std::max(std::abs(j.lower), std::abs(j.upper));
      }
    }
    b.outer_m = sum;
    b.inner_m = prismatic ? 0.0 : std::max(0.0, longest - (sum - longest));
    m.bounds = b;
  }
  m.closed_form.reset();
  std::vector<ClosedFormIk::Axis> axes;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    if (segs[i].joint == Segment::Joint::kFixed) continue;
    if (segs[i].joint == Segment::Joint::kPrismatic) {
      m.solver_note = "numerical: joint '" + segs[i].link + "' is prismatic";
      return;
    }
    axes.push_back({frames[i].linear() * segs[i].axis, frames[i].translation()});
  }
  std::string why;
  auto cf = ClosedFormIk::fit(axes, frames.back(), why);
  if (!cf) {
    m.solver_note = "numerical: " + why;
    return;
  }
  // The geometry is checked, not trusted: configurations drawn over the whole joint ranges
  // must each be among the closed form's solutions for their own pose, and every solution
  // must reproduce the pose.
  std::mt19937_64 rng(0x6d72732d696bULL);
  const auto wrist = wrist_limits(m.joints);
  for (int trial = 0; trial < 64; ++trial) {
    const Eigen::VectorXd q = random_configuration(rng);
    const Eigen::Isometry3d pose = forward(q);
    const auto sols = cf->solve(pose, q, wrist);
    bool found = false;
    for (const auto& s : sols.q) {
      const Eigen::Isometry3d got = forward(s);
      if (pose_error_m(got, pose) > 1e-8 || pose_error_rad(got, pose) > 1e-8) {
        m.solver_note =
            "numerical: the closed form's check at load failed (a solution that does not "
            "reproduce its pose)";
        return;
      }
      bool same = true;
      for (Eigen::Index k = 0; k < 6; ++k)
        same = same && std::abs(std::remainder(s[k] - q[k], kTwoPi)) < 1e-6;
      found = found || same;
    }
    if (!found && !sols.singular) {
      m.solver_note =
          "numerical: the closed form's check at load failed (a configuration it did not find)";
      return;
    }
  }
  m.solver_note = "closed form: " + cf->describe();
  m.closed_form = std::move(cf);
}

std::vector<Eigen::VectorXd> RobotModel::all_solutions(const Eigen::Isometry3d& target) const {
  std::vector<Eigen::VectorXd> out;
  const auto& m = *impl_;
  if (!m.closed_form) return out;
  const auto raw =
      m.closed_form->solve(target, Eigen::Matrix<double, 6, 1>::Zero(), wrist_limits(m.joints));
  for (const auto& r : raw.q)
    for_each_turn(r, m.joints, [&](const Eigen::VectorXd& q) { out.push_back(q); });
  return out;
}

std::optional<std::string> RobotModel::self_contact(const Eigen::VectorXd& q) const {
  const auto& caps = impl_->capsules;
  if (caps.size() < 3) return std::nullopt;
  const auto frames = segment_frames(q);
  const auto names = segment_names();
  // Each capsule's axis, its caps ending at the frames (as the simulation's).
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> axes;
  for (const auto& c : caps) {
    const Eigen::Vector3d a = c.segment == 0 ? Eigen::Vector3d(Eigen::Vector3d::Zero())
                                             : Eigen::Vector3d(frames[c.segment - 1].translation());
    const Eigen::Vector3d b = frames[c.segment].translation();
    const Eigen::Vector3d mid = (a + b) / 2, axis = (b - a).normalized();
    const double half = std::max((b - a).norm() - 2 * c.radius_m, 1e-3) / 2;
    axes.emplace_back(mid - axis * half, mid + axis * half);
  }
  // Neighbours along the capsules always touch at their joint: every other pair.
  for (std::size_t i = 0; i < caps.size(); ++i) {
    for (std::size_t j = i + 2; j < caps.size(); ++j) {
      const double gap =
          detail::segment_distance(axes[i].first, axes[i].second, axes[j].first, axes[j].second) -
          caps[i].radius_m - caps[j].radius_m;
      if (gap < 0) return names[caps[i].segment] + " and " + names[caps[j].segment];
    }
  }
  return std::nullopt;
}

std::optional<RobotModel::IkAnswer> RobotModel::outside_bounds(const Eigen::Isometry3d& target,
                                                               const IkOptions& options) const {
  const auto& b = impl_->bounds;
  const double d = (target.translation() - b.centre).norm();
  if (d <= b.outer_m + options.position_tolerance_m &&
      d >= b.inner_m - options.position_tolerance_m)
    return std::nullopt;
  std::ostringstream why;
  why.precision(4);
  why << "the pose is " << d << " m from the arm's first joint, outside its reach bounds ["
      << b.inner_m << ", " << b.outer_m << "] m";
  IkAnswer answer;
  answer.status = IkAnswer::Status::kUnreachable;
  answer.why = why.str();
  return answer;
}

bool RobotModel::reproduces(const Eigen::VectorXd& q, const Eigen::Isometry3d& target,
                            const IkOptions& options) const {
  const Eigen::Isometry3d got = forward(q);
  return pose_error_m(got, target) <= options.position_tolerance_m &&
         pose_error_rad(got, target) <= options.angle_tolerance_rad;
}

std::optional<RobotModel::IkAnswer> RobotModel::closed_form_answer(const Eigen::Isometry3d& target,
                                                                   const Eigen::VectorXd& seed,
                                                                   const IkOptions& options,
                                                                   bool& proof_spoilt) const {
  const auto& m = *impl_;
  Eigen::Matrix<double, 6, 1> free;
  for (Eigen::Index k = 0; k < 6; ++k) free[k] = seed[k];
  const auto raw = m.closed_form->solve(target, free, wrist_limits(m.joints));
  // Every configuration within the limits that reproduces the pose, nearest first.
  std::vector<std::pair<std::pair<double, double>, Eigen::VectorXd>> found;
  std::map<std::string, int> limiting;  // joint -> how many solutions it rules out
  for (const auto& r : raw.q) {
    std::size_t outside = 0;
    const bool any = for_each_turn(
        r, m.joints,
        [&](const Eigen::VectorXd& q) {
          if (reproduces(q, target, options)) {
            found.emplace_back(distance(q, seed, m.joints), q);
          } else {
            proof_spoilt = true;  // (not expected: the closed form is exact)
          }
        },
        &outside);
    if (!any) ++limiting[m.joints[outside].name];
  }
  IkAnswer answer;
  if (!found.empty()) {
    std::stable_sort(found.begin(), found.end(),
                     [](const auto& x, const auto& y) { return x.first < y.first; });
    // The nearest clear of the arm's own body, else the nearest: the capsules are the
    // simulation's approximation, so a contact between them orders the choice but proves
    // nothing about reach.
    const auto clear = std::find_if(found.begin(), found.end(),
                                    [&](const auto& f) { return !self_contact(f.second); });
    answer.status = IkAnswer::Status::kFound;
    answer.q = (clear == found.end() ? found.front() : *clear).second;
    return answer;
  }
  if (raw.singular || raw.clamped || proof_spoilt) {
    proof_spoilt = true;  // a singular or tangent pose: the numerical solver looks further
    return std::nullopt;
  }
  answer.status = IkAnswer::Status::kUnreachable;
  if (raw.q.empty()) {
    answer.why = "no configuration of the arm puts its wrist centre there (closed form)";
    return answer;
  }
  std::ostringstream why;
  why << "each of the " << raw.q.size()
      << " configurations reaching it (closed form) is outside the joint limits (";
  bool first = true;
  for (const auto& [joint, n] : limiting) {
    why << (first ? "" : ", ") << joint << ": " << n;
    first = false;
  }
  why << ")";
  answer.why = why.str();
  return answer;
}

std::optional<Eigen::VectorXd> RobotModel::numerical_solution(const Eigen::Isometry3d& target,
                                                              const Eigen::VectorXd& seed,
                                                              std::mt19937_64& rng,
                                                              const IkOptions& options) const {
  // KDL's LMA (no limits; its answer wrapped into them), then KDL's joint-limited
  // Newton-Raphson from the same start, from the seed and each restart.
  const auto& m = *impl_;
  const auto n = static_cast<unsigned>(dof());
  const auto& chain = m.here();
  KDL::ChainIkSolverPos_LMA lma(chain, 1e-6, 500, 1e-15);
  KDL::JntArray lo(n), hi(n);
  for (unsigned i = 0; i < n; ++i) {
    lo(i) = m.joints[i].lower;
    hi(i) = m.joints[i].upper;
  }
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainIkSolverVel_pinv vel(chain);
  KDL::ChainIkSolverPos_NR_JL nr(chain, lo, hi, fk, vel, 200, 1e-7);
  const KDL::Frame goal = to_kdl(target);
  KDL::JntArray start(n), out(n);
  for (int attempt = 0; attempt <= options.restarts; ++attempt) {
    const Eigen::VectorXd s = attempt == 0 ? seed : random_configuration(rng);
    for (unsigned i = 0; i < n; ++i) start(i) = s[i];
    // The solver's own convergence test is not ours: check the pose it found.
    if (lma.CartToJnt(start, goal, out) >= 0) {
      if (auto q = within_limits(out, m.joints); q && reproduces(*q, target, options)) return q;
    }
    if (nr.CartToJnt(start, goal, out) >= 0) {
      if (auto q = within_limits(out, m.joints); q && reproduces(*q, target, options)) return q;
    }
  }
  return std::nullopt;
}

RobotModel::IkAnswer RobotModel::solve(const Eigen::Isometry3d& target,
                                       const Eigen::VectorXd& preferred, std::mt19937_64& rng,
                                       const IkOptions& options) const {
  if (auto out = outside_bounds(target, options)) return *out;
  Eigen::VectorXd seed = preferred;
  if (seed.size() != static_cast<Eigen::Index>(dof()))
    seed = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dof()));
  bool proof_spoilt = false;  // a branch the closed form could not settle
  if (impl_->closed_form && options.closed_form) {
    if (auto settled = closed_form_answer(target, seed, options, proof_spoilt)) return *settled;
  }
  IkAnswer answer;
  if (auto q = numerical_solution(target, seed, rng, options)) {
    answer.status = IkAnswer::Status::kFound;
    answer.q = *q;
    return answer;
  }
  answer.status = IkAnswer::Status::kNotFound;
  answer.why = "the numerical solver found no solution within the limits from " +
               std::to_string(options.restarts + 1) + " starts" +
               (proof_spoilt ? " (a singular pose, or one at the edge of the workspace, where the "
                               "closed form proves nothing)"
                             : "");
  return answer;
}

}  // namespace mrs::sim
