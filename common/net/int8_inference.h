// The fastest single-state inference: every hidden layer with 8-bit integer weights, the output
// layer in bfloat16 (bf16_layer.h), for actors that act with a mimic every cycle (DAgger) and
// evaluators.
//
// Why: at batch 1 a forward pass reads every weight once, so its time is the weights' bytes over
// the cache's bandwidth (about 64 bytes a nanosecond from L2 here). The paper's unified network
// holds 0.69 M weights: 2.7 MB in float32, 1.4 MB in bfloat16 (more than a 1 MB L2), 0.70 MB here,
// which stays in L2 between calls. The output layer stays bfloat16 because its outputs are the
// action's parameters, in degrees and power units; it is under 1% of the weights. The features are
// quantized like any activation (65,536 steps over their range); docs/BENCHMARKS.md and
// docs/RESULTS.md measure what the quantization costs in decisions and goals.
//
// Arithmetic of an int8 layer (units u, inputs p; all integer sums are exact):
//   weights   per unit u: scale w_u = max_p |W(u,p)| / 127, W8(u,p) = round(W(u,p) / w_u), |W8| <=
//   127 inputs    per call: lo = min_p x_p, hi = max_p x_p, a = (hi - lo) / 65535,
//             X16(p) = round((x_p - lo) / a), in [0, 65535] (all 0 when hi == lo), split into its
//             high byte H(p) and low byte L(p)
//   output    x_p = lo + a X16(p), so with R_u = sum_p W8(u,p) and the byte sums
//             SH_u = sum_p H(p) W8(u,p), SL_u = sum_p L(p) W8(u,p):
//             z_u = w_u (a (256 SH_u + SL_u) + lo R_u) + b_u, evaluated as three fmas from b_u
//             (R_u, then SL_u, then SH_u), then leaky ReLU
// Rounding is to nearest even. The unsigned-times-signed byte products are what AVX-512 VNNI's
// vpdpbusd sums, four per 32-bit lane; each weight vector, loaded once, meets both bytes. Why 16
// bits for the inputs: with 8 (256 codes over the range) a trained snapshot that scored 68.8% on
// the empty goal scored 54.5%; with 16 it scores as the exact network does (docs/RESULTS.md). The
// weights keep 8 bits, so the bytes read per call stay one per weight. The AVX-512 VNNI and
// portable kernels give the same bits (integer sums are exact; the float steps are the same
// operations in the same order).
//
// Layout of an int8 layer: blocks of 16 units, inputs in groups of 4 (zero weights pad the last);
// a group's weights for one block are 64 bytes, unit k's 4 bytes at 4k. Blocks are stored in runs
// of 8 (the last run shorter), a run's groups in input order and each group's blocks side by side,
// so a pass over one run reads its bytes in order.
//
// Thread safety: Act uses the instance's scratch: one instance per thread.
#pragma once

#include <cstdint>
#include <vector>

#include "common/net/buffer.h"
#include "common/net/inference.h"
#include "common/net/network.h"

namespace mimic::net {

class Int8InferenceNet {
 public:
  explicit Int8InferenceNet(const Network& network);

  int input_size() const { return input_size_; }
  // The int8 kernel compiled in: "avx512-vnni" or "scalar" (the bfloat16 layers' is
  // Bf16InferenceNet::Kernel()).
  static const char* Kernel();
  // Bytes of weights, scales and biases one call reads.
  size_t weight_bytes() const { return weight_bytes_; }

  // features: input_size() finite floats (the feature extractor's always are).
  Decision Act(const float* features);
  // The raw outputs (4 logits, then 6 unclamped parameters) of one state: kNumOutputs floats.
  void Outputs(const float* features, float* out);
  // The same with the portable scalar kernels (tests compare the two bit for bit).
  void OutputsScalar(const float* features, float* out);

  // Whether layer `layer` of tower `tower` runs in int8; for one that does, its quantized weight
  // W8(u, p) and unit scale w_u (tests rebuild the arithmetic from them).
  bool IsInt8(int tower, int layer) const;
  int8_t QuantizedWeight(int tower, int layer, int u, int p) const;
  float UnitScale(int tower, int layer, int u) const;

 private:
  struct Layer {
    int in = 0, out = 0;
    bool hidden = true;
    bool int8 = false;
    size_t weights = 0;  // bfloat16: offset in bf16_ (uint16 words); int8: offset in int8_ (bytes)
    size_t bias = 0;     // offset in bias_ (padded to 32 floats)
    size_t unit = 0;     // int8: offset in scale_ and row_sum_ (padded to 16)
  };
  struct Tower {
    std::vector<Layer> layers;
    int output_offset = 0;
    float slope = 0.01f;
  };
  template <bool kScalar>
  void Run(const float* features, float* out);
  template <bool kScalar>
  void ForwardInt8(const Layer& layer, float slope, const float* x, float* y);
  size_t ByteOffset(const Layer& layer, int u, int p) const;

  int input_size_ = 0;
  size_t weight_bytes_ = 0;
  std::vector<Tower> towers_;
  // bfloat16 words and int8 bytes live in float buffers for their 64-byte alignment.
  uint16_t* bf16() { return reinterpret_cast<uint16_t*>(bf16_words_.data()); }
  int8_t* int8() { return reinterpret_cast<int8_t*>(int8_words_.data()); }
  const int8_t* int8() const { return reinterpret_cast<const int8_t*>(int8_words_.data()); }
  FloatBuffer bf16_words_;
  FloatBuffer int8_words_;
  FloatBuffer bias_;
  FloatBuffer scale_;             // w_u per int8 unit
  std::vector<int32_t> row_sum_;  // sum_p W8(u, p) per int8 unit
  FloatBuffer scratch_;           // two activation vectors
  size_t scratch_stride_ = 0;
  // The current int8 layer's input codes X16, high bytes then (at codes_stride_) low bytes, each
  // padded to groups of 4; its integer sums over each, high then (at sums_stride_) low.
  std::vector<uint8_t> codes_;
  size_t codes_stride_ = 0;
  std::vector<int32_t> sums_;
  size_t sums_stride_ = 0;
};

}  // namespace mimic::net
