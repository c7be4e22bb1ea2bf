#include "fused_encoder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "dnnl_gemm.h"
#include "dropout_mask.h"
#include "kernel_support.h"

namespace auvlab::dhea {
namespace {
using namespace kernels;  // data, Gradients, and the torch names below

/// The intermediates the backward pass reads: pushed by the forward stages in order, popped by the
/// backward stages in reverse. A pass that records no node keeps nothing.
class Tape {
 public:
  explicit Tape(bool recording) : recording_(recording) {}
  explicit Tape(std::vector<Tensor> items) : items_(std::move(items)), recording_(false) {}
  Tensor push(Tensor t) {
    if (recording_) items_.push_back(t);
    return t;
  }
  Tensor pop() {
    Tensor t = std::move(items_.back());
    items_.pop_back();
    return t;
  }
  std::vector<Tensor>& items() { return items_; }

 private:
  std::vector<Tensor> items_;
  bool recording_;
};

// ---- normalizations ----

/// LayerNorm (groups = 1) or GroupNorm over each row of u [rows, C]: every one of a row's `groups` equal
/// parts normalized by its mean and variance, then gamma and beta per column. Records the normalized
/// values and 1/std.
Tensor normalizeRows(const Tensor& u, int64_t groups, const Tensor& gamma, const Tensor& beta, double eps,
                     Tape& tape) {
  const int64_t rows = u.size(0), C = u.size(1), w = C / groups;
  Tensor xhat = torch::empty({rows, C}), rstd = torch::empty({rows * groups}), y = torch::empty({rows, C});
  // Distinct buffers (__restrict) and 1/std in a local: otherwise GCC must assume that a store to X or
  // Y may change R[k] or the input, and the last loop stays scalar.
  const float* __restrict U = data(u), * __restrict G = data(gamma), * __restrict Bt = data(beta);
  float* __restrict X = data(xhat), * __restrict R = data(rstd), * __restrict Y = data(y);
  for (int64_t k = 0; k < rows * groups; ++k) {
    const float* __restrict uk = U + k * w;
    float mean = 0.0f, var = 0.0f;
    for (int64_t j = 0; j < w; ++j) mean += uk[j];
    mean /= static_cast<float>(w);
    for (int64_t j = 0; j < w; ++j) var += (uk[j] - mean) * (uk[j] - mean);
    const float r = 1.0f / std::sqrt(var / static_cast<float>(w) + static_cast<float>(eps));
    R[k] = r;
    const int64_t c0 = (k % groups) * w;
    for (int64_t j = 0; j < w; ++j) {
      const float x = (uk[j] - mean) * r;
      X[k * w + j] = x;
      Y[k * w + j] = x * G[c0 + j] + Bt[c0 + j];
    }
  }
  tape.push(xhat);
  tape.push(rstd);
  return y;
}

/// The backward of normalizeRows: du = (dxhat - mean(dxhat) - xhat mean(dxhat xhat)) / std per part.
Tensor normalizeRowsBackward(const Tensor& dy, int64_t groups, const Tensor& gamma, const Tensor& beta,
                             Tape& tape, Gradients& g) {
  const Tensor rstd = tape.pop(), xhat = tape.pop();
  const int64_t rows = dy.size(0), C = dy.size(1), w = C / groups;
  Tensor du = torch::empty({rows, C});
  const float* __restrict DY = data(dy), * __restrict X = data(xhat), * __restrict R = data(rstd), * __restrict G = data(gamma);
  float* __restrict DU = data(du), * __restrict dG = g.of(gamma), * __restrict dB = g.of(beta);
  for (int64_t k = 0; k < rows * groups; ++k) {
    const int64_t c0 = (k % groups) * w, at = k * w;
    float mean_d = 0.0f, mean_dx = 0.0f;
    for (int64_t j = 0; j < w; ++j) {
      const float d = DY[at + j] * G[c0 + j];
      mean_d += d;
      mean_dx += d * X[at + j];
      dG[c0 + j] += DY[at + j] * X[at + j];
      dB[c0 + j] += DY[at + j];
    }
    mean_d /= static_cast<float>(w);
    mean_dx /= static_cast<float>(w);
    const float r = R[k];
    for (int64_t j = 0; j < w; ++j) DU[at + j] = r * (DY[at + j] * G[c0 + j] - mean_d - X[at + j] * mean_dx);
  }
  return du;
}

/// BatchNorm1d over the rows of x [rows, C]: in training on the batch's mean and (biased) variance,
/// updating the running statistics as LibTorch does (momentum, unbiased variance, the batch count);
/// else on the running statistics. Records the normalized values and 1/std per column.
Tensor batchNorm(const Tensor& x, const BatchNorm& bn, bool training, Tape& tape) {
  const int64_t rows = x.size(0), C = x.size(1);
  const double eps = bn.eps;
  std::vector<float> mean(static_cast<std::size_t>(C)), var(static_cast<std::size_t>(C));
  const float* Xin = data(x);
  float *rm = data(bn.running_mean), *rv = data(bn.running_var);
  if (training) {
    for (int64_t i = 0; i < rows; ++i)
      for (int64_t c = 0; c < C; ++c) mean[c] += Xin[i * C + c];
    for (int64_t c = 0; c < C; ++c) mean[c] /= static_cast<float>(rows);
    for (int64_t i = 0; i < rows; ++i)
      for (int64_t c = 0; c < C; ++c) var[c] += (Xin[i * C + c] - mean[c]) * (Xin[i * C + c] - mean[c]);
    const auto m = static_cast<float>(bn.momentum);
    for (int64_t c = 0; c < C; ++c) {
      var[c] /= static_cast<float>(rows);
      rm[c] = (1.0f - m) * rm[c] + m * mean[c];
      rv[c] = (1.0f - m) * rv[c] + m * var[c] * static_cast<float>(rows) / static_cast<float>(rows - 1);
    }
    bn.batches_tracked.add_(1);
  } else {
    std::copy(rm, rm + C, mean.begin());
    std::copy(rv, rv + C, var.begin());
  }
  Tensor xhat = torch::empty({rows, C}), rstd = torch::empty({C}), y = torch::empty({rows, C});
  float *X = data(xhat), *R = data(rstd), *Y = data(y);
  const float *G = data(bn.weight), *Bt = data(bn.bias);
  for (int64_t c = 0; c < C; ++c) R[c] = 1.0f / std::sqrt(var[c] + static_cast<float>(eps));
  for (int64_t i = 0; i < rows; ++i)
    for (int64_t c = 0; c < C; ++c) {
      X[i * C + c] = (Xin[i * C + c] - mean[c]) * R[c];
      Y[i * C + c] = X[i * C + c] * G[c] + Bt[c];
    }
  tape.push(xhat);
  tape.push(rstd);
  return y;
}

/// The backward of batchNorm; with the batch's statistics their own dependence on x is included.
Tensor batchNormBackward(const Tensor& dy, const BatchNorm& bn, bool training, Tape& tape, Gradients& g) {
  const Tensor rstd = tape.pop(), xhat = tape.pop();
  const int64_t rows = dy.size(0), C = dy.size(1);
  const float *DY = data(dy), *X = data(xhat), *R = data(rstd), *G = data(bn.weight);
  float *dG = g.of(bn.weight), *dB = g.of(bn.bias);
  std::vector<float> mean_d(static_cast<std::size_t>(C)), mean_dx(static_cast<std::size_t>(C));
  for (int64_t i = 0; i < rows; ++i)
    for (int64_t c = 0; c < C; ++c) {
      const float d = DY[i * C + c] * G[c];
      mean_d[c] += d / static_cast<float>(rows);
      mean_dx[c] += d * X[i * C + c] / static_cast<float>(rows);
      dG[c] += DY[i * C + c] * X[i * C + c];
      dB[c] += DY[i * C + c];
    }
  Tensor dx = torch::empty({rows, C});
  float* DX = data(dx);
  for (int64_t i = 0; i < rows; ++i)
    for (int64_t c = 0; c < C; ++c) {
      const float d = DY[i * C + c] * G[c];
      DX[i * C + c] = R[c] * (training ? d - mean_d[c] - X[i * C + c] * mean_dx[c] : d);
    }
  return dx;
}

// ---- the four encoders (Eq. 12-15) ----

/// Space (GELU, Eq. 12) and barrier (ReLU, Eq. 14): h = LayerNorm(h + act(W h + b)) after the input layer.
Tensor residualForward(const ResidualStack& e, const float* x, int64_t ldx, int64_t rows, Tape& tape) {
  Tensor h = dense(x, ldx, rows, e.input);
  for (std::size_t l = 0; l < e.layers.size(); ++l) {
    auto& norm = e.norms[l];
    tape.push(h);
    const Tensor pre = tape.push(dense(h, e.layers[l]));
    Tensor u = e.gelu ? at::gelu(pre) : at::relu(pre);
    u += h;
    h = normalizeRows(u, 1, norm.weight, norm.bias, norm.eps, tape);
  }
  return h;
}

void residualBackward(const ResidualStack& e, Tensor dh, const float* x, int64_t ldx, Tape& tape,
                      Gradients& g) {
  for (std::size_t l = e.layers.size(); l-- > 0;) {
    auto& norm = e.norms[l];
    Tensor du = normalizeRowsBackward(dh, 1, norm.weight, norm.bias, tape, g);
    const Tensor pre = tape.pop(), h_in = tape.pop();
    const Tensor dpre = e.gelu ? at::gelu_backward(du, pre) : at::threshold_backward(du, pre, 0);
    // h_in reaches the output through the residual and through the layer: du + dpre W.
    denseBackward(dpre, h_in, e.layers[l], g, data(du), true);
    dh = du;
  }
  denseBackward(data(dh), dh.size(0), x, ldx, e.input, g, nullptr);
}

/// Layer l of a stack whose first layer reads the observation's columns (x, row stride ldx) and the
/// others the previous layer's output h, recorded; returns W h + b, recorded.
Tensor stackedDense(std::size_t l, const float* x, int64_t ldx, int64_t rows, const Tensor& h,
                    const Dense& linear, Tape& tape) {
  if (l == 0) return tape.push(dense(x, ldx, rows, linear));
  tape.push(h);
  return tape.push(dense(h, linear));
}

/// The backward of stackedDense from its output's gradient: the gradient of layer l's input (none for
/// the observation).
Tensor stackedDenseBackward(std::size_t l, const Tensor& dpre, const float* x, int64_t ldx,
                            const Dense& linear, Tape& tape, Gradients& g) {
  if (l == 0) {
    denseBackward(data(dpre), dpre.size(0), x, ldx, linear, g, nullptr);
    return {};
  }
  const Tensor h_in = tape.pop();
  Tensor dh = torch::empty(h_in.sizes());
  denseBackward(dpre, h_in, linear, g, data(dh));
  return dh;
}

/// Motion (Eq. 13): h = GroupNorm(Swish(W h + b)) per layer.
Tensor motionForward(const NormStack<RowNorm>& e, const float* x, int64_t ldx, int64_t rows, Tape& tape) {
  Tensor h;
  for (std::size_t l = 0; l < e.linears.size(); ++l) {
    auto& norm = e.norms[l];
    const Tensor pre = stackedDense(l, x, ldx, rows, h, e.linears[l], tape);
    h = normalizeRows(at::silu(pre), norm.groups, norm.weight, norm.bias, norm.eps, tape);
  }
  return h;
}

void motionBackward(const NormStack<RowNorm>& e, Tensor dh, const float* x, int64_t ldx, Tape& tape,
                    Gradients& g) {
  for (std::size_t l = e.linears.size(); l-- > 0;) {
    auto& norm = e.norms[l];
    const Tensor d_swish = normalizeRowsBackward(dh, norm.groups, norm.weight, norm.bias, tape, g);
    const Tensor dpre = at::silu_backward(d_swish, tape.pop());
    dh = stackedDenseBackward(l, dpre, x, ldx, e.linears[l], tape, g);
  }
}

/// Noise (Eq. 15): h = BatchNorm(ReLU(W h + b)) per layer.
Tensor noiseForward(const NormStack<BatchNorm>& e, const float* x, int64_t ldx, int64_t rows, bool training,
                    Tape& tape) {
  Tensor h;
  for (std::size_t l = 0; l < e.linears.size(); ++l) {
    const Tensor pre = stackedDense(l, x, ldx, rows, h, e.linears[l], tape);
    h = batchNorm(at::relu(pre), e.norms[l], training, tape);
  }
  return h;
}

void noiseBackward(const NormStack<BatchNorm>& e, Tensor dh, const float* x, int64_t ldx, bool training,
                   Tape& tape, Gradients& g) {
  for (std::size_t l = e.linears.size(); l-- > 0;) {
    const Tensor dr = batchNormBackward(dh, e.norms[l], training, tape, g);
    const Tensor dpre = at::threshold_backward(dr, tape.pop(), 0);
    dh = stackedDenseBackward(l, dpre, x, ldx, e.linears[l], tape, g);
  }
}

// ---- self-attention over the tokens (Eq. 18-20) ----

/// Per sample and head, O_i = sum_j softmax_j(Q_i . K_j / sqrt(d_h)) V_j over the L tokens, from
/// qkv [L * B, 3 n] (row i * B + b: token i of sample b; columns q | k | v, head h's d_h channels at
/// h d_h in each). The attention weights, [B, heads, L, L], go to `a`.
Tensor attentionForward(const Tensor& qkv, int64_t L, int64_t heads, Tensor& a) {
  const int64_t B = qkv.size(0) / L, n = qkv.size(1) / 3, dh = n / heads, ld = 3 * n;
  const float scale = 1.0f / std::sqrt(static_cast<float>(dh));
  Tensor o = torch::zeros({L * B, n});
  a = torch::empty({B, heads, L, L});
  const float* Q = data(qkv);
  float *O = data(o), *A = data(a);
  for (int64_t b = 0; b < B; ++b)  // the scores, less each row's largest
    for (int64_t h = 0; h < heads; ++h)
      for (int64_t i = 0; i < L; ++i) {
        float* a_i = A + ((b * heads + h) * L + i) * L;
        const float* q = Q + (i * B + b) * ld + h * dh;
        float top = -INFINITY;
        for (int64_t j = 0; j < L; ++j) {
          const float* k = Q + (j * B + b) * ld + n + h * dh;
          float dot = 0.0f;
          for (int64_t c = 0; c < dh; ++c) dot += q[c] * k[c];
          a_i[j] = dot * scale;
          top = std::max(top, a_i[j]);
        }
        for (int64_t j = 0; j < L; ++j) a_i[j] -= top;
      }
  a.exp_();  // one vectorized exp over every row (rows of L = 4 left a scalar exp per score)
  for (int64_t b = 0; b < B; ++b)  // normalized, and the weighted values
    for (int64_t h = 0; h < heads; ++h)
      for (int64_t i = 0; i < L; ++i) {
        float* a_i = A + ((b * heads + h) * L + i) * L;
        float sum = 0.0f;
        for (int64_t j = 0; j < L; ++j) sum += a_i[j];
        float* o_i = O + (i * B + b) * n + h * dh;
        for (int64_t j = 0; j < L; ++j) {
          a_i[j] /= sum;
          const float* v = Q + (j * B + b) * ld + 2 * n + h * dh;
          for (int64_t c = 0; c < dh; ++c) o_i[c] += a_i[j] * v[c];
        }
      }
  return o;
}

/// The backward of attentionForward: dV_j = sum_i A_ij dO_i; dS = A (dA - sum_j A dA) / sqrt(d_h);
/// dQ_i = sum_j dS_ij K_j; dK_j = sum_i dS_ij Q_i.
Tensor attentionBackward(const Tensor& d_o, const Tensor& qkv, const Tensor& a, int64_t L, int64_t heads) {
  const int64_t B = qkv.size(0) / L, n = qkv.size(1) / 3, dh = n / heads, ld = 3 * n;
  const float scale = 1.0f / std::sqrt(static_cast<float>(dh));
  Tensor d_qkv = torch::zeros(qkv.sizes());
  const float *Q = data(qkv), *DO = data(d_o), *A = data(a);
  float* DQ = data(d_qkv);
  std::vector<float> d_s(static_cast<std::size_t>(L));
  for (int64_t b = 0; b < B; ++b)
    for (int64_t h = 0; h < heads; ++h)
      for (int64_t i = 0; i < L; ++i) {
        const float* a_i = A + ((b * heads + h) * L + i) * L;
        const float* do_i = DO + (i * B + b) * n + h * dh;
        float weighted = 0.0f;
        for (int64_t j = 0; j < L; ++j) {
          const int64_t row_j = (j * B + b) * ld + h * dh;
          float d_a = 0.0f;
          for (int64_t c = 0; c < dh; ++c) {
            d_a += do_i[c] * Q[row_j + 2 * n + c];
            DQ[row_j + 2 * n + c] += a_i[j] * do_i[c];
          }
          d_s[j] = d_a;
          weighted += a_i[j] * d_a;
        }
        const int64_t row_i = (i * B + b) * ld + h * dh;
        for (int64_t j = 0; j < L; ++j) {
          const float ds = a_i[j] * (d_s[j] - weighted) * scale;
          const int64_t row_j = (j * B + b) * ld + h * dh;
          for (int64_t c = 0; c < dh; ++c) {
            DQ[row_i + c] += ds * Q[row_j + n + c];
            DQ[row_j + n + c] += ds * Q[row_i + c];
          }
        }
      }
  return d_qkv;
}

// ---- the whole encoder ----

struct PassSettings {
  bool training = false;
  double dropout = 0.0;
  at::Generator* generator = nullptr;  // dropout's stream (a training pass with dropout only)
  bool dropping() const { return training && dropout > 0.0; }
};

/// Inverted dropout with fastDropout's mask (the same draws, in the same order), recorded for the
/// backward pass.
Tensor dropout(const Tensor& x, const PassSettings& pass, Tape& tape) {
  if (!pass.dropping()) return x;
  return x * tape.push(dropoutMask(x.sizes(), pass.dropout, *pass.generator));
}

Tensor dropoutBackward(const Tensor& dy, const PassSettings& pass, Tape& tape) {
  return pass.dropping() ? dy * tape.pop() : dy;
}

/// The first column of each of s's four groups ([s_sp; s_mot; s_bar; s_noise], Sec. 5.1 Step 2).
std::array<int64_t, 4> groupColumns(const EncoderWeights& e) {
  return {0, e.group_sizes[0], e.group_sizes[0] + e.group_sizes[1],
          e.group_sizes[0] + e.group_sizes[1] + e.group_sizes[2]};
}

/// Eq. 12-17: the four groups of s through their encoders, projected to tokens T [4 B, n] (token-major).
Tensor tokensForward(const EncoderWeights& e, const Tensor& x, const PassSettings& pass, Tape& tape) {
  const int64_t B = x.size(0), S = x.size(1), n = e.token_dim;
  const float* X = data(x);
  const std::array<int64_t, 4> at = groupColumns(e);
  const Tensor h[4] = {residualForward(e.space, X + at[0], S, B, tape),
                       motionForward(e.motion, X + at[1], S, B, tape),
                       residualForward(e.barrier, X + at[2], S, B, tape),
                       noiseForward(e.noise, X + at[3], S, B, pass.training, tape)};
  Tensor T = torch::empty({4 * B, n});
  for (int i = 0; i < 4; ++i) {
    tape.push(h[i]);
    denseInto(data(h[i]), h[i].size(1), B, e.tokens[static_cast<std::size_t>(i)], data(T) + i * B * n);
  }
  return T;
}

void tokensBackward(const EncoderWeights& e, const Tensor& x, const Tensor& dT, const PassSettings& pass,
                    Tape& tape, Gradients& g) {
  const int64_t B = x.size(0), S = x.size(1), n = e.token_dim;
  Tensor dh[4];
  for (int i = 3; i >= 0; --i) {
    const Tensor h = tape.pop();
    dh[i] = torch::empty(h.sizes());
    denseBackward(data(dT) + i * B * n, B, data(h), h.size(1), e.tokens[static_cast<std::size_t>(i)], g,
                  data(dh[i]));
  }
  const float* X = data(x);
  const std::array<int64_t, 4> at = groupColumns(e);
  noiseBackward(e.noise, dh[3], X + at[3], S, pass.training, tape, g);
  residualBackward(e.barrier, dh[2], X + at[2], S, tape, g);
  motionBackward(e.motion, dh[1], X + at[1], S, tape, g);
  residualBackward(e.space, dh[0], X + at[0], S, tape, g);
}

/// Eq. 18-21: attention, then Z = LayerNorm(FFN(M)) + M; [4 B, n].
Tensor mixForward(const EncoderWeights& e, const Tensor& T, const PassSettings& pass, Tape& tape) {
  const Tensor qkv = tape.push(dense(tape.push(T), e.in_proj));
  Tensor a;
  const Tensor o = attentionForward(qkv, 4, e.heads, a);
  tape.push(a);
  tape.push(o);
  const Tensor M = tape.push(dense(o, e.out_proj));
  const Tensor f1 = tape.push(dense(M, e.ffn1));
  const Tensor g1 = tape.push(at::gelu(f1));
  const Tensor f2 = tape.push(dense(g1, e.ffn2));
  const Tensor d2 = tape.push(dropout(at::gelu(f2), pass, tape));
  Tensor Z = normalizeRows(dense(d2, e.ffn3), 1, e.ffn_norm.weight, e.ffn_norm.bias, e.ffn_norm.eps, tape);
  return Z += M;
}

Tensor mixBackward(const EncoderWeights& e, const Tensor& dZ, const PassSettings& pass, Tape& tape,
                   Gradients& g) {
  const Tensor df3 = normalizeRowsBackward(dZ, 1, e.ffn_norm.weight, e.ffn_norm.bias, tape, g);
  const Tensor d2 = tape.pop();
  Tensor dd2 = torch::empty(d2.sizes());
  denseBackward(df3, d2, e.ffn3, g, data(dd2));
  const Tensor dg2 = dropoutBackward(dd2, pass, tape);
  const Tensor df2 = at::gelu_backward(dg2, tape.pop());
  const Tensor g1 = tape.pop();
  Tensor dg1 = torch::empty(g1.sizes());
  denseBackward(df2, g1, e.ffn2, g, data(dg1));
  const Tensor df1 = at::gelu_backward(dg1, tape.pop());
  const Tensor M = tape.pop();
  Tensor dM = dZ.clone();  // the residual
  denseBackward(df1, M, e.ffn1, g, data(dM), true);
  const Tensor o = tape.pop();
  Tensor d_o = torch::empty(o.sizes());
  denseBackward(dM, o, e.out_proj, g, data(d_o));
  const Tensor a = tape.pop(), qkv = tape.pop();
  const Tensor d_qkv = attentionBackward(d_o, qkv, a, 4, e.heads);
  const Tensor T = tape.pop();
  Tensor dT = torch::empty(T.sizes());
  denseBackward(d_qkv, T, e.in_proj, g, data(dT));
  return dT;
}

/// Eq. 22-23 on the flattened tokens: z = W_3 LN_2(drop(GELU(W_2 LN_1(GELU(W_1 flat(Z))))).
Tensor projectionForward(const EncoderWeights& e, const Tensor& Z, const PassSettings& pass, Tape& tape) {
  const int64_t B = Z.size(0) / 4, n = Z.size(1);
  Tensor zf = torch::empty({B, 4 * n});  // sample b's row: its four tokens side by side
  for (int64_t i = 0; i < 4; ++i)
    for (int64_t b = 0; b < B; ++b)
      std::memcpy(data(zf) + b * 4 * n + i * n, data(Z) + (i * B + b) * n,
                  sizeof(float) * static_cast<std::size_t>(n));
  const Tensor p1 = tape.push(dense(tape.push(zf), e.proj1));
  const Tensor h1 = tape.push(
      normalizeRows(at::gelu(p1), 1, e.proj_norm1.weight, e.proj_norm1.bias, e.proj_norm1.eps, tape));
  const Tensor p2 = tape.push(dense(h1, e.proj2));
  const Tensor h2 = tape.push(normalizeRows(dropout(at::gelu(p2), pass, tape), 1, e.proj_norm2.weight,
                                            e.proj_norm2.bias, e.proj_norm2.eps, tape));
  return dense(h2, e.proj3);
}

Tensor projectionBackward(const EncoderWeights& e, const Tensor& dz, const PassSettings& pass, Tape& tape,
                          Gradients& g) {
  const Tensor h2 = tape.pop();
  Tensor dh2 = torch::empty(h2.sizes());
  denseBackward(dz, h2, e.proj3, g, data(dh2));
  const Tensor de2 = normalizeRowsBackward(dh2, 1, e.proj_norm2.weight, e.proj_norm2.bias, tape, g);
  const Tensor dq2 = dropoutBackward(de2, pass, tape);
  const Tensor dp2 = at::gelu_backward(dq2, tape.pop());
  const Tensor h1 = tape.pop();
  Tensor dh1 = torch::empty(h1.sizes());
  denseBackward(dp2, h1, e.proj2, g, data(dh1));
  const Tensor dq1 = normalizeRowsBackward(dh1, 1, e.proj_norm1.weight, e.proj_norm1.bias, tape, g);
  const Tensor dp1 = at::gelu_backward(dq1, tape.pop());
  const Tensor zf = tape.pop();
  Tensor dzf = torch::empty(zf.sizes());
  denseBackward(dp1, zf, e.proj1, g, data(dzf));
  const int64_t B = zf.size(0), n = zf.size(1) / 4;
  Tensor dZ = torch::empty({4 * B, n});
  for (int64_t i = 0; i < 4; ++i)
    for (int64_t b = 0; b < B; ++b)
      std::memcpy(data(dZ) + (i * B + b) * n, data(dzf) + b * 4 * n + i * n,
                  sizeof(float) * static_cast<std::size_t>(n));
  return dZ;
}

Tensor encode(const EncoderWeights& e, const Tensor& s, const PassSettings& pass, Tape& tape) {
  const Tensor x = tape.push(e.input(s));
  const Tensor T = tokensForward(e, x, pass, tape);
  return projectionForward(e, mixForward(e, T, pass, tape), pass, tape);
}

void encodeBackward(const EncoderWeights& e, const Tensor& dz, const PassSettings& pass, Tape& tape,
                    Gradients& g) {
  const Tensor dT = mixBackward(e, projectionBackward(e, dz, pass, tape, g), pass, tape, g);
  const Tensor x = tape.items().front();
  tokensBackward(e, x, dT, pass, tape, g);
}

struct FusedEncoderFunction : torch::autograd::Function<FusedEncoderFunction> {
  static Tensor forward(AutogradContext* ctx, const Tensor& s, const Tensor& anchor, const EncoderWeights* e,
                        bool training, at::Generator* generator) {
    (void)anchor;  // connects the node to the parameters (kernels::gradientAnchor); they are read through e
    const PassSettings pass{training, e->dropout, generator};
    Tape tape(true);
    Tensor z = encode(*e, s, pass, tape);
    ctx->saved_data["tape"] = tape.items();
    ctx->saved_data["training"] = pass.training;
    // The weights outlive the node: the model owns them and the learner runs the backward within its update.
    ctx->saved_data["encoder"] = reinterpret_cast<int64_t>(e);
    return z;
  }
  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto* e = reinterpret_cast<const EncoderWeights*>(ctx->saved_data["encoder"].toInt());
    const PassSettings pass{ctx->saved_data["training"].toBool(), e->dropout};
    Tape tape(ctx->saved_data["tape"].toTensorVector());
    Gradients g;
    encodeBackward(*e, grads[0].contiguous(), pass, tape, g);
    return {Tensor(), Tensor(), Tensor(), Tensor(), Tensor()};  // s is an observation; the parameters'
                                                                // are in .grad
  }
};
}  // namespace

torch::Tensor fusedEncoderForward(const EncoderWeights& encoder, const torch::Tensor& s, bool training,
                                  at::Generator& generator) {
  const Tensor anchor = kernels::gradientAnchor(encoder.parameters);
  if (torch::GradMode::is_enabled() && anchor.defined())
    return FusedEncoderFunction::apply(s, anchor, &encoder, training, &generator);
  Tape tape(false);
  return encode(encoder, s, PassSettings{training, encoder.dropout, &generator}, tape);
}

}  // namespace auvlab::dhea
