// The standard constraints on welding: spots, processes and parts that match; and where two
// objects touch to be welded.
#include "builtin.hpp"

#include <optional>
#include <string>

namespace mrs::planner {

std::optional<Eigen::Vector3d> weld_point(const Projection& w, int a, int b) {
  const auto& oa = w.object(a);
  const auto& ob = w.object(b);
  std::optional<Eigen::Vector3d> best;
  double best_d = kWeldContactM;
  for (const auto& s1 : oa.spec->welding_spots) {
    for (const auto& s2 : ob.spec->welding_spots) {
      const Eigen::Vector3d p1 = oa.pose * s1.position;
      const Eigen::Vector3d p2 = ob.pose * s2.position;
      const double d = (p1 - p2).norm();
      if (d <= best_d) {
        best_d = d;
        best = (p1 + p2) / 2;
      }
    }
  }
  return best;
}

}  // namespace mrs::planner

namespace mrs::planner::builtin {

Check spots_suitable(const Args& a, const EvalContext& c) {
  const auto* tool = tool_arg(a[0], a[1], c);
  const int o = object_arg(a[2], c);
  if (!tool || o < 0) return bad_args("needs a robot, its tool, an object");
  const auto& os = *c.world.object(o).spec;
  for (const auto& s : os.welding_spots) {
    if (std::find(tool->processes.begin(), tool->processes.end(), s.process) ==
        tool->processes.end()) {
      return result(c, false,
                    [&] {
                      return std::string(tool->name + " cannot do " + s.process +
                                         " welding (spot " + s.name + " of " + os.id + ")");
                    },
                    {os.id});
    }
  }
  return result(c, true,
                [&] { return std::string(tool->name + " does the welding " + os.id + " needs"); },
                {os.id});
}

Check spots_aligned(const Args& a, const EvalContext& c) {
  const int o1 = object_arg(a[0], c);
  const int o2 = object_arg(a[1], c);
  if (o1 < 0 || o2 < 0) return bad_args("needs two objects");
  const auto& n1 = c.world.object(o1).spec->id;
  const auto& n2 = c.world.object(o2).spec->id;
  if (auto p = weld_point(c.world, o1, o2)) {
    return result(c, true,
                  [&] {
                    return std::string("welding spots of " + n1 + " and " + n2 + " meet at " +
                                       Value(Pose(Eigen::Translation3d(*p))).to_string());
                  },
                  {n1, n2});
  }
  return result(
      c, false,
      [&] { return std::string("no welding spot of " + n1 + " is within 1 cm of one of " + n2); },
      {n1, n2});
}

Check has_spots(const Args& a, const EvalContext& c) {
  const int o = object_arg(a[0], c);
  if (o < 0) return bad_args("no object '" + id_of(a[0]) + "'");
  const auto& s = *c.world.object(o).spec;
  const bool ok = !s.welding_spots.empty();
  return result(c, ok,
                [&] {
                  return std::string(s.id + " has " + std::to_string(s.welding_spots.size()) +
                                     " welding spot(s)");
                },
                {s.id});
}

Check objects_match(const Args& a, const EvalContext& c) {
  const int o1 = object_arg(a[0], c);
  const int o2 = object_arg(a[1], c);
  if (o1 < 0 || o2 < 0) return bad_args("needs two objects");
  const auto& s1 = *c.world.object(o1).spec;
  const auto& s2 = *c.world.object(o2).spec;
  if (o1 == o2)
    return result(c, false, [&] { return std::string(s1.id + " cannot be welded to itself"); },
                  {s1.id});
  for (const auto& w1 : s1.welding_spots) {
    for (const auto& w2 : s2.welding_spots) {
      if (w1.process == w2.process) {
        return result(
            c, true,
            [&] {
              return std::string(s1.id + " and " + s2.id + " both take " + w1.process + " welding");
            },
            {s1.id, s2.id});
      }
    }
  }
  return result(c, false,
                [&] { return std::string(s1.id + " and " + s2.id + " share no welding process"); },
                {s1.id, s2.id});
}

}  // namespace mrs::planner::builtin
