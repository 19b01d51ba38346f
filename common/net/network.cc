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

// Share `rank` of `group` of `total` items [begin, end), cut at multiples of `grain`.
RowRange Share(int total, int rank, int group, int grain) {
  const int per = RoundUp((total + group - 1) / group, grain);
  const int begin = std::min(total, rank * per);
  return {begin, std::min(total, begin + per)};
}

RowRange Offset(RowRange r, int by) {
  return {r.begin + by, r.end + by};
}

// What a member works on. Every layer's input columns (and so the units of the layer below) are
// cut into kParts fixed halves (PartRows); a member owns one half of every layer (alone, all of
// them) and, when several members share a half, a share of the samples within it.
struct Role {
  int half_begin = 0;
  int half_end = kParts;
  int rank = 0;   // among the members on the same half
  int group = 1;  // how many they are
  RowRange samples;
};

Role RoleOf(const Worker& w, int n) {
  Role r;
  if (w.count > 1) {
    const int h = w.index % kParts;
    r.half_begin = h;
    r.half_end = h + 1;
    r.rank = w.index / kParts;
    r.group = (w.count - h + kParts - 1) / kParts;
  }
  r.samples = Share(n, r.rank, r.group, 16);
  return r;
}

// The activation function, shared by both forward paths so they agree bit for bit.
inline float Leaky(float z, float slope) {
  return std::max(z, z * slope);
}

// What a layer reads, feature-major: the input batch or the previous layer's activation.
const float* InputByFeature(Workspace& ws, int t, int l) {
  return l == 0 ? ws.input_by_feature() : ws.activation(t, l - 1);
}

int Depth(const TowerLayout& tower) {
  return static_cast<int>(tower.layers.size());
}

int MaxDepth(const ParamLayout& layout) {
  int most = 0;
  for (const TowerLayout& tower : layout.towers()) most = std::max(most, Depth(tower));
  return most;
}

// Values [f.begin, f.end) of samples [s.begin, s.end) of a column-major matrix (sample j's values
// at src + j * src_ld), feature-major into dst (value f of sample j at dst[f * ld + j]).
void ToFeatureMajor(const float* src, ptrdiff_t src_ld, RowRange f, RowRange s, float* dst,
                    ptrdiff_t ld) {
  for (int j = s.begin; j < s.end; ++j) {
    for (int c = f.begin; c < f.end; ++c) dst[c * ld + j] = src[j * src_ld + c];
  }
}

// Layer l's partial sums over the input columns of half h, for samples s, every unit:
// P(sample, unit) = sum_{in in half} X(sample, in) W(unit, in), feature-major into
// ws.partial(t, l, h). The product runs along samples, W read as rows of W^T.
void ForwardPartial(const Network& network, Workspace& ws, int n, int t, int l, int h,
                    RowRange s) {
  const LayerLayout& layer = network.layout().towers()[t].layers[l];
  const RowRange cols = PartRows(layer.in, h);
  if (cols.begin >= cols.end || s.begin >= s.end) return;
  const ptrdiff_t ld = Workspace::sample_stride(n);
  gemm::Operands ops;
  ops.m = s.end - s.begin;
  ops.n = layer.out;
  ops.k = cols.end - cols.begin;
  ops.a = InputByFeature(ws, t, l) + cols.begin * ld + s.begin;
  ops.lda = ld;
  ops.b = network.parameters() + layer.weight_offset + static_cast<size_t>(cols.begin) * layer.out;
  ops.b_p = layer.out;
  ops.b_j = 1;
  gemm::MultiplyInto(ops, ws.partial(t, l, h) + s.begin, ld);
}

// The pre-activation from the halves' partial sums, the same in every path: z = (P0 + P1) + bias,
// a half without columns left out.
struct Halves {
  bool first = false;
  bool second = false;
};
Halves HalvesOf(const LayerLayout& layer) {
  const RowRange r0 = PartRows(layer.in, 0), r1 = PartRows(layer.in, 1);
  return {r0.begin < r0.end, r1.begin < r1.end};
}
inline float SumOfHalves(Halves h, float p0, float p1, float bias) {
  return (h.first && h.second ? p0 + p1 : h.first ? p0 : p1) + bias;
}

