// SPDX-License-Identifier: MIT
// LSTM cell over K rows: cached forward, written-out backward, back-propagation through time.
#include <curio/nn/lstm.hpp>

#include <cmath>

#include <curio/errors.hpp>
#include <curio/nn/activations.hpp>

namespace curio::nn {

void LstmTrace::begin(int rows, int hidden, bool record_steps) {
  record = record_steps;
  length = 0;
  h0.setZero(rows, hidden);
  c0.setZero(rows, hidden);
}

const Matrix& LstmTrace::h() const {
  if (length == 0) return h0;
  return steps[static_cast<size_t>(record ? length - 1 : (length - 1) % 2)].h;
}

const Matrix& LstmTrace::c() const {
  if (length == 0) return c0;
  return steps[static_cast<size_t>(record ? length - 1 : (length - 1) % 2)].c;
}

LstmCell::LstmCell(const std::string& name, int input_size, int hidden_size)
    : input_size_(input_size),
      hidden_size_(hidden_size),
      weight_(name + ".weight", 4 * hidden_size, input_size + hidden_size),
      bias_(name + ".bias", 1, 4 * hidden_size) {}

void LstmCell::init(Rng& rng, double forget_bias) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(hidden_size_));
  Matrix& w = weight_.value;
  for (Eigen::Index j = 0; j < w.cols(); ++j)
    for (Eigen::Index i = 0; i < w.rows(); ++i) w(i, j) = rng.uniform(-bound, bound);
  bias_.value.setZero();
  bias_.value.middleCols(hidden_size_, hidden_size_).setConstant(forget_bias);
}

void LstmCell::forward(const ConstRef& x, const ConstRef& h_prev, const ConstRef& c_prev,
                       LstmStep& s) const {
  const Eigen::Index k = x.rows();
  const int h = hidden_size_;
  s.xh.resize(k, input_size_ + h);
  s.xh.leftCols(input_size_) = x;
  s.xh.rightCols(h) = h_prev;
  s.c_prev = c_prev;
  s.gates.resize(k, 4 * h);
  s.gates.noalias() = s.xh * weight_.value.transpose();
  s.gates.rowwise() += bias_.value.row(0);
  // Activate in place: i, f (sigmoid), g (tanh), o (sigmoid).
  // (Scalar exp-based forms: Eigen's double tanh is scalar std::tanh, twice as slow.)
  auto sig = [](double v) { return sigmoid(v); };
  auto tanh = [](double v) { return fast_tanh(v); };
  s.gates.leftCols(2 * h) = s.gates.leftCols(2 * h).unaryExpr(sig);
  s.gates.middleCols(2 * h, h) = s.gates.middleCols(2 * h, h).unaryExpr(tanh);
  s.gates.rightCols(h) = s.gates.rightCols(h).unaryExpr(sig);
  s.c.resize(k, h);
  s.c.array() = s.gates.middleCols(h, h).array() * s.c_prev.array() +
                s.gates.leftCols(h).array() * s.gates.middleCols(2 * h, h).array();
  s.tanh_c.resize(k, h);
  s.tanh_c = s.c.unaryExpr(tanh);
  s.h.resize(k, h);
  s.h.array() = s.gates.rightCols(h).array() * s.tanh_c.array();
}

void LstmCell::backward(const LstmStep& s, const ConstRef& dh, const ConstRef& dc, Matrix* dx,
                        Matrix* dh_prev, Matrix* dc_prev, LstmBackwardScratch& sc) {
  const Eigen::Index k = s.h.rows();
  const int h = hidden_size_;
  const auto i_g = s.gates.leftCols(h).array();
  const auto f_g = s.gates.middleCols(h, h).array();
  const auto g_g = s.gates.middleCols(2 * h, h).array();
  const auto o_g = s.gates.rightCols(h).array();
  // Total dL/dc_t: from step t+1 and through h_t = o * tanh(c_t).
  sc.dc.resize(k, h);
  sc.dc.array() = dc.array() + dh.array() * o_g * (1.0 - s.tanh_c.array().square());
  sc.dgates.resize(k, 4 * h);
  sc.dgates.leftCols(h).array() = sc.dc.array() * g_g * i_g * (1.0 - i_g);
  sc.dgates.middleCols(h, h).array() = sc.dc.array() * s.c_prev.array() * f_g * (1.0 - f_g);
  sc.dgates.middleCols(2 * h, h).array() = sc.dc.array() * i_g * (1.0 - g_g.square());
  sc.dgates.rightCols(h).array() = dh.array() * s.tanh_c.array() * o_g * (1.0 - o_g);
  weight_.grad.noalias() += sc.dgates.transpose() * s.xh;
  bias_.grad.row(0) += sc.dgates.colwise().sum();
  if (dx != nullptr || dh_prev != nullptr) {
    sc.dxh.resize(k, input_size_ + h);
    sc.dxh.noalias() = sc.dgates * weight_.value;
    if (dx != nullptr) *dx = sc.dxh.leftCols(input_size_);
    if (dh_prev != nullptr) *dh_prev = sc.dxh.rightCols(h);
  }
  if (dc_prev != nullptr) {
    dc_prev->resize(k, h);
    dc_prev->array() = sc.dc.array() * f_g;
  }
}

const Matrix& LstmCell::step(const ConstRef& x, LstmTrace& trace) const {
  const size_t slot = static_cast<size_t>(trace.record ? trace.length : trace.length % 2);
  if (trace.steps.size() <= slot) trace.steps.resize(slot + 1);
  const Matrix& h_prev = trace.h();
  const Matrix& c_prev = trace.c();
  LstmStep& s = trace.steps[slot];
  forward(x, h_prev, c_prev, s);
  ++trace.length;
  return s.h;
}

void LstmCell::backward_through_time(LstmTrace& trace, const std::vector<Matrix>& dh,
                                     std::vector<Matrix>* dx, Matrix* dh0, Matrix* dc0) {
  if (!trace.record) throw Error("nn::LstmCell: backward_through_time needs a recorded trace");
  const int t_len = trace.length;
  if (static_cast<int>(dh.size()) < t_len)
    throw Error("nn::LstmCell: backward_through_time got " + std::to_string(dh.size()) +
                " output gradients for " + std::to_string(t_len) + " steps");
  if (dx != nullptr && static_cast<int>(dx->size()) < t_len) dx->resize(static_cast<size_t>(t_len));
  if (t_len == 0) {
    if (dh0 != nullptr) dh0->setZero(trace.h0.rows(), trace.h0.cols());
    if (dc0 != nullptr) dc0->setZero(trace.c0.rows(), trace.c0.cols());
    return;
  }
  const Eigen::Index k = trace.h0.rows();
  // carry_[cur] = gradient flowing into step t from step t+1; the step writes carry_[1-cur].
  int cur = 0;
  carry_dh_[cur].setZero(k, hidden_size_);
  carry_dc_[cur].setZero(k, hidden_size_);
  for (int t = t_len - 1; t >= 0; --t) {
    Matrix& dh_total = carry_dh_[cur];
    dh_total += dh[static_cast<size_t>(t)];
    Matrix* out_dx = dx != nullptr ? &(*dx)[static_cast<size_t>(t)] : nullptr;
    backward(trace.steps[static_cast<size_t>(t)], dh_total, carry_dc_[cur], out_dx,
             &carry_dh_[1 - cur], &carry_dc_[1 - cur], trace.scratch);
    cur = 1 - cur;
  }
  if (dh0 != nullptr) *dh0 = carry_dh_[cur];
  if (dc0 != nullptr) *dc0 = carry_dc_[cur];
}

}  // namespace curio::nn
