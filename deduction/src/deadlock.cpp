#include "mrs/deduction/deadlock.hpp"

#include <algorithm>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "marking.hpp"
#include "state_store.hpp"

// The deadlock search: depth-first over the markings, firing in each the enabled transitions
// of a stubborn set. Storage and firing are the full explorer's (state_store.hpp, marking.hpp).
namespace mrs::deduction {
namespace reach {
namespace {

// What the closure rules look up, as flat arrays: per place the transitions adding tokens to it
// (more put than taken), per transition those taking tokens from one of its input places.
struct PlaceIndex {
  explicit PlaceIndex(const PtNet& net) {
    const std::size_t places = net.places.size();
    std::vector<std::vector<std::uint32_t>> takes(places), adds(places);
    for (std::uint32_t t = 0; t < net.transitions.size(); ++t) {
      const auto& tr = net.transitions[t];
      for (const auto& a : tr.pre) takes[a.place].push_back(t);
      for (const auto& a : tr.post) {
        std::uint32_t taken = 0;
        for (const auto& b : tr.pre) {
          if (b.place == a.place) taken = b.weight;
        }
        if (a.weight > taken) adds[a.place].push_back(t);
      }
    }
    const auto flatten = [](const std::vector<std::vector<std::uint32_t>>& lists,
                            std::vector<std::uint32_t>& begin, std::vector<std::uint32_t>& all) {
      begin.push_back(0);
      for (const auto& l : lists) {
        all.insert(all.end(), l.begin(), l.end());
        begin.push_back(static_cast<std::uint32_t>(all.size()));
      }
    };
    flatten(adds, adds_begin, adders);
    // Per transition, those taking from one of its input places, each once (Dekker-PT-015's
    // transitions share input places with many others, several places at a time).
    std::vector<std::vector<std::uint32_t>> conflicts(net.transitions.size());
    for (std::uint32_t t = 0; t < net.transitions.size(); ++t) {
      auto& c = conflicts[t];
      for (const auto& a : net.transitions[t].pre) {
        c.insert(c.end(), takes[a.place].begin(), takes[a.place].end());
      }
      std::sort(c.begin(), c.end());
      c.erase(std::unique(c.begin(), c.end()), c.end());
    }
    flatten(conflicts, conflicts_begin, conflicting);
  }
  std::vector<std::uint32_t> adds_begin, adders;
  std::vector<std::uint32_t> conflicts_begin, conflicting;
};

// Stubborn sets of markings, built by closure from a seed transition. The closure from a seed
// is the least set holding it that the two rules close, for a fixed choice of the place a
// disabled member waits on; a closed set holding another transition holds that one's closure
// too, so seeds already in a closure are not tried again (their sets are subsets, most often
// equal). Among the closures tried, the one with the fewest enabled members is taken.
template <typename Cells>
class StubbornSets {
 public:
  StubbornSets(const FlatNet& flat, const PlaceIndex& index, std::size_t transitions)
      : flat_(flat), index_(index), stamp_of_(transitions, 0), enabled_(transitions, 0) {}

  /// The enabled members, in index order, of a stubborn set of `m`, whose enabled transitions
  /// (in index order, at least one) are `enabled`.
  const std::vector<std::uint32_t>& of(const std::uint8_t* m,
                                       const std::vector<std::uint32_t>& enabled) {
    if (enabled.size() == 1) {
      best_ = enabled;
      return best_;
    }
    for (const auto t : enabled) enabled_[t] = 1;
    best_ = enabled;
    for (const auto seed : enabled) {
      if (covered_stamp_ != 0 && stamp_of_[seed] >= covered_stamp_) continue;
      if (close(m, seed, best_.size()) && members_.size() < best_.size()) best_ = members_;
      if (covered_stamp_ == 0) covered_stamp_ = stamp_;
      if (best_.size() == 1) break;
    }
    covered_stamp_ = 0;
    for (const auto t : enabled) enabled_[t] = 0;
    std::sort(best_.begin(), best_.end());
    return best_;
  }

