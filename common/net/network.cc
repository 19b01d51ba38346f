#include "common/net/network.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "common/net/adadelta.h"
#include "common/net/eigen.h"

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

// Where a layer reads its input and writes its output, as column-major matrices of n columns.
struct LayerIo {
  const float* input;
  int input_ld;
  float* output;  // pre-activation, then activation in place (hidden layers)
  int output_ld;
};

LayerIo IoOf(const TowerLayout& tower, int t, int l, Workspace& ws) {
  const LayerLayout& layer = tower.layers[l];
  LayerIo io;
  io.input = l == 0 ? ws.input() : ws.activation(t, l - 1);
  io.input_ld = layer.in;
  if (layer.hidden) {
    io.output = ws.activation(t, l);
    io.output_ld = layer.out;
  } else {
    io.output = ws.outputs() + tower.spec.output_offset;
    io.output_ld = kNumOutputs;
  }
  return io;
}

void ForwardPart(const Network& network, Workspace& ws, int n, int t, int l, int part) {
  const TowerLayout& tower = network.layout().towers()[t];
  const LayerLayout& layer = tower.layers[l];
  const RowRange r = PartRows(layer.out, part);
  const int rows = r.end - r.begin;
  if (rows <= 0) return;
  const LayerIo io = IoOf(tower, t, l, ws);
  const float* params = network.parameters();
  ConstMatrixMap w(params + layer.weight_offset, layer.out, layer.in, Stride(layer.out));
  ConstMatrixMap x(io.input, layer.in, n, Stride(io.input_ld));
  MatrixMap z_all(io.output, layer.out, n, Stride(io.output_ld));
  auto z = z_all.middleRows(r.begin, rows);
  z.noalias() = w.middleRows(r.begin, rows) * x;
  z.colwise() += ConstVectorMap(params + layer.bias_offset + r.begin, rows);
  if (layer.hidden) {
    const float slope = tower.spec.leaky_slope;
    z = z.cwiseMax(z * slope);
  }
}

// dZ of a layer: its hidden gradient, or its slice of d_outputs for the heads.
ConstMatrixMap DzOf(const TowerLayout& tower, int t, int l, Workspace& ws, int n) {
  const LayerLayout& layer = tower.layers[l];
  if (layer.hidden) return ConstMatrixMap(ws.gradient(t, l), layer.out, n, Stride(layer.out));
  return ConstMatrixMap(ws.d_outputs() + tower.spec.output_offset, layer.out, n,
                        Stride(kNumOutputs));
}

// The gradient to layer l's input rows of part `part`, through the leaky ReLU below it.
// REQUIRES: l > 0.
void InputGradPart(const Network& network, Workspace& ws, int n, int t, int l, int part) {
  const TowerLayout& tower = network.layout().towers()[t];
  const LayerLayout& layer = tower.layers[l];
  const RowRange c = PartRows(layer.in, part);
  const int cols = c.end - c.begin;
  if (cols <= 0) return;
  ConstMatrixMap w(network.parameters() + layer.weight_offset, layer.out, layer.in,
                   Stride(layer.out));
  MatrixMap g_all(ws.gradient(t, l - 1), layer.in, n, Stride(layer.in));
  auto g = g_all.middleRows(c.begin, cols);
  g.noalias() = w.middleCols(c.begin, cols).transpose() * DzOf(tower, t, l, ws, n);
  // Its output is positive exactly where its input was.
  ConstMatrixMap h_all(ws.activation(t, l - 1), layer.in, n, Stride(layer.in));
  const float slope = tower.spec.leaky_slope;
  g = (h_all.middleRows(c.begin, cols).array() > 0.0f).select(g, g * slope);
}

// The weight and bias gradients of part `part` of layer l, chunk by chunk of kGradChunkRows rows.
// Each chunk goes to `sink(weight_chunk, ld, bias_chunk, row_begin, rows)`; where the chunk is
// computed is up to `place(row_begin, rows)`, which returns {weight pointer, ld, bias pointer}.
// Backward places chunks in the flat gradient, BackwardAndUpdate in scratch; the products are the
// same, so are the bits.
struct ChunkPlace {
  float* weights;
  int ld;
  float* bias;
};

