#include "mrs/deduction/pt_net.hpp"

#include <cassert>

namespace mrs::deduction {
namespace {

void add_weight(std::vector<ArcEnd>& arcs, std::uint32_t place, std::uint32_t weight) {
  for (auto& a : arcs) {
    if (a.place == place) {
      a.weight += weight;
      return;
    }
  }
  arcs.push_back({place, weight});
}

}  // namespace

std::uint32_t PtNet::add_place(std::string place_id, std::uint32_t initial,
                               std::string place_name) {
  places.push_back({std::move(place_id), std::move(place_name), initial, {}});
  return static_cast<std::uint32_t>(places.size() - 1);
}

std::uint32_t PtNet::add_transition(std::string transition_id, std::string transition_name) {
  transitions.push_back({std::move(transition_id), std::move(transition_name), {}, {}, {}});
  return static_cast<std::uint32_t>(transitions.size() - 1);
}

void PtNet::add_input(std::uint32_t transition, std::uint32_t place, std::uint32_t weight) {
  assert(transition < transitions.size() && place < places.size());
  add_weight(transitions[transition].pre, place, weight);
}

void PtNet::add_output(std::uint32_t transition, std::uint32_t place, std::uint32_t weight) {
  assert(transition < transitions.size() && place < places.size());
  add_weight(transitions[transition].post, place, weight);
}

std::optional<std::uint32_t> PtNet::find_place(const std::string& place_id) const {
  for (std::uint32_t i = 0; i < places.size(); ++i) {
    if (places[i].id == place_id) return i;
  }
  return std::nullopt;
}

std::optional<std::uint32_t> PtNet::find_transition(const std::string& t_id) const {
  for (std::uint32_t i = 0; i < transitions.size(); ++i) {
    if (transitions[i].id == t_id) return i;
  }
  return std::nullopt;
}

Marking PtNet::initial_marking() const {
  Marking m(places.size());
  for (std::size_t i = 0; i < places.size(); ++i) m[i] = places[i].initial;
  return m;
}

bool PtNet::enabled(const Marking& m, std::uint32_t transition) const {
  for (const auto& a : transitions[transition].pre) {
    if (m[a.place] < a.weight) return false;
  }
  return true;
}

Marking PtNet::fire(const Marking& m, std::uint32_t transition) const {
  assert(enabled(m, transition));
  Marking next = m;
  for (const auto& a : transitions[transition].pre) next[a.place] -= a.weight;
  for (const auto& a : transitions[transition].post) next[a.place] += a.weight;
  return next;
}

std::size_t PtNet::arc_count() const {
  std::size_t n = 0;
  for (const auto& t : transitions) n += t.pre.size() + t.post.size();
  return n;
}

}  // namespace mrs::deduction