// Hidden layer l's activation for units u and samples s, from its partial sums.
void FinishUnits(const Network& network, Workspace& ws, int n, int t, int l, RowRange u,
                 RowRange s) {
  if (s.begin >= s.end) return;
  const TowerLayout& tower = network.layout().towers()[t];
  const LayerLayout& layer = tower.layers[l];
  const float slope = tower.spec.leaky_slope;
  const float* bias = network.parameters() + layer.bias_offset;
  const ptrdiff_t ld = Workspace::sample_stride(n);
  const float* p0 = ws.partial(t, l, 0);
  const float* p1 = ws.partial(t, l, 1);
  float* act = ws.activation(t, l);
  const Halves halves = HalvesOf(layer);
  for (int unit = u.begin; unit < u.end; ++unit) {
    const ptrdiff_t row = unit * ld + s.begin;
    float* __restrict h = act + row;
    const float* __restrict q0 = p0 + row;
    const float* __restrict q1 = p1 + row;
    const float b = bias[unit];
    for (int i = 0; i < s.end - s.begin; ++i) h[i] = Leaky(SumOfHalves(halves, q0[i], q1[i], b), slope);
  }
}

// A tower's heads (linear) for samples s, from their partial sums, into ws.outputs().
void FinishHeads(const Network& network, Workspace& ws, int n, int t, RowRange s) {
  const TowerLayout& tower = network.layout().towers()[t];
  const LayerLayout& head = tower.layers[Depth(tower) - 1];
  const float* bias = network.parameters() + head.bias_offset;
  const ptrdiff_t ld = Workspace::sample_stride(n);
  const float* p0 = ws.partial(t, Depth(tower) - 1, 0);
  const float* p1 = ws.partial(t, Depth(tower) - 1, 1);
  float* o = ws.outputs() + tower.spec.output_offset;
  const Halves halves = HalvesOf(head);
  for (int r = 0; r < head.out; ++r) {
    const ptrdiff_t row = r * ld;
    for (int j = s.begin; j < s.end; ++j) {
      o[static_cast<size_t>(j) * ws.output_size() + r] =
          SumOfHalves(halves, p0[row + j], p1[row + j], bias[r]);
    }
  }
}

// The forward pass, level by level (layer l of every tower): each member's partial sums over its
// half of the columns, a barrier, then the units of its half of the next layer's columns (so the
// next level reads only what this member wrote) or, at the heads, its share of the samples'
// outputs. A member never touches another's columns of W.
void ForwardLevels(const Network& network, Workspace& ws, int n, const Worker& worker) {
  const Role role = RoleOf(worker, n);
  for (int h = role.half_begin; h < role.half_end; ++h) {
    ToFeatureMajor(ws.input(), ws.input_size(), PartRows(ws.input_size(), h), role.samples,
                   ws.input_by_feature(), Workspace::sample_stride(n));
  }
  const RowRange own = Share(n, worker.index, worker.count, 16);
  const auto& towers = network.layout().towers();
  const int levels = MaxDepth(network.layout());
  for (int l = 0; l < levels; ++l) {
    for (int t = 0; t < static_cast<int>(towers.size()); ++t) {
      if (l >= Depth(towers[t])) continue;
      for (int h = role.half_begin; h < role.half_end; ++h) {
        ForwardPartial(network, ws, n, t, l, h, role.samples);
      }
    }
    worker.Sync();
    for (int t = 0; t < static_cast<int>(towers.size()); ++t) {
      if (l >= Depth(towers[t])) continue;
      const LayerLayout& layer = towers[t].layers[l];
      if (!layer.hidden) {
        if (own.begin < own.end) FinishHeads(network, ws, n, t, own);
        continue;
      }
      for (int h = role.half_begin; h < role.half_end; ++h) {
        FinishUnits(network, ws, n, t, l, PartRows(layer.out, h), role.samples);
      }
    }
  }
}

// The heads' gradient of samples s, feature-major, for the first product down.
void TransposeHeadGradients(const Network& network, Workspace& ws, int n, RowRange s) {
  const ptrdiff_t ld = Workspace::sample_stride(n);
  const auto& towers = network.layout().towers();
  for (int t = 0; t < static_cast<int>(towers.size()); ++t) {
    const TowerLayout& tower = towers[t];
    const LayerLayout& head = tower.layers[Depth(tower) - 1];
    ToFeatureMajor(ws.d_outputs() + tower.spec.output_offset, ws.output_size(), {0, head.out}, s,
                   ws.gradient_by_feature(t, Depth(tower) - 1), ld);
  }
}

