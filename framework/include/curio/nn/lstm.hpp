// SPDX-License-Identifier: MIT
// curio/nn/lstm.hpp: LSTM cell over a batch of rows, and back-propagation through time.
#pragma once

#include <string>
#include <vector>

#include <curio/nn/param.hpp>
#include <curio/rng.hpp>

namespace curio::nn {

/// Everything one LSTM step needs for its backward pass (K rows, hidden size H, input size I).
struct LstmStep {
  Matrix xh;      ///< K x (I + H): [x_t, h_{t-1}], the input of the single gate product
  Matrix c_prev;  ///< K x H
  Matrix gates;   ///< K x 4H, activated: [i | f | g | o] (sigmoid, sigmoid, tanh, sigmoid)
  Matrix c;       ///< K x H: c_t
  Matrix tanh_c;  ///< K x H
  Matrix h;       ///< K x H: h_t = o * tanh(c_t)
};

/// Scratch for one backward step (reused; no allocation after the first use).
struct LstmBackwardScratch {
  Matrix dc;      ///< K x H: total dL/dc_t
  Matrix dgates;  ///< K x 4H: dL/d(pre-activation gates)
  Matrix dxh;     ///< K x (I + H)
};

/// The state of a sequence and, when recording, every step's cache (for BPTT).
/// begin() starts a sequence from h_0 = c_0 = 0; storage is kept across sequences, so a
/// trace reused for many dialogs allocates only while it first grows.
struct LstmTrace {
  std::vector<LstmStep> steps;
  int length = 0;      ///< steps taken since begin()
  bool record = true;  ///< false: keep only the last two steps (inference, O(1) memory)
  Matrix h0, c0;       ///< initial state (zeros unless the caller sets them after begin())
  LstmBackwardScratch scratch;

  /// Starts a new sequence over `rows` rows of a cell with `hidden` units.
  void begin(int rows, int hidden, bool record_steps = true);
  /// Reserves storage for `max_steps` recorded steps, so that no step allocates.
  void reserve(int max_steps) {
    if (static_cast<int>(steps.size()) < max_steps) steps.resize(static_cast<size_t>(max_steps));
  }
  /// h_t of the latest step (h_0 before any step).
  const Matrix& h() const;
  /// c_t of the latest step (c_0 before any step).
  const Matrix& c() const;
  /// Cache of step t (0-based); only valid for recorded traces.
  const LstmStep& step(int t) const { return steps[static_cast<size_t>(t)]; }
};

/// Standard LSTM cell (no peepholes), weights shared by all K rows of the batch:
///   [i f g o] = [x, h_{t-1}] W^T + b;  i, f, o = sigmoid;  g = tanh
///   c_t = f * c_{t-1} + i * g;   h_t = o * tanh(c_t)
/// W is 4H x (I + H) (one product per step instead of two), b is 1 x 4H.
class LstmCell {
 public:
  LstmCell() = default;
  /// Parameters "<name>.weight" (4H x (I+H)) and "<name>.bias" (1 x 4H).
  LstmCell(const std::string& name, int input_size, int hidden_size);

  /// Uniform(-1/sqrt(H), 1/sqrt(H)) weights (the usual LSTM init), bias 0 except the forget
  /// gate's, which starts at `forget_bias` (1 by default, so that memory is kept early on).
  void init(Rng& rng, double forget_bias = 1.0);

  int input_size() const { return input_size_; }
  int hidden_size() const { return hidden_size_; }

  /// One step for K rows: x is K x I, h_prev/c_prev K x H. Fills `step` (step.h, step.c are
  /// the new state). `h_prev`/`c_prev` must not alias step's own buffers.
  void forward(const ConstRef& x, const ConstRef& h_prev, const ConstRef& c_prev,
               LstmStep& step) const;

  /// Backward through one step. dh = dL/dh_t (from the outputs at t AND from step t+1),
  /// dc = dL/dc_t from step t+1 (zero at the last step). Accumulates parameter gradients;
  /// writes dL/dx_t into *dx, dL/dh_{t-1} into *dh_prev and dL/dc_{t-1} into *dc_prev unless
  /// null. The outputs may alias dh/dc only if the caller copies them first; use distinct
  /// buffers (backward_through_time() ping-pongs two pairs).
  void backward(const LstmStep& step, const ConstRef& dh, const ConstRef& dc, Matrix* dx,
                Matrix* dh_prev, Matrix* dc_prev, LstmBackwardScratch& scratch);

  /// Appends one step to `trace` with input x (K x I) and returns h_t.
  const Matrix& step(const ConstRef& x, LstmTrace& trace) const;

  /// Back-propagation through the whole recorded sequence (uses buffers of this cell: not
  /// for concurrent calls on one instance). dh[t] = dL/dh_t coming from the
  /// outputs at step t (K x H each, trace.length of them). Accumulates parameter gradients;
  /// writes dL/dx_t into (*dx)[t] and dL/dh_0, dL/dc_0 into *dh0, *dc0 unless null.
  void backward_through_time(LstmTrace& trace, const std::vector<Matrix>& dh,
                             std::vector<Matrix>* dx, Matrix* dh0 = nullptr, Matrix* dc0 = nullptr);

  void collect(ParameterSet& set) {
    set.add(weight_);
    set.add(bias_);
  }
  Parameter& weight() { return weight_; }
  Parameter& bias() { return bias_; }

 private:
  int input_size_ = 0;
  int hidden_size_ = 0;
  Parameter weight_;
  Parameter bias_;
  // BPTT carries (dh, dc) backwards in two ping-pong pairs; kept to avoid per-call allocation.
  Matrix carry_dh_[2], carry_dc_[2];
};

}  // namespace curio::nn
