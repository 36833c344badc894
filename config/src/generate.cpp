#include "mrs/config/generate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <vector>

#include "mrs/core/workcell_model.hpp"

namespace mrs::config {
namespace {

constexpr double kPitch = 3.5;  // m between stations

// A station's pallets (offsets from its first robot's base), each in reach of a gripper robot
// and clear of the welder. A pallet takes one composite (IsPalletFree), so a station makes
// as many assemblies as it has pallets; the other parts are stock the script leaves alone.
constexpr double kPallets[][2] = {{0.2, 0.8}, {2.0, 1.0}, {-0.45, 0.75}};
constexpr std::size_t kPalletsPerStation = std::size(kPallets);

/// "1", "1b", "1c": names station 1's pallets (pallet_1b) and their tops (pallet_top_1b).
std::string pallet_suffix(std::size_t station, std::size_t k) {
  const std::string n = std::to_string(station + 1);
  return k == 0 ? n : n + static_cast<char>('a' + k);
}
std::string pallet_location(std::size_t station, std::size_t k) {
  return "pallet_top_" + pallet_suffix(station, k);
}

struct Station {
  double x, y;
  int robots;  // 1..3 of the unit's robots present
  bool blocked;
  std::vector<std::string> parts_1, parts_2;  // near robot 1, near robot 2
};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

struct Layout {
  std::vector<Station> stations;
  std::vector<std::pair<std::string, std::pair<double, double>>> parts;  // id -> (x, y)
};

Layout layout(const GenerateOptions& o) {
  Layout l;
  const int n_stations = std::max(1, (o.robots + 2) / 3);
  const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n_stations))));
  std::mt19937_64 rng(o.seed);
  for (int s = 0; s < n_stations; ++s) {
    const int column = s % columns;
    const int row = s / columns;
    Station st{column * kPitch, row * kPitch, std::min(3, o.robots - 3 * s), false, {}, {}};
    st.blocked = std::uniform_real_distribution<double>(0, 1)(rng) < 0.5;
    l.stations.push_back(st);
  }
  // Part slots: a 0.15 m grid around each station, within the grippers' reach and clear of the
  // welding location, the parking places, the pallet and the robots' bases.
  struct Slot {
    int station;
    int near;  // 1 or 2
    double x, y;
  };
  std::vector<Slot> slots;
  for (int s = 0; s < n_stations; ++s) {
    const auto& st = l.stations[static_cast<std::size_t>(s)];
    // The welding location, the parking places, the robots' bases, and the pallets.
    const double keep_out[][2] = {{0.8, 0.0}, {0.35, 0.45}, {1.2, -0.6},
                                  {0.0, 0.0}, {1.5, 0.35},  {0.8, 1.1}};
    // Bars 0.16 x 0.08: slots 0.25 m apart along x, 0.15 m along y.
    for (double dx = -0.9; dx <= 2.5; dx += 0.25) {
      for (double dy = -1.2; dy <= 0.3; dy += 0.15) {
        bool clear = true;
        for (const auto& k : keep_out) clear = clear && std::hypot(dx - k[0], dy - k[1]) > 0.32;
        for (const auto& k : kPallets) clear = clear && std::hypot(dx - k[0], dy - k[1]) > 0.32;
        if (!clear) continue;
        const double r1 = std::hypot(dx, dy), r2 = std::hypot(dx - 1.5, dy - 0.35);
        if (st.robots >= 1 && r1 > 0.5 && r1 < 0.8)
          slots.push_back({s, 1, st.x + dx, st.y + dy});
        else if (st.robots >= 2 && r2 > 0.6 && r2 < 1.0)
          slots.push_back({s, 2, st.x + dx, st.y + dy});
      }
    }
  }
  std::shuffle(slots.begin(), slots.end(), rng);
  // Spread parts over the stations evenly: take slots round-robin by station.
  std::vector<std::vector<Slot>> by_station(static_cast<std::size_t>(n_stations));
  for (const auto& sl : slots) by_station[static_cast<std::size_t>(sl.station)].push_back(sl);
  int made = 0;
  for (std::size_t round = 0; made < o.parts; ++round) {
    bool any = false;
    for (auto& list : by_station) {
      if (round >= list.size() || made >= o.parts) continue;
      any = true;
      const auto& sl = list[round];
      const std::string id = "part_" + std::to_string(++made);
      l.parts.push_back({id, {sl.x, sl.y}});
      auto& st = l.stations[static_cast<std::size_t>(sl.station)];
      (sl.near == 1 ? st.parts_1 : st.parts_2).push_back(id);
    }
    if (!any) break;  // the cell is full
  }
  return l;
}

}  // namespace