// The gradient to layer l-1's pre-activation (l >= 1) for its units c (layer l's input columns)
// and samples s, in both layouts (feature-major for the next product down, column-major for the
// weight gradients). C(sample, in) = sum_out dZ(sample, out) W(out, in): W's columns contiguous.
void BackColumns(const Network& network, Workspace& ws, int n, int t, int l, RowRange c,
                 RowRange s) {
  if (c.begin >= c.end || s.begin >= s.end) return;
  const TowerLayout& tower = network.layout().towers()[t];
  const LayerLayout& layer = tower.layers[l];
  const float slope = tower.spec.leaky_slope;
  const ptrdiff_t ld = Workspace::sample_stride(n);
  gemm::Operands ops;
  ops.m = s.end - s.begin;
  ops.n = c.end - c.begin;
  ops.k = layer.out;
  ops.a = ws.gradient_by_feature(t, l) + s.begin;
  ops.lda = ld;
  ops.b = network.parameters() + layer.weight_offset + static_cast<size_t>(c.begin) * layer.out;
  ops.b_p = 1;
  ops.b_j = layer.out;
  const float* h = ws.activation(t, l - 1) + c.begin * ld + s.begin;
  float* dt = ws.gradient_by_feature(t, l - 1) + c.begin * ld + s.begin;
  gemm::Multiply(ops, [&](int i0, int mi, int j0, int nj, const float* tile, int tld) {
    for (int j = 0; j < nj; ++j) {
      const ptrdiff_t row = (j0 + j) * ld + i0;
      const float* __restrict g = tile + j * tld;
      const float* __restrict hr = h + row;
      float* __restrict out = dt + row;
      // Its output is positive exactly where its input was. (Both products computed, so the
      // loop vectorises.)
      for (int i = 0; i < mi; ++i) {
        const float scaled = g[i] * slope;
        out[i] = hr[i] > 0.0f ? g[i] : scaled;
      }
    }
  });
  // Column-major for the weight gradients, in 16 x 16 blocks so both sides stay in a few lines.
  const int width = layer.in;
  float* dz = ws.gradient(t, l - 1) + static_cast<size_t>(s.begin) * width + c.begin;
  const int units = c.end - c.begin;
  const int samples = s.end - s.begin;
  for (int j0 = 0; j0 < samples; j0 += 16) {
    const int j1 = std::min(samples, j0 + 16);
    for (int f0 = 0; f0 < units; f0 += 16) {
      const int f1 = std::min(units, f0 + 16);
      for (int j = j0; j < j1; ++j) {
        float* out = dz + static_cast<ptrdiff_t>(j) * width;
        for (int f = f0; f < f1; ++f) out[f] = dt[f * ld + j];
      }
    }
  }
}

// The gradient a layer's weights or bias receive, from dZ column-major.
const float* LayerGradient(Workspace& ws, const TowerLayout& tower, int t, int l,
                           ptrdiff_t* ld) {
  const bool head = l == Depth(tower) - 1;
  *ld = head ? ws.output_size() : tower.layers[l].out;
  return head ? ws.d_outputs() + tower.spec.output_offset : ws.gradient(t, l);
}

// Layer l's weight gradient for its input columns c, over all n samples: C(out, in) = sum_sample
// dZ(out, sample) X(in, sample). Each finished piece goes to sink(offset, values, count): values
// for params[offset, offset + count).
constexpr int kChunkCols = 8;
constexpr int kChunkRows = 1008;  // a multiple of every tile height (16, 32, 48)

template <typename Sink>
void WeightGrads(const Network& network, Workspace& ws, int n, int t, int l, RowRange c,
                 Sink&& sink) {
  const ptrdiff_t ld = Workspace::sample_stride(n);
  const TowerLayout& tower = network.layout().towers()[t];
  const LayerLayout& layer = tower.layers[l];
  ptrdiff_t dz_ld = 0;
  const float* dz = LayerGradient(ws, tower, t, l, &dz_ld);
  // Blocks of 8 columns by up to kChunkRows rows: each is computed into `chunk`, then handed on
  // column by column (long contiguous spans for the optimizer).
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
}

