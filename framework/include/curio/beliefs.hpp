// SPDX-License-Identifier: MIT
// curio/beliefs.hpp: per-object attribute distributions (the visual graph G^v and the graph
// memory G^m; docs/semantics.md, Graph memory, f_v and f_o).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include <curio/eigen.hpp>

#include <curio/scene.hpp>
#include <curio/schema.hpp>

namespace curio {

/// K objects x |A| concepts, each a distribution over the concept's n_a states. Storage is
/// one K x n_a matrix per concept, so resizing happens once per image, never per round.
class BeliefTable {
 public:
  BeliefTable() = default;
  BeliefTable(const AttributeSchema& schema, int num_objects) { resize(schema, num_objects); }

  /// Shapes the table for K objects and sets every distribution uniform.
  void resize(const AttributeSchema& schema, int num_objects) {
    num_objects_ = num_objects;
    if (static_cast<int>(p_.size()) != schema.num_concepts()) p_.resize(schema.num_concepts());
    for (int a = 0; a < schema.num_concepts(); ++a)
      p_[a].resize(num_objects, schema.concepts[a].size());
    set_uniform();
  }
  void set_uniform() {
    for (auto& m : p_) m.setConstant(m.cols() > 0 ? 1.0 / static_cast<double>(m.cols()) : 0.0);
  }

  int num_objects() const { return num_objects_; }
  int num_concepts() const { return static_cast<int>(p_.size()); }
  int num_states(int concept_index) const { return static_cast<int>(p_[concept_index].cols()); }

  /// All distributions of one concept, one row per object.
  const Eigen::MatrixXd& concept_matrix(int a) const { return p_[a]; }
  Eigen::MatrixXd& concept_matrix(int a) { return p_[a]; }
  auto row(int k, int a) const { return p_[a].row(k); }
  auto row(int k, int a) { return p_[a].row(k); }

  /// Entropy (nats) of object k's distribution for concept a.
  double entropy(int k, int a) const {
    double h = 0.0;
    for (int l = 0; l < p_[a].cols(); ++l) {
      const double q = p_[a](k, l);
      if (q > 0.0) h -= q * std::log(q);
    }
    return h;
  }
  /// The most probable state and its probability (first index on ties).
  int argmax(int k, int a, double* max_value = nullptr) const {
    int best = 0;
    for (int l = 1; l < p_[a].cols(); ++l)
      if (p_[a](k, l) > p_[a](k, best)) best = l;
    if (max_value) *max_value = p_[a](k, best);
    return best;
  }

 private:
  int num_objects_ = 0;
  std::vector<Eigen::MatrixXd> p_;
};

/// The visual system's predictions for one image.
using VisualGraph = BeliefTable;

/// Which update last made a memory entry one-hot.
enum class BeliefSource : unsigned char { none = 0, bottom_up = 1, top_down = 2 };

/// tau_i = max(floor, exp(-i / n)) for image i (1-based) of an n-image episode.
inline double annealed_threshold(int image, int num_images, double floor = 0.9) {
  const double n = num_images > 0 ? static_cast<double>(num_images) : 1.0;
  return std::max(floor, std::exp(-static_cast<double>(image) / n));
}

/// The agent's graph memory G^m of one image.
class GraphMemory {
 public:
  GraphMemory() = default;
  GraphMemory(const AttributeSchema& schema, int num_objects) { reset(schema, num_objects); }

  /// Uniform beliefs, no entry known: the start of every image.
  void reset(const AttributeSchema& schema, int num_objects) {
    beliefs_.resize(schema, num_objects);
    known_.assign(static_cast<size_t>(num_objects) * schema.num_concepts(), -1);
    source_.assign(known_.size(), BeliefSource::none);
  }

  const BeliefTable& beliefs() const { return beliefs_; }
  int num_objects() const { return beliefs_.num_objects(); }
  int num_concepts() const { return beliefs_.num_concepts(); }

  /// The state entry (k, a) is one-hot at, or -1 while it is still a distribution.
  int known_state(int k, int a) const { return known_[index(k, a)]; }
  bool is_one_hot(int k, int a) const { return known_state(k, a) >= 0; }
  BeliefSource source(int k, int a) const { return source_[index(k, a)]; }
  double entropy(int k, int a) const { return is_one_hot(k, a) ? 0.0 : beliefs_.entropy(k, a); }

  /// Makes entry (k, a) one-hot at state l.
  void set_one_hot(int k, int a, int l, BeliefSource why) {
    auto r = beliefs_.row(k, a);
    r.setZero();
    r(l) = 1.0;
    known_[index(k, a)] = l;
    source_[index(k, a)] = why;
  }

  /// Bottom-up f_v: each entry whose visual maximum exceeds tau becomes one-hot at the
  /// visual argmax. Returns how many entries it set.
  int apply_visual(const VisualGraph& visual, double tau) {
    int set = 0;
    for (int k = 0; k < num_objects(); ++k)
      for (int a = 0; a < num_concepts(); ++a) {
        double best = 0.0;
        const int l = visual.argmax(k, a, &best);
        if (best > tau) {
          set_one_hot(k, a, l, BeliefSource::bottom_up);
          ++set;
        }
      }
    return set;
  }

  /// Top-down f_o for a valid answer: entry (k, a) becomes one-hot at state l.
  void apply_answer(int k, int a, int l) { set_one_hot(k, a, l, BeliefSource::top_down); }

  bool all_one_hot() const {
    return std::all_of(known_.begin(), known_.end(), [](int s) { return s >= 0; });
  }
  /// Every entry is one-hot from an Oracle answer (none only from the visual system).
  bool all_confirmed() const {
    return std::all_of(source_.begin(), source_.end(),
                       [](BeliefSource s) { return s == BeliefSource::top_down; });
  }

  /// Graph recall S(G^m, G^o): the share of entries one-hot on the true state. Objects are
  /// matched by index (the agent's boxes are the scene's boxes).
  double recall(const Scene& truth) const {
    const int total = num_objects() * num_concepts();
    if (total == 0) return 0.0;
    int hit = 0;
    for (int k = 0; k < num_objects(); ++k)
      for (int a = 0; a < num_concepts(); ++a)
        if (known_state(k, a) >= 0 && known_state(k, a) == truth.objects[k].states[a]) ++hit;
    return static_cast<double>(hit) / total;
  }

 private:
  size_t index(int k, int a) const { return static_cast<size_t>(k) * num_concepts() + a; }

  BeliefTable beliefs_;
  std::vector<int> known_;
  std::vector<BeliefSource> source_;
};

}  // namespace curio