 private:
  // The closure from `seed` into members_ (its enabled members); false, stopping early, once it
  // holds `limit` enabled transitions.
  bool close(const std::uint8_t* m, std::uint32_t seed, std::size_t limit) {
    ++stamp_;
    members_.clear();
    stack_.clear();
    add(seed);
    while (!stack_.empty()) {
      const std::uint32_t t = stack_.back();
      stack_.pop_back();
      if (enabled_[t] != 0) {
        members_.push_back(t);
        if (members_.size() >= limit) return false;
        // Whatever takes tokens from an input place of t could disable it or be disabled by it.
        for (auto k = index_.conflicts_begin[t]; k < index_.conflicts_begin[t + 1]; ++k) {
          add(index_.conflicting[k]);
        }
      } else {
        // t stays disabled until a transition adds tokens to a place it waits on.
        const std::uint32_t p = scapegoat(m, t);
        for (auto k = index_.adds_begin[p]; k < index_.adds_begin[p + 1]; ++k) {
          add(index_.adders[k]);
        }
      }
    }
    return true;
  }

  // An input place of disabled `t` holding too few tokens: the one with the fewest transitions
  // adding to it.
  std::uint32_t scapegoat(const std::uint8_t* m, std::uint32_t t) const {
    std::uint32_t best = 0;
    std::uint32_t fewest = ~std::uint32_t{0};
    for (auto i = flat_.pre_begin[t]; i < flat_.pre_begin[t + 1]; ++i) {
      const auto p = flat_.pre[i].place;
      if (Cells::get(m, p) >= flat_.pre[i].weight) continue;
      const std::uint32_t adders = index_.adds_begin[p + 1] - index_.adds_begin[p];
      if (adders < fewest) {
        fewest = adders;
        best = p;
      }
    }
    return best;
  }

  void add(std::uint32_t t) {
    if (stamp_of_[t] == stamp_) return;
    stamp_of_[t] = stamp_;
    stack_.push_back(t);
  }

  const FlatNet& flat_;
  const PlaceIndex& index_;
  // A transition is in the closure being built when its stamp is stamp_, and in one already
  // built for this marking when its stamp is at least covered_stamp_ (stamps only grow).
  std::vector<std::uint64_t> stamp_of_;
  std::uint64_t stamp_ = 0;
  std::uint64_t covered_stamp_ = 0;
  std::vector<std::uint8_t> enabled_;
  std::vector<std::uint32_t> stack_, members_, best_;
};

// Depth-first over markings packed by `Cells` (the newest state found is expanded next: a
// deadlock at depth d is found after about d expansions when the stubborn sets lead to it, where
// breadth-first order would expand every marking of the levels before), states numbered as
// found, each with the state and transition it was first reached by.
template <typename Cells>
class DeadlockSearch {
 public:
  DeadlockSearch(const PtNet& net, const FlatNet& flat, const PlaceIndex& index,
                 const DeadlockOptions& options)
      : net_(net),
        flat_(flat),
        options_(options),
        places_(net.places.size()),
        bytes_(Cells::bytes(places_)),
        store_(bytes_, memory_),
        table_(bytes_, store_, memory_),
        hasher_(flat, places_, net.transitions.size()),
        enabling_(flat, places_, net.transitions.size()),
        stubborn_(flat, index, net.transitions.size()),
        current_(bytes_),
        next_(bytes_) {}

  /// The report, or nullopt if some place exceeds what `Cells` holds.
  std::optional<DeadlockReport> run() {
    r_.stubborn_sets = options_.stubborn_sets;
    for (std::uint32_t p = 0; p < places_; ++p) {
      if (net_.places[p].initial > Cells::kMax) return std::nullopt;
      Cells::set(next_.data(), p, net_.places[p].initial);
    }
    if (!insert(hasher_(next_.data()), kNone, kNone)) return std::nullopt;
    while (!stack_.empty()) {
      const std::uint32_t s = stack_.back();
      stack_.pop_back();
      copy_bytes(current_.data(), store_.at(s), bytes_);
      const auto& enabled = enabling_.of(current_.data());
      if (enabled.empty()) {
        report_deadlock(s);
        break;
      }
      const auto& fire = options_.stubborn_sets ? stubborn_.of(current_.data(), enabled) : enabled;
      const std::uint64_t raw = hasher_.raw(current_.data());
      for (const auto t : fire) {
        if (!fire_into_next(t)) return std::nullopt;
        ++r_.edges;
        (void)insert(mix(raw + hasher_.delta(t)), s, t);
      }
    }
    r_.states = parent_.size();
    return std::move(r_);
  }