int generated_assemblies(const GenerateOptions& o) {
  int n = 0;
  for (const auto& st : layout(o).stations) {
    if (st.robots == 3) {
      n += static_cast<int>(std::min({st.parts_1.size(), st.parts_2.size(), kPalletsPerStation}));
    }
  }
  return n;
}

namespace {

void write_robots(std::ostream& y, const Layout& l, const std::string& cfg) {
  int robot = 0;
  const char* urdf[] = {"mrs_arm_gripper_s.urdf", "mrs_arm_gripper_m.urdf", "mrs_arm_welder.urdf"};
  const double at[][2] = {{0.0, 0.0}, {1.5, 0.35}, {0.8, 1.1}};
  const char* home[] = {"[0.0, -0.2, 0.5, 0.0, 1.2, 0.0]", "[0.0, -0.2, 0.5, 0.0, 1.2, 0.0]",
                        "[-1.57, -0.2, 0.5, 0.0, 1.2, 0.0]"};
  for (std::size_t s = 0; s < l.stations.size(); ++s) {
    const auto& st = l.stations[s];
    for (int k = 0; k < st.robots; ++k) {
      ++robot;
      y << "  - id: robot_" << robot << "\n    urdf: " << cfg << "/robots/" << urdf[k]
        << "\n    base: {xyz: [" << num(st.x + at[k][0]) << ", " << num(st.y + at[k][1])
        << ", 0.0]}\n    home: " << home[k] << "\n";
      if (k < 2) {
        y << "    tools: [{name: gripper_" << robot
          << ", kind: gripper, max_object_m: 0.5}]\n    payload_kg: " << (k == 0 ? 5 : 10)
          << "\n    capabilities: [grasp]\n";
      } else {
        y << "    tools: [{name: torch_" << robot << ", kind: welding_torch, processes: [arc]}]\n"
          << "    payload_kg: 2\n    capabilities: [weld]\n";
      }
    }
  }
}

void write_objects(std::ostream& y, const Layout& l) {
  for (const auto& [id, p] : l.parts) {
    // The case study's bars: grip points at either end, so two grippers side by side keep clear.
    y << "  - id: " << id
      << "\n    kind: metal_part\n    size_m: [0.16, 0.08, 0.08]\n    mass_kg: 1.5\n"
      << "    pose: {xyz: [" << num(p.first) << ", " << num(p.second) << ", 0.04]}\n"
      << "    grip_points:\n      - {name: east_top, xyz: [0.04, 0, 0.04], approach: down, tools: "
         "[gripper]}\n"
      << "      - {name: west_top, xyz: [-0.04, 0, 0.04], approach: down, tools: [gripper]}\n"
      << "    welding_spots:\n      - {name: west_edge, xyz: [-0.08, 0, 0.04], process: arc}\n"
      << "      - {name: east_edge, xyz: [0.08, 0, 0.04], process: arc}\n";
  }
  for (std::size_t s = 0; s < l.stations.size(); ++s) {
    const auto& st = l.stations[s];
    if (st.blocked && st.robots >= 2) {
      y << "  - id: obstacle_" << s + 1
        << "\n    kind: obstacle\n    size_m: [0.12, 0.12, 0.12]\n    mass_kg: 0.8\n"
        << "    pose: {xyz: [" << num(st.x + 0.8) << ", " << num(st.y) << ", 0.06]}\n"
        << "    grip_points: [{name: top, xyz: [0, 0, 0.06], approach: down}]\n";
    }
    for (std::size_t k = 0; k < kPalletsPerStation; ++k) {
      y << "  - id: "
        << "pallet_" << pallet_suffix(s, k)
        << "\n    kind: pallet\n    fixed: true\n    size_m: [0.4, 0.4, 0.05]\n"
        << "    mass_kg: 5\n    pose: {xyz: [" << num(st.x + kPallets[k][0]) << ", "
        << num(st.y + kPallets[k][1]) << ", 0.025]}\n";
    }
  }
}

void write_locations(std::ostream& y, const Layout& l) {
  for (std::size_t s = 0; s < l.stations.size(); ++s) {
    const auto& st = l.stations[s];
    const auto n = std::to_string(s + 1);
    y << "  - {name: welding_" << n << ", kind: welding, at: [" << num(st.x + 0.8) << ", "
      << num(st.y) << ", 0.0], size_m: [0.3, 0.3, 0.2]}\n"
      << "  - {name: parking_" << n << "a, kind: parking, at: [" << num(st.x + 1.2) << ", "
      << num(st.y - 0.6) << ", 0.0], size_m: [0.2, 0.2, 0.2]}\n"
      << "  - {name: parking_" << n << "b, kind: parking, at: [" << num(st.x + 0.35) << ", "
      << num(st.y + 0.45) << ", 0.0], size_m: [0.2, 0.2, 0.2]}\n";
    for (std::size_t k = 0; k < kPalletsPerStation; ++k) {
      y << "  - {name: " << pallet_location(s, k) << ", kind: pallet, at: ["
        << num(st.x + kPallets[k][0]) << ", " << num(st.y + kPallets[k][1])
        << ", 0.05], size_m: [0.4, 0.4, 0.2]}\n";
    }
  }
}

/// The operators' script: they take the complete stations in turn; at each, assemblies one
/// after another. No station with a pair of parts: an empty script, still a list.
void write_script(std::ostream& y, const Layout& l, const GenerateOptions& o) {
  std::vector<int> complete;
  for (std::size_t s = 0; s < l.stations.size(); ++s) {
    if (l.stations[s].robots == 3) complete.push_back(static_cast<int>(s));
  }
  const int ops = std::max(1, o.operators);
  std::vector<double> clock(static_cast<std::size_t>(ops), 1.0);
  std::vector<std::size_t> next(l.stations.size(), 0);
  bool any = true;
  bool written = false;
  while (any) {
    any = false;
    for (std::size_t i = 0; i < complete.size(); ++i) {
      const auto s = static_cast<std::size_t>(complete[i]);
      const auto& st = l.stations[s];
      const std::size_t k = next[s];
      if (k >= st.parts_1.size() || k >= st.parts_2.size() || k >= kPalletsPerStation) continue;
      any = true;
      written = true;
      ++next[s];
      const auto op = i % static_cast<std::size_t>(ops);
      double& t = clock[op];
      const std::string who = "operator_" + std::to_string(op + 1);
      const std::string weld = "welding_" + std::to_string(s + 1);
      const std::string& a = st.parts_2[k];  // east of the seam, like metal_part_1
      const std::string& b = st.parts_1[k];
      auto line = [&](double at_s, const char* ev, const std::string& obj,
                      const std::string& extra = "") {
        y << "  - {time_s: " << num(at_s) << ", operator: " << who << ", event: " << ev
          << ", object: " << obj << extra << "}\n";
      };
      line(t, "select", a);
      line(t + 0.5, "drag", a, ", to: " + weld + ", offset_m: [0.08, 0, 0]");
      line(t + 1.0, "release", a);
      line(t + 2.0, "select", b);
      line(t + 2.5, "drag", b, ", to: " + weld + ", offset_m: [-0.08, 0, 0]");
      line(t + 3.0, "release", b);
      const std::string c = core::composite_id(a, b);
      line(t + o.assembly_period_s * 0.75, "select", c);
      line(t + o.assembly_period_s * 0.75 + 0.5, "drag", c, ", to: " + pallet_location(s, k));
      line(t + o.assembly_period_s * 0.75 + 1.0, "release", c);
      t += o.assembly_period_s;
    }
  }
  if (!written) y << "  []\n";
}

}  // namespace

std::string generate_scenario(const GenerateOptions& o) {
  const Layout l = layout(o);
  const std::string cfg = o.config_dir.empty() ? "config" : o.config_dir;
  std::ostringstream y;
  y << "# Generated by mrs generate --robots " << o.robots << " --parts " << o.parts
    << " --operators " << o.operators << " --seed " << o.seed << "\n"
    << "# Stations of the case study's unit on a " << kPitch
    << " m grid (docs/scenario-format.md).\n"
    << "scenario: generated_r" << o.robots << "_p" << o.parts << "_o" << o.operators << "_s"
    << o.seed << "\n"
    << "description: " << l.stations.size() << " weld stations, " << o.robots << " robots, "
    << l.parts.size() << " parts, " << o.operators << " operator(s)\n"
    << "seed: " << o.seed << "\n\nrobots:\n";
  write_robots(y, l, cfg);
  y << "\nobjects:\n";
  write_objects(y, l);
  y << "\nlocations:\n";
  write_locations(y, l);
  y << "\ntask_nets: [" << cfg << "/nets/metal_part.yaml]\npatterns: " << cfg
    << "/patterns\n\noperator_script:\n";
  write_script(y, l, o);
  return y.str();
}

}  // namespace mrs::config
