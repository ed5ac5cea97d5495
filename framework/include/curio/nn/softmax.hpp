// SPDX-License-Identifier: MIT
// curio/nn/softmax.hpp: softmax, log-softmax, categorical entropy, cross-entropy, gradients.
#pragma once

#include <vector>

#include <curio/nn/param.hpp>

namespace curio::nn {

// Row-wise versions: each ROW of an N x n matrix is one distribution over n outcomes.
// Vector versions: one distribution, a column vector. All outputs are resized only when their
// shape differs, so reused buffers never allocate. Max-subtraction keeps them finite for any
// finite logits.

/// p = softmax(z) per row.
void softmax_rows(const ConstRef& z, Matrix& p);
/// lp = log softmax(z) per row (computed directly, accurate where p underflows).
void log_softmax_rows(const ConstRef& z, Matrix& lp);
/// dz = dL/dz from dp = dL/dp, p = softmax(z): dz = p * (dp - <dp, p>) per row.
void softmax_backward_rows(const ConstRef& p, const ConstRef& dp, Matrix& dz);
/// dz from dlp = dL/d(log p): dz = dlp - p * sum(dlp) per row.
void log_softmax_backward_rows(const ConstRef& p, const ConstRef& dlp, Matrix& dz);
/// h[r] = -sum_j p_rj log p_rj (nats; 0 log 0 = 0).
void entropy_rows(const ConstRef& p, Vector& h);
/// dz = dL/dz for H(softmax(z)) given dh[r] = dL/dH_r: dz_rj = -dh_r p_rj (log p_rj + H_r).
void entropy_backward_rows(const ConstRef& p, const ConstVectorRef& dh, Matrix& dz);

/// Mean cross-entropy -log p[r, labels[r]] over the rows whose label is >= 0 (-1 = no label;
/// such rows contribute nothing). Fills p = softmax(z) and, unless null, dz = dL/dz
/// ((p - onehot) / count on labelled rows, 0 elsewhere). Returns 0 (and dz = 0) when no row
/// is labelled. Labels must be < n.
double cross_entropy_rows(const ConstRef& z, const std::vector<int>& labels, Matrix& p, Matrix* dz);

/// Single-distribution versions (z, p: n x 1).
void softmax(const ConstVectorRef& z, Vector& p);
void log_softmax(const ConstVectorRef& z, Vector& lp);
void softmax_backward(const ConstVectorRef& p, const ConstVectorRef& dp, Vector& dz);
void log_softmax_backward(const ConstVectorRef& p, const ConstVectorRef& dlp, Vector& dz);
/// Entropy in nats of a (normalised) categorical distribution.
double entropy(const ConstVectorRef& p);
/// dL/dz of L = H(softmax(z)) (scale by dL/dH yourself).
void entropy_backward(const ConstVectorRef& p, Vector& dz);

}  // namespace curio::nn
