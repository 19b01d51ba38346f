// The mimic network's parameters and its forward and backward passes over a batch.
//
// Data layout: the input batch, the outputs and their gradient are column-major (size x n), so
// each sample's values are contiguous (features as a policy computes them). Hidden activations
// are feature-major (each feature's samples contiguous, sample_stride(n) floats per feature), so a
// pass over a member's samples is a product whose vectors run along samples. All parameters live
// in one flat, 64-byte aligned buffer described by ParamLayout (weights column-major, out x in);
// gradients and optimizer accumulators use the same layout, so the optimizer is one loop over one
// array.
//
// Work split (see gemm.h for the products): every layer's input columns are cut into two fixed
// halves (PartRows), and a layer's pre-activation is the sum of its two halves' partial products,
// (P0 + P1) + bias, whoever computes them. A member of a Team owns one half of every layer (alone,
// both): it computes the partial sums over its columns of W, then, after a barrier, the units that
// are its half of the next layer's columns, so the next layer reads only what it wrote. The
// backward pass goes down the same way: the gradient through its columns, then their weight
// gradient and optimizer step. A member never reads a column of W another member writes: on a
// machine whose cores share no cache (this one's two cores answer each other in about 250 ns),
// only activations and gradients cross, never weights. One barrier per layer each way. More
// members than halves split the samples within a half (and the columns for the update, with one
// more barrier per layer going down). Every value is computed the same way
// whoever computes it, so a pass gives bit-identical results with any number of threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "common/core/rng.h"
#include "common/core/status.h"
#include "common/net/buffer.h"
#include "common/net/loss.h"
#include "common/net/spec.h"
#include "common/net/team.h"

namespace mimic::net {

// The halves every layer's input columns are cut into (PartRows). Fixed, so the sums, and the
// bits, do not depend on the number of threads.
inline constexpr int kParts = 2;

class AdaDelta;

// Thread safety: any number of concurrent Forward passes over one Network (each with its own
// Workspace) are safe; BackwardAndUpdate and InitGaussian write the parameters.
class Network {
 public:
  // All parameters zero. Refused (InvalidArgument) when the spec is outside the limits.
  static Result<Network> Create(const NetworkSpec& spec);

  const NetworkSpec& spec() const { return spec_; }
  const ParamLayout& layout() const { return layout_; }

  // The flat parameter buffer (layout().total_floats() values; padding stays zero).
  float* parameters() { return params_.data(); }
  const float* parameters() const { return params_.data(); }

  // Weights ~ N(0, stddev^2) drawn from `rng` in tensor order, biases 0 (Caffe's gaussian and
  // constant fillers).
  void InitGaussian(float stddev, Rng& rng);

 private:
  Network(NetworkSpec spec) : spec_(std::move(spec)), layout_(spec_) {}
  NetworkSpec spec_;
  ParamLayout layout_;
  FloatBuffer params_;
};

// Everything a pass over up to `capacity` samples writes: the input batch, every hidden
// activation, the outputs, and the gradients flowing back. Allocated once.
//
// Thread safety: one workspace per concurrent pass.
class Workspace {
 public:
  // REQUIRES: capacity >= 1.
  Workspace(const Network& network, int capacity);

  int capacity() const { return capacity_; }
  int input_size() const { return input_size_; }
  // The floats between two features of a feature-major matrix in a pass over n samples: n
  // rounded up to 16 (so a small batch in a large workspace stays dense in cache).
  static int sample_stride(int n) { return (n + 15) / 16 * 16; }
  // input_size() x capacity(), column-major: sample j's features at input() + j * input_size().
  float* input() { return buffer_.data(); }
  const float* input() const { return buffer_.data(); }
  // Where a sample's outputs sit (the network's OutputLayout) and how many floats they take.
  const OutputLayout& output_layout() const { return output_layout_; }
  int output_size() const { return output_layout_.size(); }
  // output_size() x capacity(): sample j's 4 logits, 6 parameters and any kick-direction bins at
  // outputs() + j * output_size().
  const float* outputs() const { return buffer_.data() + outputs_offset_; }
  float* outputs() { return buffer_.data() + outputs_offset_; }
  // Same shape: the loss gradient with respect to the outputs, read by Backward.
  float* d_outputs() { return buffer_.data() + d_outputs_offset_; }
  const float* d_outputs() const { return buffer_.data() + d_outputs_offset_; }