template <typename Place, typename Sink>
void WeightGradPart(const Network& network, Workspace& ws, int n, int t, int l, int part,
                    Place&& place, Sink&& sink) {
  const TowerLayout& tower = network.layout().towers()[t];
  const LayerLayout& layer = tower.layers[l];
  const LayerIo io = IoOf(tower, t, l, ws);
  ConstMatrixMap dz = DzOf(tower, t, l, ws, n);
  ConstMatrixMap x(io.input, layer.in, n, Stride(io.input_ld));
  const RowRange r = PartRows(layer.out, part);
  for (int begin = r.begin; begin < r.end; begin += kGradChunkRows) {
    const int rows = std::min(kGradChunkRows, r.end - begin);
    const ChunkPlace at = place(begin, rows);
    MatrixMap dw(at.weights, rows, layer.in, Stride(at.ld));
    dw.noalias() = dz.middleRows(begin, rows) * x.transpose();
    // Summed sample by sample: Eigen's row-wise sum would pick its order from the destination's
    // alignment, and the two placements would differ in the last bit.
    for (int i = 0; i < rows; ++i) at.bias[i] = 0.0f;
    for (int j = 0; j < n; ++j) {
      const float* column = dz.data() + static_cast<size_t>(j) * dz.outerStride() + begin;
      for (int i = 0; i < rows; ++i) at.bias[i] += column[i];
    }
    sink(at, begin, rows);
  }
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
  size_t offset = AlignUp(static_cast<size_t>(input_size_) * cap);
  outputs_offset_ = offset;
  offset += AlignUp(kNumOutputs * cap);
  d_outputs_offset_ = offset;
  offset += AlignUp(kNumOutputs * cap);
  for (const TowerLayout& tower : network.layout().towers()) {
    tower_base_.push_back(act_offset_.size());
    for (const LayerLayout& layer : tower.layers) {
      // Heads write into outputs(); their slots here stay empty.
      const size_t size = layer.hidden ? AlignUp(static_cast<size_t>(layer.out) * cap) : 0;
      act_offset_.push_back(offset);
      offset += size;
      grad_offset_.push_back(offset);
      offset += size;
    }
  }
  int max_in = 0;
  for (const TowerLayout& tower : network.layout().towers()) {
    for (const LayerLayout& layer : tower.layers) max_in = std::max(max_in, layer.in);
  }
  // A chunk of weight gradient (kGradChunkRows x max_in) and its bias, per part.
  scratch_stride_ = AlignUp(static_cast<size_t>(kGradChunkRows) * (max_in + 1));
  scratch_offset_ = offset;
  offset += scratch_stride_ * kParts;
  buffer_ = FloatBuffer(offset);
}

void Forward(const Network& network, Workspace& ws, int n, const Worker& worker) {
  assert(n >= 1 && n <= ws.capacity());
  const auto& towers = network.layout().towers();
  const int depth = static_cast<int>(towers[0].layers.size());
  for (int l = 0; l < depth; ++l) {
    for (int t = 0; t < static_cast<int>(towers.size()); ++t) {
      for (int p = worker.index; p < kParts; p += worker.count)
        ForwardPart(network, ws, n, t, l, p);
    }
    worker.Sync();
  }
}

void Backward(const Network& network, Workspace& ws, int n, float* grads, const Worker& worker) {
  assert(n >= 1 && n <= ws.capacity());
  const auto& towers = network.layout().towers();
  const int num_towers = static_cast<int>(towers.size());
  const int depth = static_cast<int>(towers[0].layers.size());
  for (int l = depth - 1; l >= 0; --l) {
    for (int t = 0; t < num_towers; ++t) {
      const LayerLayout& layer = towers[t].layers[l];
      for (int p = worker.index; p < kParts; p += worker.count) {
        if (l > 0) InputGradPart(network, ws, n, t, l, p);
        auto in_place = [&](int begin, int) {
          return ChunkPlace{grads + layer.weight_offset + begin, layer.out,
                            grads + layer.bias_offset + begin};
        };
        WeightGradPart(network, ws, n, t, l, p, in_place, [](const ChunkPlace&, int, int) {});
      }
    }
    worker.Sync();
  }
}

void BackwardAndUpdate(Network& network, Workspace& ws, int n, AdaDelta& optimizer,
                       const Worker& worker) {
  assert(n >= 1 && n <= ws.capacity());
  const auto& towers = network.layout().towers();
  const int num_towers = static_cast<int>(towers.size());
  const int depth = static_cast<int>(towers[0].layers.size());
  float* params = network.parameters();
  for (int l = depth - 1; l >= 0; --l) {
    if (l > 0) {
      for (int t = 0; t < num_towers; ++t) {
        for (int p = worker.index; p < kParts; p += worker.count) {
          InputGradPart(network, ws, n, t, l, p);
        }
      }
      // Every member is done reading layer l's weights (and the gradient below is whole).
      worker.Sync();
    }
    for (int t = 0; t < num_towers; ++t) {
      const LayerLayout& layer = towers[t].layers[l];
      for (int p = worker.index; p < kParts; p += worker.count) {
        float* scratch = ws.weight_grad_scratch(p);
        auto in_scratch = [&](int, int rows) {
          return ChunkPlace{scratch, rows, scratch + static_cast<size_t>(rows) * layer.in};
        };
        auto apply = [&](const ChunkPlace& at, int begin, int rows) {
          for (int c = 0; c < layer.in; ++c) {
            optimizer.UpdateSpan(params,
                                 layer.weight_offset + static_cast<size_t>(c) * layer.out +
                                     static_cast<size_t>(begin),
                                 at.weights + static_cast<size_t>(c) * rows,
                                 static_cast<size_t>(rows));
          }
          optimizer.UpdateSpan(params, layer.bias_offset + static_cast<size_t>(begin), at.bias,
                               static_cast<size_t>(rows));
        };
        WeightGradPart(network, ws, n, t, l, p, in_scratch, apply);
      }
    }
  }
}

}  // namespace mimic::net
