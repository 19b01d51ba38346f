#include "common/improve/critic.h"

#include <Eigen/Core>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

namespace mimic::improve {
namespace {

using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
using MatrixMap = Eigen::Map<Matrix>;
using ConstMatrixMap = Eigen::Map<const Matrix>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXf>;

}  // namespace

Status ValidateCriticSpec(const CriticSpec& spec) {
  if (spec.state_size < 1 || spec.state_size > net::kMaxInputSize) {
    return Status::InvalidArgument("critic state size must be in [1, " +
                                   std::to_string(net::kMaxInputSize) + "]");
  }
  if (static_cast<int>(spec.hidden_sizes.size()) > net::kMaxHiddenLayers) {
    return Status::InvalidArgument("critic has more than " + std::to_string(net::kMaxHiddenLayers) +
                                   " hidden layers");
  }
  for (int width : spec.hidden_sizes) {
    if (width < 1 || width > net::kMaxLayerWidth) {
      return Status::InvalidArgument("critic hidden width " + std::to_string(width) +
                                     " outside [1, " + std::to_string(net::kMaxLayerWidth) + "]");
    }
  }
  if (!(spec.leaky_slope >= 0.0f && spec.leaky_slope <= 1.0f)) {
    return Status::InvalidArgument("critic leaky slope must be in [0, 1]");
  }
  return Status::Ok();
}

Result<Critic> Critic::Create(const CriticSpec& spec) {
  MIMIC_RETURN_IF_ERROR(ValidateCriticSpec(spec));
  return Critic(spec);
}

Critic::Critic(CriticSpec spec) : spec_(std::move(spec)) {
  size_t offset = 0;
  int in = spec_.input_size();
  std::vector<int> outs = spec_.hidden_sizes;
  outs.push_back(1);
  for (int out : outs) {
    Layer layer;
    layer.in = in;
    layer.out = out;
    layer.weight_offset = offset;
    offset += static_cast<size_t>(out) * in;
    layer.bias_offset = offset;
    offset += static_cast<size_t>(out);
    layers_.push_back(layer);
    in = out;
  }
  params_.assign(offset, 0.0f);
}

void Critic::InitUniform(Rng& rng) {
  std::fill(params_.begin(), params_.end(), 0.0f);
  for (size_t l = 0; l < layers_.size(); ++l) {
    const Layer& layer = layers_[l];
    const bool last = l + 1 == layers_.size();
    const double bound = last ? 3e-3 : 1.0 / std::sqrt(static_cast<double>(layer.in));
    const size_t count = static_cast<size_t>(layer.out) * layer.in;
    for (size_t i = 0; i < count; ++i) {
      params_[layer.weight_offset + i] = static_cast<float>(rng.Uniform(-bound, bound));
    }
  }
}

void Critic::Forward(const float* inputs, int n, float* q, CriticPass* pass) const {
  assert(n >= 1);
  const size_t depth = layers_.size();
  pass->n = n;
  pass->pre.resize(depth);
  pass->act.resize(depth);
  const size_t input_floats = static_cast<size_t>(spec_.input_size()) * n;
  pass->input.assign(inputs, inputs + input_floats);
  const float slope = spec_.leaky_slope;
  const float* x = pass->input.data();
  int in = spec_.input_size();
  for (size_t l = 0; l < depth; ++l) {
    const Layer& layer = layers_[l];
    pass->pre[l].resize(static_cast<size_t>(layer.out) * n);
    MatrixMap z(pass->pre[l].data(), layer.out, n);
    ConstMatrixMap w(params_.data() + layer.weight_offset, layer.out, layer.in);
    ConstVectorMap b(params_.data() + layer.bias_offset, layer.out);
    const bool last = l + 1 == depth;
    if (last) {
      // One output: the dot products written out (in order), because Eigen's matrix-vector
      // kernels peel by the data's alignment, so their sums would depend on the heap's layout.
      for (int j = 0; j < n; ++j) {
        const float* xj = x + static_cast<size_t>(j) * in;
        float sum = 0.0f;
        for (int k = 0; k < in; ++k) sum += w(0, k) * xj[k];
        z(0, j) = sum + b(0);
        q[j] = z(0, j);
      }
      break;
    }
    z.noalias() = w * ConstMatrixMap(x, in, n);
    z.colwise() += b;
    pass->act[l].resize(pass->pre[l].size());
    for (size_t i = 0; i < pass->pre[l].size(); ++i) {
      const float v = pass->pre[l][i];
      pass->act[l][i] = v > 0.0f ? v : v * slope;
    }
    x = pass->act[l].data();
    in = layer.out;
  }
}

void Critic::Backward(CriticPass& pass, const float* dq, float* grads, float* d_inputs) const {
  const int n = pass.n;
  const size_t depth = layers_.size();
  const float slope = spec_.leaky_slope;
  // grad_a holds dL/dZ of the current layer (out x n).
  pass.grad_a.assign(dq, dq + n);
  for (size_t li = depth; li-- > 0;) {
    const Layer& layer = layers_[li];
    ConstMatrixMap dz(pass.grad_a.data(), layer.out, n);
    const float* x = li == 0 ? pass.input.data() : pass.act[li - 1].data();
    ConstMatrixMap input(x, layer.in, n);
    if (grads != nullptr) {
      MatrixMap dw(grads + layer.weight_offset, layer.out, layer.in);
      if (layer.out == 1) {  // a matrix-vector product: written out, as in Forward
        for (int k = 0; k < layer.in; ++k) {
          float sum = 0.0f;
          for (int j = 0; j < n; ++j) sum += dz(0, j) * input(k, j);
          dw(0, k) = sum;
        }
      } else {
        dw.noalias() = dz * input.transpose();
      }
      // The biases' sums over the batch, in order (a reduction: not left to Eigen's peeling).
      float* db = grads + layer.bias_offset;
      for (int r = 0; r < layer.out; ++r) {
        float sum = 0.0f;
        for (int j = 0; j < n; ++j) sum += dz(r, j);
        db[r] = sum;
      }
    }
    if (li == 0 && d_inputs == nullptr) break;
    ConstMatrixMap w(params_.data() + layer.weight_offset, layer.out, layer.in);
    pass.grad_b.resize(static_cast<size_t>(layer.in) * n);
    MatrixMap dx(pass.grad_b.data(), layer.in, n);
    dx.noalias() = w.transpose() * dz;
    if (li == 0) {
      std::copy(pass.grad_b.begin(), pass.grad_b.end(), d_inputs);
      break;
    }
    // Through the leaky ReLU of the layer below.
    const std::vector<float>& z = pass.pre[li - 1];
    for (size_t i = 0; i < pass.grad_b.size(); ++i) {
      if (!(z[i] > 0.0f)) pass.grad_b[i] *= slope;
    }
    std::swap(pass.grad_a, pass.grad_b);
  }
}

RegressionLoss SquaredErrorGradient(const float* q, const float* y, int n, float* dq) {
  double loss = 0.0, q_sum = 0.0, y_sum = 0.0;
  for (int j = 0; j < n; ++j) {
    const double e = double{q[j]} - y[j];
    loss += 0.5 * e * e;
    q_sum += q[j];
    y_sum += y[j];
    dq[j] = static_cast<float>(e / n);
  }
  return RegressionLoss{loss / n, q_sum / n, y_sum / n};
}

void SoftUpdate(const float* source, float* target, size_t count, float tau) {
  const float keep = 1.0f - tau;
  for (size_t i = 0; i < count; ++i) target[i] = tau * source[i] + keep * target[i];
}

}  // namespace mimic::improve