  // Hidden activation (after leaky ReLU) of a training pass, feature-major: feature f of sample j
  // at activation() + f * sample_stride(n) + j after a pass over n samples.
  float* activation(int tower, int layer) {
    return buffer_.data() + act_offset_[Index(tower, layer)];
  }
  // The gradient with respect to the layer's pre-activation, column-major (layer.out x capacity()).
  float* gradient(int tower, int layer) {
    return buffer_.data() + grad_offset_[Index(tower, layer)];
  }
  // The same gradient feature-major, and the input batch feature-major (internal to the passes).
  float* gradient_by_feature(int tower, int layer) {
    return buffer_.data() + grad_t_offset_[Index(tower, layer)];
  }
  float* input_by_feature() { return buffer_.data() + input_t_offset_; }
  // A layer's partial sums over the input columns of half h (PartRows), feature-major like an
  // activation (internal to the forward pass).
  float* partial(int tower, int layer, int half) {
    return buffer_.data() + partial_offset_[Index(tower, layer)] +
           static_cast<size_t>(half) * partial_stride(tower, layer);
  }
  // Four column-major scratch matrices of max_width x min(capacity, 16) for small inference
  // batches: two for activations, two for partial sums.
  float* small_batch_scratch(int which) {
    return buffer_.data() + small_offset_ + small_stride_ * static_cast<size_t>(which);
  }

 private:
  size_t Index(int tower, int layer) const { return tower_base_[tower] + layer; }
  size_t partial_stride(int tower, int layer) const {
    return static_cast<size_t>(layer_out_[Index(tower, layer)]) * sample_stride(capacity_);
  }
  int capacity_ = 0;
  int input_size_ = 0;
  OutputLayout output_layout_;
  size_t outputs_offset_ = 0;
  size_t d_outputs_offset_ = 0;
  size_t input_t_offset_ = 0;
  size_t small_offset_ = 0;
  size_t small_stride_ = 0;
  std::vector<size_t> tower_base_;
  std::vector<size_t> act_offset_;
  std::vector<size_t> grad_offset_;
  std::vector<size_t> grad_t_offset_;
  std::vector<size_t> partial_offset_;
  std::vector<int> layer_out_;
  FloatBuffer buffer_;
};

// A range [begin, end) of rows, columns or samples.
struct RowRange {
  int begin = 0;
  int end = 0;
};
// [begin, end) of part `part` of `rows` input columns (or units): cut at multiples of 16 (whole
// cache lines of a column-major row), as even as that allows; a part may be empty when rows < 16.
RowRange PartRows(int rows, int part);

// Forward pass of samples 0..n-1 of ws.input() into ws.outputs() (and every activation).
// Called by every member of a team (each with its Worker) or alone with Worker{}; ends with a
// barrier, so every member sees all outputs. REQUIRES: 1 <= n <= ws.capacity(); ws made for this
// network.
void Forward(const Network& network, Workspace& ws, int n, const Worker& worker);

// Backward pass from ws.d_outputs(): writes the gradient of every parameter to `grads` (a flat
// buffer of layout().total_floats(); padding untouched). Uses the activations of the last Forward.
void Backward(const Network& network, Workspace& ws, int n, float* grads, const Worker& worker);

// Backward and the optimizer step in one pass: each block of weight gradient (8 columns) is applied
// while in cache, once the members of its half have read the old weights of those columns (on two
// threads that is its own member alone). Gives the same parameters, bit for bit, as Backward followed by optimizer.UpdateRange over the whole buffer. Call
// optimizer.FinishStep() once afterwards. REQUIRES: optimizer made for this layout.
void BackwardAndUpdate(Network& network, Workspace& ws, int n, AdaDelta& optimizer,
                       const Worker& worker);

// A whole training step: Forward, the loss gradient (DualLoss's, each member for the samples
// whose outputs it finished), BackwardAndUpdate, one barrier fewer than the three calls and the
// same bits. Adds no metrics (call DualLoss on ws.outputs() afterwards for them). actions, params: as DualLoss takes them.
void TrainStep(Network& network, Workspace& ws, int n, const uint8_t* actions, const float* params,
               const LossOptions& loss, AdaDelta& optimizer, const Worker& worker);

// Forward pass for inference alone (one thread): the same outputs, bit for bit, as Forward, with a
// product shaped for small batches; leaves the activations unspecified.
void ForwardOutputs(const Network& network, Workspace& ws, int n);

}  // namespace mimic::net
