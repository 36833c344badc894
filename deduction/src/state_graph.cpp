#include "state_graph.hpp"

namespace mrs::deduction::reach {
namespace {

constexpr std::uint8_t kDone = 1;  // in a finished component
constexpr std::uint8_t kExit = 2;  // has an edge into another component

// Pops the component that `v` roots (the states above it on `stack`) into `members`, marking
// them done; whether it is terminal (none of them has an edge into another component).
bool pop_component(std::uint32_t v, std::vector<std::uint32_t>& stack,
                   std::vector<std::uint8_t>& flags, std::vector<std::uint32_t>& members) {
  members.clear();
  bool exits = false;
  std::uint32_t w;
  do {
    w = stack.back();
    stack.pop_back();
    exits = exits || (flags[w] & kExit) != 0;
    flags[w] |= kDone;
    members.push_back(w);
  } while (w != v);
  return !exits;
}

}  // namespace

// An iterative Tarjan search over the stored edges that notes, as it goes, which states have an
// edge into a finished component, so a component is known terminal when it is popped, without a
// second pass over its edges.
void for_each_terminal_component(
    const Graph& g, std::uint64_t states,
    const std::function<void(const std::vector<std::uint32_t>&)>& on_terminal) {
  std::vector<std::uint32_t> low(states, 0);  // 0: not yet visited; else the Tarjan low-link
  std::vector<std::uint8_t> flags(states, 0);
  std::vector<std::uint32_t> stack;  // visited states whose component is not finished
  std::vector<std::uint32_t> members;
  struct Frame {
    std::uint32_t v;
    std::uint32_t index;
    std::uint64_t edge;
    std::uint64_t end;
  };
  std::vector<Frame> call;
  std::uint32_t next_index = 1;

  const auto enter = [&](std::uint32_t v) {
    low[v] = next_index;
    call.push_back({v, next_index, g.offsets[v], g.offsets[v + 1]});
    ++next_index;
    stack.push_back(v);
  };
  for (std::uint32_t root = 0; root < states; ++root) {
    if (low[root] != 0) continue;
    enter(root);
    while (!call.empty()) {
      Frame& f = call.back();
      if (f.edge < f.end) {
        // The targets' entries are random accesses into large arrays: ask for them early.
        if (f.edge + 4 < f.end) __builtin_prefetch(&low[g.targets[f.edge + 4]]);
        const std::uint32_t w = g.targets[f.edge];
        if (low[w] == 0) {
          enter(w);  // the edge is looked at again when w is finished
          continue;
        }
        ++f.edge;
        if ((flags[w] & kDone) != 0) {
          flags[f.v] |= kExit;
        } else if (low[w] < low[f.v]) {
          low[f.v] = low[w];
        }
        continue;
      }
      const std::uint32_t v = f.v;
      const bool is_root = low[v] == f.index;
      call.pop_back();
      if (is_root && pop_component(v, stack, flags, members)) on_terminal(members);
    }
  }
}

// Whether every state reaches the initial one (state 0), which, as state 0 reaches every state,
// makes the graph one strongly connected component. Sweeps over the stored edges mark the
// states with an edge to a marked one, in descending then ascending state order by turns, so
// that a path back to state 0 is followed within one sweep as long as it runs the sweep's way
// through the breadth-first numbering (the models of the contest need two to eight sweeps).
// Reads are sequential and the marks fit in cache. Exact when it answers: all marked, or a sweep
// marking nothing (no unmarked state has an edge to a marked one). After `max_sweeps`, nullopt.
std::optional<bool> reaches_initial_everywhere(const Graph& g, std::uint64_t states,
                                               int max_sweeps) {
  std::vector<bool> reaches(states, false);
  reaches[0] = true;
  std::uint64_t marked = 1;
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    std::uint64_t added = 0;
    const auto visit = [&](std::uint64_t v) {
      if (reaches[v]) return;
      for (auto e = g.offsets[v]; e < g.offsets[v + 1]; ++e) {
        if (reaches[g.targets[e]]) {
          reaches[v] = true;
          ++added;
          return;
        }
      }
    };
    if (sweep % 2 == 0) {
      for (std::uint64_t v = states; v-- > 1;) visit(v);
    } else {
      for (std::uint64_t v = 1; v < states; ++v) visit(v);
    }
    marked += added;
    if (marked == states) return true;
    if (added == 0) return false;
  }
  return std::nullopt;
}

}  // namespace mrs::deduction::reach
