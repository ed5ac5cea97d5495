// SPDX-License-Identifier: MIT
// The round state as NumPy arrays, shared by the python policy plug-in and the curio
// module's Env, so that a Python policy sees the same observation in curio-run as an RL
// library sees through curio.Env. The arrays are allocated once per image shape and
// refilled in place every round (read-only to Python: a policy that keeps one copies it).
// Every call needs the GIL.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <unordered_set>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <curio/policy.hpp>

namespace curio::python {

namespace py = pybind11;

/// The arrays of one image. beliefs[k, a, l] is p_k^a(l), zero for l >= num_states[a];
/// source[k, a] says which update made the entry one-hot (0 none, 1 bottom-up f_v,
/// 2 answered, top-down f_o: curio::BeliefSource); known[k, a] the one-hot state or -1;
/// entropy[k, a] GraphMemory::entropy (nats, 0 when one-hot); visual[k, a, l] G^v, the
/// visual system's beliefs before the dialog; boxes[k] = (x1, y1, x2, y2) in pixels;
/// refused[r] = (target, concept, reference) of each choice the Oracle refused on this
/// image so far, in order.
class RoundArrays {
 public:
  py::array_t<double> beliefs, entropy, visual, boxes;
  py::array_t<int8_t> source;
  py::array_t<int32_t> known, num_states, refused;

  /// A new image: G^v is copied at its first round, the refusals start empty.
  void begin_image() {
    visual_stale_ = true;
    refused_choices_.clear();
    refused_texts_.clear();
    refused_stale_ = true;
  }

  /// Remembers a refused question (what RefusedQuestions does, by choice and by text).
  void observe(const RoundOutcome& outcome) {
    if (outcome.question == nullptr || outcome.answer == nullptr || outcome.answer->valid()) return;
    const QuestionChoice& c = outcome.question->choice;
    refused_choices_.push_back({c.target, c.concept_index, c.reference});
    refused_texts_.insert(outcome.question->text);
    refused_stale_ = true;
  }

  /// Whether `choice`, worded from this round's memory, was refused before on this image
  /// (curio::RefusedQuestions::refused).
  bool refused_question(const RoundState& s, const QuestionChoice& choice) const {
    if (refused_texts_.empty() || s.composer == nullptr) return false;
    return refused_texts_.count(s.composer->compose(choice).text) > 0;
  }

  void fill(const RoundState& s) {
    const GraphMemory& m = *s.memory;
    const BeliefTable& b = m.beliefs();
    const int objects = m.num_objects(), concepts = m.num_concepts();
    int states = 0;
    for (int a = 0; a < concepts; ++a) states = std::max(states, b.num_states(a));
    if (objects != objects_ || concepts != concepts_ || states != states_) {
      allocate(objects, concepts, states);
      for (int a = 0; a < concepts; ++a) ptr(num_states)[a] = b.num_states(a);
      visual_stale_ = true;
    }
    double* p = ptr(beliefs);
    double* h = ptr(entropy);
    int8_t* src = ptr(source);
    int32_t* kn = ptr(known);
    for (int a = 0; a < concepts; ++a) {
      const Eigen::MatrixXd& mat = b.concept_matrix(a);
      const int n = b.num_states(a);
      for (int k = 0; k < objects; ++k) {
        double* row = p + (static_cast<size_t>(k) * concepts + a) * states;
        for (int l = 0; l < n; ++l) row[l] = mat(k, l);
        const size_t e = static_cast<size_t>(k) * concepts + a;
        h[e] = m.entropy(k, a);
        src[e] = static_cast<int8_t>(m.source(k, a));
        kn[e] = m.known_state(k, a);
      }
    }
    double* bx = ptr(boxes);
    for (int k = 0; k < objects && s.boxes != nullptr && k < static_cast<int>(s.boxes->size());
         ++k) {
      const Box& box = (*s.boxes)[static_cast<size_t>(k)];
      bx[4 * k] = box.x1, bx[4 * k + 1] = box.y1, bx[4 * k + 2] = box.x2, bx[4 * k + 3] = box.y2;
    }
    if (visual_stale_ && s.visual != nullptr && s.visual->num_objects() == objects &&
        s.visual->num_concepts() == concepts) {
      double* v = ptr(visual);
      for (int a = 0; a < concepts; ++a)
        for (int k = 0; k < objects; ++k)
          for (int l = 0; l < s.visual->num_states(a); ++l)
            v[(static_cast<size_t>(k) * concepts + a) * states + l] =
                s.visual->concept_matrix(a)(k, l);
      visual_stale_ = false;
    }
    if (refused_stale_) {
      refused = read_only(py::array_t<int32_t>(
          {static_cast<py::ssize_t>(refused_choices_.size()), py::ssize_t{3}}));
      int32_t* r = ptr(refused);
      for (size_t i = 0; i < refused_choices_.size(); ++i)
        for (int j = 0; j < 3; ++j) r[3 * i + j] = refused_choices_[i][j];
      refused_stale_ = false;
    }
  }

 private:
  template <class T>
  static T* ptr(py::array_t<T>& a) {
    // data() skips the writeable check: the arrays are read-only to Python only.
    return const_cast<T*>(a.data());
  }
  // A read-only view of a read-only array: NumPy lets an array that owns its memory be
  // made writeable again (`a.flags.writeable = True`), never a view of a read-only base.
  template <class A>
  static A read_only(A a) {
    a.attr("flags").attr("writeable") = false;
    return a.attr("view")().template cast<A>();
  }
  void allocate(int objects, int concepts, int states) {
    objects_ = objects, concepts_ = concepts, states_ = states;
    const py::ssize_t k = objects, c = concepts, n = states;
    beliefs = py::array_t<double>({k, c, n});
    visual = py::array_t<double>({k, c, n});
    std::fill_n(ptr(beliefs), k * c * n, 0.0);
    std::fill_n(ptr(visual), k * c * n, 0.0);
    entropy = py::array_t<double>({k, c});
    source = py::array_t<int8_t>({k, c});
    known = py::array_t<int32_t>({k, c});
    boxes = py::array_t<double>({k, py::ssize_t{4}});
    std::fill_n(ptr(boxes), k * 4, 0.0);
    num_states = py::array_t<int32_t>(c);
    for (auto* a : {&beliefs, &visual, &entropy, &boxes}) *a = read_only(*a);
    source = read_only(source);
    known = read_only(known);
    num_states = read_only(num_states);
  }

  int objects_ = -1, concepts_ = -1, states_ = -1;
  bool visual_stale_ = true, refused_stale_ = true;
  std::vector<std::array<int32_t, 3>> refused_choices_;
  std::unordered_set<std::string> refused_texts_;
};

}  // namespace curio::python
