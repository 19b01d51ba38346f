#include "common/net/network.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "common/net/adadelta.h"
#include "common/net/gemm.h"
#include "common/net/loss.h"

namespace mimic::net {
namespace {

size_t AlignUp(size_t n) {
  return (n + 15) / 16 * 16;
}

// Box-Muller on two uniforms, in double so the stream is the same everywhere libm agrees.
class GaussianSource {
 public:
  explicit GaussianSource(Rng& rng) : rng_(rng) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - rng_.Uniform01();  // (0, 1]: log is finite
    const double u2 = rng_.Uniform01();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double theta = 2.0 * 3.14159265358979323846 * u2;
    spare_ = r * std::sin(theta);
    has_spare_ = true;
    return r * std::cos(theta);
  }

 private:
  Rng& rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

int RoundUp(int n, int multiple) {
  return (n + multiple - 1) / multiple * multiple;
}

// Member w's share [begin, end) of `total` items, cut at multiples of `grain`; fixed for a given
// team size, and the values computed never depend on it.
RowRange ShareOf(int total, const Worker& w, int grain) {
  const int per = RoundUp((total + w.count - 1) / w.count, grain);
  const int begin = std::min(total, w.index * per);
  return {begin, std::min(total, begin + per)};
}

// The activation function, shared by both forward paths so they agree bit for bit.
inline float Leaky(float z, float slope) {
  return std::max(z, z * slope);
}

// What a layer reads, feature-major: the input batch or the previous layer's activation.
const float* InputByFeature(Workspace& ws, int t, int l) {
  return l == 0 ? ws.input_by_feature() : ws.activation(t, l - 1);
}

// Forward over samples [s.begin, s.end) of every layer of tower t. Products run along samples:
// C(sample, unit) = sum_in X(sample, in) W(unit, in), W read as rows of W^T (contiguous columns).
void ForwardSamples(const Network& network, Workspace& ws, int n, int t, RowRange s) {
  const TowerLayout& tower = network.layout().towers()[t];
  const float* params = network.parameters();
  const ptrdiff_t ld = Workspace::sample_stride(n);
  const float slope = tower.spec.leaky_slope;
  for (size_t l = 0; l < tower.layers.size(); ++l) {
    const LayerLayout& layer = tower.layers[l];
    gemm::Operands ops;
    ops.m = s.end - s.begin;
    ops.n = layer.out;
    ops.k = layer.in;
    ops.a = InputByFeature(ws, t, static_cast<int>(l)) + s.begin;
    ops.lda = ld;
    ops.b = params + layer.weight_offset;
    ops.b_p = layer.out;
    ops.b_j = 1;
    const float* bias = params + layer.bias_offset;
    if (layer.hidden) {
      float* h = ws.activation(t, static_cast<int>(l)) + s.begin;
      gemm::Multiply(ops, [&](int i0, int mi, int j0, int nj, const float* tile, int tld) {
        for (int j = 0; j < nj; ++j) {
          const float b = bias[j0 + j];
          float* out = h + (j0 + j) * ld + i0;
          const float* z = tile + j * tld;
          for (int i = 0; i < mi; ++i) out[i] = Leaky(z[i] + b, slope);
        }
      });
    } else {
      float* o = ws.outputs() + tower.spec.output_offset + static_cast<size_t>(s.begin) * kNumOutputs;
      gemm::Multiply(ops, [&](int i0, int mi, int j0, int nj, const float* tile, int tld) {
        for (int i = 0; i < mi; ++i) {
          float* out = o + static_cast<size_t>(i0 + i) * kNumOutputs + j0;
          for (int j = 0; j < nj; ++j) out[j] = tile[j * tld + i] + bias[j0 + j];
        }
      });
    }
  }
}

// This member's part of a forward pass: its samples, every tower, no barrier.
void ForwardOwn(const Network& network, Workspace& ws, int n, const Worker& worker) {
  const RowRange s = ShareOf(n, worker, 16);
  if (s.begin >= s.end) return;
  // The input batch, feature-major.
  const int in = ws.input_size();
  const ptrdiff_t ld = Workspace::sample_stride(n);
  const float* x = ws.input();
  float* xt = ws.input_by_feature();
  for (int j = s.begin; j < s.end; ++j) {
    for (int c = 0; c < in; ++c) xt[c * ld + j] = x[static_cast<size_t>(j) * in + c];
  }
  const int towers = static_cast<int>(network.layout().towers().size());
  for (int t = 0; t < towers; ++t) ForwardSamples(network, ws, n, t, s);
}

// dst[j * features + f] = src[f * ld + j] for samples j < samples and features f < features, in
// 16 x 16 blocks so both sides stay in a few cache lines.
void TransposeSamples(const float* __restrict src, ptrdiff_t ld, int samples, int features,
                      float* __restrict dst) {
  for (int j0 = 0; j0 < samples; j0 += 16) {
    const int j1 = std::min(samples, j0 + 16);
    for (int f0 = 0; f0 < features; f0 += 16) {
      const int f1 = std::min(features, f0 + 16);
      for (int j = j0; j < j1; ++j) {
        float* out = dst + static_cast<ptrdiff_t>(j) * features;
        for (int f = f0; f < f1; ++f) out[f] = src[f * ld + j];
      }
    }
  }
}

// The gradient to every hidden layer's pre-activation for this member's samples, from
// ws.d_outputs(), in both layouts (feature-major for the next product down, column-major for the
// weight gradients). C(sample, in) = sum_out dZ(sample, out) W(out, in): W's columns contiguous.
void BackSamples(const Network& network, Workspace& ws, const Worker& worker, int n) {
  const RowRange s = ShareOf(n, worker, 16);
  if (s.begin >= s.end) return;
  const float* params = network.parameters();
  const ptrdiff_t ld = Workspace::sample_stride(n);
  const auto& towers = network.layout().towers();
  for (int t = 0; t < static_cast<int>(towers.size()); ++t) {
    const TowerLayout& tower = towers[t];
    const int depth = static_cast<int>(tower.layers.size());
    const float slope = tower.spec.leaky_slope;
    // The heads' gradient, feature-major.
    {
      const LayerLayout& head = tower.layers[depth - 1];
      const float* d = ws.d_outputs() + tower.spec.output_offset;
      float* dt = ws.gradient_by_feature(t, depth - 1);
      for (int j = s.begin; j < s.end; ++j) {
        for (int r = 0; r < head.out; ++r) dt[r * ld + j] = d[static_cast<size_t>(j) * kNumOutputs + r];
      }
    }
    for (int l = depth - 1; l > 0; --l) {
      const LayerLayout& layer = tower.layers[l];
      gemm::Operands ops;
      ops.m = s.end - s.begin;
      ops.n = layer.in;
      ops.k = layer.out;
      ops.a = ws.gradient_by_feature(t, l) + s.begin;
      ops.lda = ld;
      ops.b = params + layer.weight_offset;
      ops.b_p = 1;
      ops.b_j = layer.out;
      const float* h = ws.activation(t, l - 1) + s.begin;
      float* dt = ws.gradient_by_feature(t, l - 1) + s.begin;
      gemm::Multiply(ops, [&](int i0, int mi, int j0, int nj, const float* tile, int tld) {
        for (int j = 0; j < nj; ++j) {
          const ptrdiff_t row = (j0 + j) * ld + i0;
          const float* __restrict g = tile + j * tld;
          const float* __restrict hr = h + row;
          float* __restrict out = dt + row;
          // Its output is positive exactly where its input was.
          // (Both products computed, so the loop vectorises.)
          for (int i = 0; i < mi; ++i) {
            const float scaled = g[i] * slope;
            out[i] = hr[i] > 0.0f ? g[i] : scaled;
          }
        }
      });
      // Column-major for the weight gradients.
      TransposeSamples(dt, ld, s.end - s.begin, layer.in,
                       ws.gradient(t, l - 1) + static_cast<size_t>(s.begin) * layer.in);
    }
  }
}

// Weight and bias gradients of this member's share of every layer (input columns for weights,
// output rows for biases), over all n samples: C(out, in) = sum_sample dZ(out, sample) X(in,
// sample). Each finished piece goes to sink(offset, values, count): values for
// params[offset, offset + count).
constexpr int kChunkCols = 8;
constexpr int kChunkRows = 1008;  // a multiple of every tile height (16, 32, 48)

template <typename Sink>
void WeightGrads(const Network& network, Workspace& ws, int n, const Worker& worker,
                 Sink&& sink) {
  const ptrdiff_t ld = Workspace::sample_stride(n);
  const auto& towers = network.layout().towers();
  for (int t = 0; t < static_cast<int>(towers.size()); ++t) {
    const TowerLayout& tower = towers[t];
    const int depth = static_cast<int>(tower.layers.size());
    for (int l = depth - 1; l >= 0; --l) {
      const LayerLayout& layer = tower.layers[l];
      const bool head = l == depth - 1;
      const float* dz = head ? ws.d_outputs() + tower.spec.output_offset : ws.gradient(t, l);
      const ptrdiff_t dz_ld = head ? kNumOutputs : layer.out;
      const RowRange c = ShareOf(layer.in, worker, 8);
      // Blocks of 8 columns by up to kChunkRows rows: each is computed into `chunk`, then handed
      // on column by column (long contiguous spans for the optimizer).
      alignas(64) float chunk[kChunkCols * kChunkRows];
      for (int c0 = c.begin; c0 < c.end; c0 += kChunkCols) {
        const int cols = std::min(kChunkCols, c.end - c0);
        for (int r0 = 0; r0 < layer.out; r0 += kChunkRows) {
          const int rows = std::min(kChunkRows, layer.out - r0);
          gemm::Operands ops;
          ops.m = rows;
          ops.n = cols;
          ops.k = n;
          ops.a = dz + r0;
          ops.lda = dz_ld;
          ops.b = InputByFeature(ws, t, l) + c0 * ld;
          ops.b_p = 1;
          ops.b_j = ld;
          gemm::MultiplyInto(ops, chunk, rows);
          const size_t offset = layer.weight_offset + static_cast<size_t>(c0) * layer.out + r0;
          if (rows == layer.out) {  // whole columns: one contiguous span
            sink(offset, static_cast<const float*>(chunk), static_cast<size_t>(cols) * rows);
          } else {
            for (int j = 0; j < cols; ++j) {
              sink(offset + static_cast<size_t>(j) * layer.out,
                   static_cast<const float*>(chunk + j * rows), static_cast<size_t>(rows));
            }
          }
        }
      }
      // Summed sample by sample, 64 rows at a time.
      const RowRange r = ShareOf(layer.out, worker, 16);
      for (int begin = r.begin; begin < r.end; begin += 64) {
        const int rows = std::min(64, r.end - begin);
        alignas(64) float bias[64];
        for (int i = 0; i < rows; ++i) bias[i] = 0.0f;
        for (int j = 0; j < n; ++j) {
          const float* column = dz + static_cast<ptrdiff_t>(j) * dz_ld + begin;
          for (int i = 0; i < rows; ++i) bias[i] += column[i];
        }
        sink(layer.bias_offset + static_cast<size_t>(begin), static_cast<const float*>(bias),
             static_cast<size_t>(rows));
      }
    }
  }
}

void UpdateShare(Network& network, Workspace& ws, int n, AdaDelta& optimizer,
                 const Worker& worker) {
  float* params = network.parameters();
  WeightGrads(network, ws, n, worker, [&](size_t offset, const float* g, size_t count) {
    optimizer.UpdateSpanInline(params, offset, g, count);
  });
}

}  // namespace

RowRange PartRows(int rows, int part) {
  // Cut points at multiples of 16 rows, as even as that allows; the last part takes the rest.
  auto cut = [rows](int k) {
    if (k <= 0) return 0;
    if (k >= kParts) return rows;
    const int ideal = static_cast<int>((static_cast<long>(rows) * k) / kParts);
    const int aligned = (ideal + 8) / 16 * 16;
    return aligned < rows ? aligned : rows;
  };
  return {cut(part), cut(part + 1)};
}

Result<Network> Network::Create(const NetworkSpec& spec) {
  MIMIC_RETURN_IF_ERROR(ValidateSpec(spec));
  Network net(spec);
  net.params_ = FloatBuffer(net.layout_.total_floats());
  return net;
}

void Network::InitGaussian(float stddev, Rng& rng) {
  GaussianSource gauss(rng);
  params_.Fill(0.0f);
  for (const TensorLayout& t : layout_.tensors()) {
    if (t.is_bias) continue;
    // Row-major order, as the snapshot stores the tensor.
    for (int row = 0; row < t.rows; ++row) {
      for (int col = 0; col < t.cols; ++col) {
        params_[layout_.Offset(t, row, col)] = static_cast<float>(stddev * gauss.Next());
      }
    }
  }
}

Workspace::Workspace(const Network& network, int capacity)
    : capacity_(capacity), input_size_(network.spec().input_size) {
  assert(capacity >= 1);
  const size_t cap = static_cast<size_t>(capacity);
  const size_t stride = static_cast<size_t>(sample_stride(capacity));
  size_t offset = AlignUp(static_cast<size_t>(input_size_) * cap);
  outputs_offset_ = offset;
  offset += AlignUp(kNumOutputs * cap);
  d_outputs_offset_ = offset;
  offset += AlignUp(kNumOutputs * cap);
  input_t_offset_ = offset;
  offset += static_cast<size_t>(input_size_) * stride;
  for (const TowerLayout& tower : network.layout().towers()) {
    tower_base_.push_back(act_offset_.size());
    for (const LayerLayout& layer : tower.layers) {
      const size_t out = static_cast<size_t>(layer.out);
      // The heads write into outputs() and read d_outputs(); they keep only a feature-major
      // gradient.
      act_offset_.push_back(offset);
      if (layer.hidden) offset += out * stride;
      grad_offset_.push_back(offset);
      if (layer.hidden) offset += AlignUp(out * cap);
      grad_t_offset_.push_back(offset);
      offset += out * stride;
    }
  }
  small_offset_ = offset;
  small_stride_ = AlignUp(static_cast<size_t>(network.layout().max_width()) *
                          std::min<size_t>(cap, 16));
  offset += 2 * small_stride_;
  buffer_ = FloatBuffer(offset);
}

void Forward(const Network& network, Workspace& ws, int n, const Worker& worker) {
  assert(n >= 1 && n <= ws.capacity());
  ForwardOwn(network, ws, n, worker);
  worker.Sync();
}

void Backward(const Network& network, Workspace& ws, int n, float* grads, const Worker& worker) {
  assert(n >= 1 && n <= ws.capacity());
  BackSamples(network, ws, worker, n);
  worker.Sync();
  WeightGrads(network, ws, n, worker, [&](size_t offset, const float* g, size_t count) {
    std::copy(g, g + count, grads + offset);
  });
}

void BackwardAndUpdate(Network& network, Workspace& ws, int n, AdaDelta& optimizer,
                       const Worker& worker) {
  assert(n >= 1 && n <= ws.capacity());
  BackSamples(network, ws, worker, n);
  // Every member is done reading the old weights, and every gradient is whole.
  worker.Sync();
  UpdateShare(network, ws, n, optimizer, worker);
}

void TrainStep(Network& network, Workspace& ws, int n, const uint8_t* actions,
               const float* params, float beta, AdaDelta& optimizer, const Worker& worker) {
  assert(n >= 1 && n <= ws.capacity());
  ForwardOwn(network, ws, n, worker);
  const RowRange s = ShareOf(n, worker, 16);
  if (s.begin < s.end) {
    const size_t j = static_cast<size_t>(s.begin);
    DualLossGradient(ws.outputs() + j * kNumOutputs, actions + j, params + j * kNumParams,
                     s.end - s.begin, n, beta, ws.d_outputs() + j * kNumOutputs);
  }
  BackSamples(network, ws, worker, n);
  worker.Sync();
  UpdateShare(network, ws, n, optimizer, worker);
}

void ForwardOutputs(const Network& network, Workspace& ws, int n) {
  assert(n >= 1 && n <= ws.capacity());
  if (n >= 16) {
    Forward(network, ws, n, Worker{});
    return;
  }
  // Few samples: vectors along each layer's units (weight columns), samples broadcast.
  const float* params = network.parameters();
  for (const TowerLayout& tower : network.layout().towers()) {
    const float slope = tower.spec.leaky_slope;
    const float* x = ws.input();
    ptrdiff_t ldx = ws.input_size();
    for (size_t l = 0; l < tower.layers.size(); ++l) {
      const LayerLayout& layer = tower.layers[l];
      gemm::Operands ops;
      ops.m = layer.out;
      ops.n = n;
      ops.k = layer.in;
      ops.a = params + layer.weight_offset;
      ops.lda = layer.out;
      ops.b = x;
      ops.b_p = 1;
      ops.b_j = ldx;
      const float* bias = params + layer.bias_offset;
      float* out;
      ptrdiff_t ldo;
      if (layer.hidden) {
        out = ws.small_batch_scratch(static_cast<int>(l % 2));
        ldo = layer.out;
      } else {
        out = ws.outputs() + tower.spec.output_offset;
        ldo = kNumOutputs;
      }
      const bool hidden = layer.hidden;
      gemm::Multiply(ops, [&](int i0, int mi, int j0, int nj, const float* tile, int tld) {
        for (int j = 0; j < nj; ++j) {
          float* o = out + (j0 + j) * ldo + i0;
          const float* z = tile + j * tld;
          for (int i = 0; i < mi; ++i) {
            const float v = z[i] + bias[i0 + i];
            o[i] = hidden ? Leaky(v, slope) : v;
          }
        }
      });
      x = out;
      ldx = ldo;
    }
  }
}

}  // namespace mimic::net
