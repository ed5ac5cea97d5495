// SPDX-License-Identifier: MIT
// belief_greedy: a stronger heuristic than the paper's baselines. It asks about the most
// uncertain entry whose question - composed from the agent's own beliefs - the agent itself
// expects to be unambiguous.
//
//   candidates: entries (k, a) not yet one-hot, by decreasing H(p_k^a), ties by (k, a);
//   for each: the zero-hop question, else one-hop with references j != k ordered by
//   (U_j ascending, box distance to k ascending); take the first question whose program,
//   run on the agent's BELIEF graph, resolves to exactly the target k, and which has not
//   already been answered ambiguous or invalid on this image (the agent remembers its
//   dialog: a refused question would be refused again).
//   If none: the most uncertain entry, zero-hop.
//
// The belief graph holds the one-hot entries of the memory and the boxes. How it reads an
// unknown attribute of another object decides a great deal (docs/semantics.md, Policies):
//   reading = optimistic: filter_c[v] keeps an object only if its c is known to be v
//             ("it does not match unless known to");
//   reading = cautious:   it also keeps objects whose c is unknown ("it might match").
// Optimistic is the default: cautious judges most questions ambiguous and stalls early.
// Deterministic: it never draws from the Rng.
#include <algorithm>
#include <bitset>
#include <string>

#include <curio/param_table.hpp>
#include <curio/plugin.hpp>
#include <curio/policy_util.hpp>

namespace {

using Set = std::bitset<64>;

class BeliefGreedyPolicy final : public curio::Policy {
 public:
  BeliefGreedyPolicy() {
    params_.choice("reading", &reading_,
                   "how another object's unknown attribute is read: optimistic | cautious",
                   {{"optimistic", Reading::optimistic}, {"cautious", Reading::cautious}});
  }
  std::vector<curio::ParamSpec> param_specs() const override { return params_.specs(); }
  void configure(const curio::PluginConfig& config) override { params_.configure(config); }

  void begin_image(int, int) override { refused_.clear(); }
  void observe(const curio::RoundOutcome& outcome) override { refused_.observe(outcome); }

  curio::QuestionChoice choose(const curio::RoundState& s, curio::Rng&) override {
    const curio::GraphMemory& m = *s.memory;
    const int objects = m.num_objects(), concepts = m.num_concepts();
    if (objects > 64) throw curio::Error("belief_greedy handles at most 64 objects");
    entries_.clear();
    for (int k = 0; k < objects; ++k)
      for (int a = 0; a < concepts; ++a)
        if (!m.is_one_hot(k, a)) entries_.push_back({m.entropy(k, a), k, a});
    std::stable_sort(entries_.begin(), entries_.end(),
                     [](const Entry& x, const Entry& y) { return x.h > y.h; });
    if (entries_.empty()) return {0, 0, -1};
    for (const Entry& e : entries_) {
      if (resolves_to(s, {e.k, e.a, -1}, e.k)) return {e.k, e.a, -1};
      order_references(s, e.k);
      for (int j : refs_)
        if (resolves_to(s, {e.k, e.a, j}, e.k)) return {e.k, e.a, j};
    }
    return {entries_[0].k, entries_[0].a, -1};
  }

 private:
  struct Entry {
    double h;
    int k, a;
  };

  void order_references(const curio::RoundState& s, int k) {
    const curio::GraphMemory& m = *s.memory;
    const auto& boxes = *s.boxes;
    refs_.clear();
    for (int j = 0; j < m.num_objects(); ++j)
      if (j != k) refs_.push_back(j);
    std::stable_sort(refs_.begin(), refs_.end(), [&](int x, int y) {
      const double ux = curio::object_uncertainty(m, x), uy = curio::object_uncertainty(m, y);
      if (ux != uy) return ux < uy;
      return curio::center_distance(boxes[x], boxes[k]) <
             curio::center_distance(boxes[y], boxes[k]);
    });
  }

  bool matches(const curio::GraphMemory& m, int object, int concept_index, int state) const {
    const int known = m.known_state(object, concept_index);
    return known == state || (reading_ == Reading::cautious && known < 0);
  }

  // Objects of `in` that fit what the agent knows of `described` (all its one-hot concepts
  // but `skip`): the belief-graph reading of the composer's filter chain.
  Set filter_like(const curio::GraphMemory& m, Set in, int described, int skip) const {
    for (int c = 0; c < m.num_concepts(); ++c) {
      const int state = c == skip ? -1 : m.known_state(described, c);
      if (state < 0) continue;
      for (int j = 0; j < m.num_objects(); ++j)
        if (in.test(j) && !matches(m, j, c, state)) in.reset(j);
    }
    return in;
  }

  // Members of `in` achieving the largest `score` (ties keep all).
  template <class Score>
  static Set extreme(Set in, int n, Score score) {
    double best = -1e300;
    for (int j = 0; j < n; ++j)
      if (in.test(j)) best = std::max(best, score(j));
    Set out;
    for (int j = 0; j < n; ++j)
      if (in.test(j) && score(j) == best) out.set(j);
    return out;
  }

  // Evaluates the composed question on the belief graph, following the composer's program
  // shape (curio/core/composer.hpp) from the words it derived (P, R, L): true when every
  // unique() sees one object and the last one is the target.
  bool resolves_to(const curio::RoundState& s, const curio::QuestionChoice& choice, int k) {
    const curio::Question& q = s.composer->compose(choice);
    if (refused_.refused(q)) return false;
    const curio::GraphMemory& m = *s.memory;
    const auto& boxes = *s.boxes;
    const int n = m.num_objects();
    Set all;
    for (int j = 0; j < n; ++j) all.set(j);
    Set candidates;
    if (choice.reference < 0) {
      candidates = all;
      if (q.position != curio::Position::none)
        candidates =
            extreme(all, n, [&](int j) { return curio::position_score(boxes[j], q.position); });
    } else {
      const int ref = choice.reference;
      const Set refs = filter_like(m, all, ref, -1);
      if (refs.count() != 1 || !refs.test(ref)) return false;
      for (int j = 0; j < n; ++j)
        if (j != ref && curio::box_relation_holds(boxes[ref], boxes[j], q.relation))
          candidates.set(j);
      if (q.closest)
        candidates = extreme(candidates, n,
                             [&](int j) { return -curio::center_distance(boxes[j], boxes[ref]); });
    }
    candidates = filter_like(m, candidates, k, choice.concept_index);
    return candidates.count() == 1 && candidates.test(k);
  }

  enum class Reading { optimistic, cautious };
  Reading reading_ = Reading::optimistic;
  curio::ParamTable params_;  // after the members it sets
  curio::RefusedQuestions refused_;
  std::vector<Entry> entries_;
  std::vector<int> refs_;
};

}  // namespace

CURIO_REGISTER_POLICY(BeliefGreedyPolicy, "belief_greedy", "1.0.0",
                      "most uncertain entry whose question the agent expects to be unambiguous")