 private:
  // next_ = current_ after firing t; false if a place would exceed what `Cells` holds.
  bool fire_into_next(std::uint32_t t) {
    copy_bytes(next_.data(), current_.data(), bytes_);
    for (auto i = flat_.pre_begin[t]; i < flat_.pre_begin[t + 1]; ++i) {
      const auto p = flat_.pre[i].place;
      Cells::set(next_.data(), p, Cells::get(next_.data(), p) - flat_.pre[i].weight);
    }
    for (auto i = flat_.post_begin[t]; i < flat_.post_begin[t + 1]; ++i) {
      const auto p = flat_.post[i].place;
      const std::uint64_t v = std::uint64_t{Cells::get(next_.data(), p)} + flat_.post[i].weight;
      if (v > Cells::kMax) return false;
      Cells::set(next_.data(), p, v);
    }
    return true;
  }

  // Stores next_ (hash `hash`) as a new state reached from `parent` by `t`, unless it is known
  // or the state limit is reached; false only for the latter.
  bool insert(std::uint64_t hash, std::uint32_t parent, std::uint32_t t) {
    std::uint64_t pos = 0;
    if (table_.find(next_.data(), hash, pos) != kNone) return true;
    if (parent_.size() >= options_.max_states) {
      r_.complete = false;
      return false;
    }
    store_.push(next_.data());
    table_.insert(next_.data(), hash, static_cast<std::uint32_t>(parent_.size()), pos);
    stack_.push_back(static_cast<std::uint32_t>(parent_.size()));
    parent_.push_back(parent);
    parent_transition_.push_back(t);
    return true;
  }

  void report_deadlock(std::uint32_t s) {
    r_.deadlock = true;
    r_.complete = true;  // a deadlock found is the answer, whatever was left unexplored
    for (std::uint32_t v = s; parent_[v] != kNone; v = parent_[v]) {
      r_.witness.push_back(parent_transition_[v]);
    }
    std::reverse(r_.witness.begin(), r_.witness.end());
    r_.deadlock_marking.resize(places_);
    for (std::uint32_t p = 0; p < places_; ++p) {
      r_.deadlock_marking[p] = Cells::get(store_.at(s), p);
    }
  }

  const PtNet& net_;
  const FlatNet& flat_;
  const DeadlockOptions& options_;
  std::size_t places_;
  std::size_t bytes_;
  Memory memory_;
  MarkingStore store_;
  StateTable table_;
  const MarkingHash<Cells> hasher_;
  Enabling<Cells> enabling_;
  StubbornSets<Cells> stubborn_;
  std::vector<std::uint8_t> current_, next_;
  std::vector<std::uint32_t> parent_, parent_transition_;
  std::vector<std::uint32_t> stack_;  // states found and not yet expanded, the newest on top
  DeadlockReport r_;
};

template <typename Cells>
std::optional<DeadlockReport> search(const PtNet& net, const FlatNet& flat, const PlaceIndex& index,
                                     const DeadlockOptions& options) {
  return DeadlockSearch<Cells>(net, flat, index, options).run();
}

}  // namespace
}  // namespace reach

DeadlockReport find_deadlock(const PtNet& net, const DeadlockOptions& user_options) {
  DeadlockOptions options = user_options;
  // At least the initial marking is stored; state indexes are 32 bits.
  options.max_states = std::clamp<std::uint64_t>(options.max_states, 1, std::uint64_t{1} << 31);
  const reach::FlatNet flat(net);
  const reach::PlaceIndex index(net);
  std::optional<DeadlockReport> r = reach::search<reach::BitCells>(net, flat, index, options);
  if (!r) r = reach::search<reach::WordCells<std::uint8_t>>(net, flat, index, options);
  if (!r) r = reach::search<reach::WordCells<std::uint16_t>>(net, flat, index, options);
  if (!r) r = reach::search<reach::WordCells<std::uint32_t>>(net, flat, index, options);
  if (!r) {
    // Beyond 2^32 tokens in a place: what a 32-bit search cannot say.
    DeadlockReport out;
    out.complete = false;
    out.stubborn_sets = options.stubborn_sets;
    return out;
  }
  return std::move(*r);
}

}  // namespace mrs::deduction
