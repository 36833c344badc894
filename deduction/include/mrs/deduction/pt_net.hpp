#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mrs::deduction {

/// Tokens per place, indexed like `PtNet::places`.
using Marking = std::vector<std::uint32_t>;

/// `<toolspecific>` content from a PNML file, kept as XML text so that a round trip preserves
/// what other tools wrote.
struct ToolSpecific {
  std::string tool;
  std::string version;
  std::string xml;  ///< The whole element, as written.
};

struct Place {
  std::string id;
  std::string name;
  std::uint32_t initial = 0;
  std::vector<ToolSpecific> tool_specific;
};

/// A weighted arc between a place and a transition (`place` indexes `PtNet::places`).
struct ArcEnd {
  std::uint32_t place = 0;
  std::uint32_t weight = 1;
  friend bool operator==(const ArcEnd&, const ArcEnd&) = default;
};

struct Transition {
  std::string id;
  std::string name;
  std::vector<ArcEnd> pre;   ///< Tokens taken, one entry per input place.
  std::vector<ArcEnd> post;  ///< Tokens put, one entry per output place.
  std::vector<ToolSpecific> tool_specific;
};

/// A place/transition net: places, transitions, weighted arcs, an initial marking.
/// Plain data; the net is valid by construction when built through `add_*` (arcs refer to
/// existing nodes, several arcs between the same pair add their weights).
class PtNet {
 public:
  std::string id;
  std::string name;
  std::vector<Place> places;
  std::vector<Transition> transitions;
  std::vector<ToolSpecific> tool_specific;  ///< Net-level `<toolspecific>` elements.

  std::uint32_t add_place(std::string place_id, std::uint32_t initial = 0,
                          std::string place_name = {});
  std::uint32_t add_transition(std::string transition_id, std::string transition_name = {});
  /// Adds `weight` to the arc place -> transition (an input of the transition).
  void add_input(std::uint32_t transition, std::uint32_t place, std::uint32_t weight = 1);
  /// Adds `weight` to the arc transition -> place (an output of the transition).
  void add_output(std::uint32_t transition, std::uint32_t place, std::uint32_t weight = 1);

  [[nodiscard]] std::optional<std::uint32_t> find_place(const std::string& place_id) const;
  [[nodiscard]] std::optional<std::uint32_t> find_transition(const std::string& t_id) const;

  [[nodiscard]] Marking initial_marking() const;
  [[nodiscard]] bool enabled(const Marking& m, std::uint32_t transition) const;
  /// The marking after firing `transition` in `m`; `transition` must be enabled.
  [[nodiscard]] Marking fire(const Marking& m, std::uint32_t transition) const;
  [[nodiscard]] std::size_t arc_count() const;
};

}  // namespace mrs::deduction