// Layer l's bias gradient for rows r, summed sample by sample, 64 rows at a time.
template <typename Sink>
void BiasGrads(const Network& network, Workspace& ws, int n, int t, int l, RowRange r,
               Sink&& sink) {
  const TowerLayout& tower = network.layout().towers()[t];
  const LayerLayout& layer = tower.layers[l];
  ptrdiff_t dz_ld = 0;
  const float* dz = LayerGradient(ws, tower, t, l, &dz_ld);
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

// The backward pass from the heads' gradient (already feature-major), level by level from the
// heads down. At each, a member computes the gradient flowing through its half of every layer's
// input columns to the layer below (for its samples), then the weight gradient (sink) of its
// share of those columns and the bias of its share of the units that are its half of the next
// layer's columns (the heads' biases: a share by member index). Only the members of a half read
// or write that half's columns of W. A barrier after every level but the last (the next level
// down reads the whole gradient), and one more between the reads of W and its updates when
// members share a half.
template <typename Sink>
void BackwardLevels(const Network& network, Workspace& ws, int n, const Worker& worker,
                    Sink&& sink) {
  const Role role = RoleOf(worker, n);
  const auto& towers = network.layout().towers();
  const int levels = MaxDepth(network.layout());
  for (int d = 0; d < levels; ++d) {
    for (int t = 0; t < static_cast<int>(towers.size()); ++t) {
      const int l = Depth(towers[t]) - 1 - d;
      if (l <= 0) continue;
      for (int h = role.half_begin; h < role.half_end; ++h) {
        BackColumns(network, ws, n, t, l, PartRows(towers[t].layers[l].in, h), role.samples);
      }
    }
    if (worker.count > kParts) worker.Sync();  // some members share a half
    for (int t = 0; t < static_cast<int>(towers.size()); ++t) {
      const int l = Depth(towers[t]) - 1 - d;
      if (l < 0) continue;
      const LayerLayout& layer = towers[t].layers[l];
      for (int h = role.half_begin; h < role.half_end; ++h) {
        const RowRange cols = PartRows(layer.in, h);
        WeightGrads(network, ws, n, t, l,
                    Offset(Share(cols.end - cols.begin, role.rank, role.group, 4), cols.begin),
                    sink);
        if (layer.hidden) {
          const RowRange units = PartRows(layer.out, h);
          BiasGrads(network, ws, n, t, l,
                    Offset(Share(units.end - units.begin, role.rank, role.group, 16), units.begin),
                    sink);
        }
      }
      if (!layer.hidden) {
        BiasGrads(network, ws, n, t, l, Share(layer.out, worker.index, worker.count, 16), sink);
      }
    }
    if (d + 1 < levels) worker.Sync();
  }
}

// Backward from ws.d_outputs(), complete for every sample: each member's samples of the heads'
// gradient feature-major, a barrier, then the levels.
template <typename Sink>
void BackwardFromOutputs(const Network& network, Workspace& ws, int n, const Worker& worker,
                         Sink&& sink) {
  TransposeHeadGradients(network, ws, n, Share(n, worker.index, worker.count, 16));
  worker.Sync();
  BackwardLevels(network, ws, n, worker, sink);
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
    : capacity_(capacity),
      input_size_(network.spec().input_size),
      output_layout_(network.spec().outputs()) {
  assert(capacity >= 1);
  const size_t cap = static_cast<size_t>(capacity);
  const size_t stride = static_cast<size_t>(sample_stride(capacity));
  size_t offset = AlignUp(static_cast<size_t>(input_size_) * cap);
  outputs_offset_ = offset;
  offset += AlignUp(static_cast<size_t>(output_size()) * cap);
  d_outputs_offset_ = offset;
  offset += AlignUp(static_cast<size_t>(output_size()) * cap);
  input_t_offset_ = offset;
  offset += static_cast<size_t>(input_size_) * stride;
  for (const TowerLayout& tower : network.layout().towers()) {
    tower_base_.push_back(act_offset_.size());
    for (const LayerLayout& layer : tower.layers) {
      const size_t out = static_cast<size_t>(layer.out);
      // The heads write into outputs() and read d_outputs(); they keep only a feature-major
      // gradient.
      act_offset_.push_back(offset);
      layer_out_.push_back(layer.out);
      if (layer.hidden) offset += out * stride;
      grad_offset_.push_back(offset);
      if (layer.hidden) offset += AlignUp(out * cap);
      grad_t_offset_.push_back(offset);
      offset += out * stride;
      partial_offset_.push_back(offset);
      offset += kParts * out * stride;
    }
  }
  small_offset_ = offset;
  small_stride_ = AlignUp(static_cast<size_t>(network.layout().max_width()) *
                          std::min<size_t>(cap, 16));
  offset += 4 * small_stride_;
  buffer_ = FloatBuffer(offset);
}

void Forward(const Network& network, Workspace& ws, int n, const Worker& worker) {
  assert(n >= 1 && n <= ws.capacity());
  ForwardLevels(network, ws, n, worker);
  worker.Sync();
}

void Backward(const Network& network, Workspace& ws, int n, float* grads, const Worker& worker) {
  assert(n >= 1 && n <= ws.capacity());
  BackwardFromOutputs(network, ws, n, worker, [&](size_t offset, const float* g, size_t count) {
    std::copy(g, g + count, grads + offset);
  });
}

void BackwardAndUpdate(Network& network, Workspace& ws, int n, AdaDelta& optimizer,
                       const Worker& worker) {
  assert(n >= 1 && n <= ws.capacity());
  float* params = network.parameters();
  BackwardFromOutputs(network, ws, n, worker, [&](size_t offset, const float* g, size_t count) {
    optimizer.UpdateSpan(params, offset, g, count);
  });
}

void TrainStep(Network& network, Workspace& ws, int n, const uint8_t* actions, const float* params,
               const LossOptions& loss, AdaDelta& optimizer, const Worker& worker) {
  assert(n >= 1 && n <= ws.capacity());
  ForwardLevels(network, ws, n, worker);
  // The loss gradient of the samples whose outputs this member finished.
  const RowRange s = Share(n, worker.index, worker.count, 16);
  if (s.begin < s.end) {
    const size_t j = static_cast<size_t>(s.begin);
    const size_t stride = static_cast<size_t>(ws.output_size());
    DualLossGradient(ws.outputs() + j * stride, ws.output_layout(), actions + j,
                     params + j * kNumParams, s.end - s.begin, n, loss,
                     ws.d_outputs() + j * stride);
  }
  // Each member's loss gradient is for the samples it transposes next, so the barrier after
  // that is the only one between the loss and the backward pass.
  BackwardAndUpdate(network, ws, n, optimizer, worker);
}

void ForwardOutputs(const Network& network, Workspace& ws, int n) {
  assert(n >= 1 && n <= ws.capacity());
  if (n >= 16) {
    Forward(network, ws, n, Worker{});
    return;
  }
  // Few samples: vectors along each layer's units (weight columns), samples broadcast; the same
  // two partial sums per layer as Forward, so the same bits.
  const float* params = network.parameters();
  float* p[kParts] = {ws.small_batch_scratch(2), ws.small_batch_scratch(3)};
  for (const TowerLayout& tower : network.layout().towers()) {
    const float slope = tower.spec.leaky_slope;
    const float* x = ws.input();
    ptrdiff_t ldx = ws.input_size();
    for (size_t l = 0; l < tower.layers.size(); ++l) {
      const LayerLayout& layer = tower.layers[l];
      for (int h = 0; h < kParts; ++h) {
        const RowRange cols = PartRows(layer.in, h);
        if (cols.begin >= cols.end) continue;
        gemm::Operands ops;
        ops.m = layer.out;
        ops.n = n;
        ops.k = cols.end - cols.begin;
        ops.a = params + layer.weight_offset + static_cast<size_t>(cols.begin) * layer.out;
        ops.lda = layer.out;
        ops.b = x + cols.begin;
        ops.b_p = 1;
        ops.b_j = ldx;
        gemm::MultiplyInto(ops, p[h], layer.out);
      }
      const float* bias = params + layer.bias_offset;
      float* out;
      ptrdiff_t ldo;
      if (layer.hidden) {
        out = ws.small_batch_scratch(static_cast<int>(l % 2));
        ldo = layer.out;
      } else {
        out = ws.outputs() + tower.spec.output_offset;
        ldo = ws.output_size();
      }
      const Halves halves = HalvesOf(layer);
      for (int j = 0; j < n; ++j) {
        const float* __restrict q0 = p[0] + static_cast<ptrdiff_t>(j) * layer.out;
        const float* __restrict q1 = p[1] + static_cast<ptrdiff_t>(j) * layer.out;
        float* __restrict o = out + j * ldo;
        if (layer.hidden) {
          for (int r = 0; r < layer.out; ++r) {
            o[r] = Leaky(SumOfHalves(halves, q0[r], q1[r], bias[r]), slope);
          }
        } else {
          for (int r = 0; r < layer.out; ++r) o[r] = SumOfHalves(halves, q0[r], q1[r], bias[r]);
        }
      }
      x = out;
      ldx = ldo;
    }
  }
}

}  // namespace mimic::net
