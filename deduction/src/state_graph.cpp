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

// Each chain of lowest successors is followed once: the states on it take the answer of where
// it ends (state 0, a state already answered, no successor, or a state already on the chain).
// (Sweeps over the states marking those whose lowest successor is marked read sequentially, but
// took more time on SwimmingPool-PT-02: its chains turn between higher and lower states often.)
std::vector<std::uint8_t> reach_initial_by_lowest(const Graph& g, std::uint64_t states) {
  constexpr std::uint8_t kUnknown = 2;
  constexpr std::uint8_t kOnChain = 3;
  std::vector<std::uint8_t> reaches(states, kUnknown);
  if (states == 0) return reaches;
  reaches[0] = 1;
  std::vector<std::uint32_t> chain;
  for (std::uint64_t start = 1; start < states; ++start) {
    auto v = static_cast<std::uint32_t>(start);
    while (v != kNone && reaches[v] == kUnknown) {
      reaches[v] = kOnChain;
      chain.push_back(v);
      v = g.lowest[v];
    }
    const std::uint8_t answer = (v != kNone && reaches[v] == 1) ? 1 : 0;
    for (const auto c : chain) reaches[c] = answer;
    chain.clear();
  }
  return reaches;
}

// In state order: a lower successor's chain end is already in place.
void chain_ends(Graph& g, std::uint64_t states) {
  for (std::uint64_t v = 0; v < states; ++v) {
    const std::uint32_t low = g.lowest[v];
    g.lowest.set(v, low < v ? g.lowest[low] : static_cast<std::uint32_t>(v));
  }
}

// An iterative Tarjan search that notes, as it goes, which states have an edge into a finished
// component, so a component is known terminal when it is popped, without a second pass over its
// edges.
void for_each_terminal_component(
    std::uint64_t states, const Successors& successors,
    const std::function<void(const std::vector<std::uint32_t>&)>& on_terminal) {
  std::vector<std::uint32_t> low(states, 0);  // 0: not yet visited; else the Tarjan low-link
  std::vector<std::uint8_t> flags(states, 0);
  std::vector<std::uint32_t> stack;  // visited states whose component is not finished
  std::vector<std::uint32_t> members;
  std::vector<std::uint32_t> edges;  // the successors of the states on the call stack
  std::vector<std::uint32_t> scratch;
  struct Frame {
    std::uint32_t v;
    std::uint32_t index;
    std::uint64_t begin;  // of v's successors in `edges`
    std::uint64_t edge;
  };
  std::vector<Frame> call;
  std::uint32_t next_index = 1;

  const auto enter = [&](std::uint32_t v) {
    low[v] = next_index;
    scratch.clear();
    successors(v, scratch);
    const std::uint64_t begin = edges.size();
    edges.insert(edges.end(), scratch.begin(), scratch.end());
    call.push_back({v, next_index, begin, begin});
    ++next_index;
    stack.push_back(v);
  };
  for (std::uint32_t root = 0; root < states; ++root) {
    if (low[root] != 0) continue;
    enter(root);
    while (!call.empty()) {
      Frame& f = call.back();
      // The frame on top owns the end of `edges`: the frames above it are gone.
      if (f.edge < edges.size()) {
        const std::uint32_t w = edges[f.edge];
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
      edges.resize(f.begin);
      call.pop_back();
      if (is_root && pop_component(v, stack, flags, members)) on_terminal(members);
    }
  }
}

}  // namespace mrs::deduction::reach
