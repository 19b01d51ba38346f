// The single-state inference engine behind Bf16InferenceNet and Int8InferenceNet: the layers of a
// network packed for batch 1, each run in bfloat16 (bf16_layer.h) or int8, with two activation
// vectors of scratch. bf16_inference.h and int8_inference.h document the two arithmetics and
// layouts; this class holds what they share (the layer walk, the buffers, Act and Outputs).
//
// Thread safety: Act uses the instance's scratch: one instance per thread.
#pragma once

#include <cstdint>
#include <vector>

#include "common/net/buffer.h"
#include "common/net/inference.h"
#include "common/net/network.h"

namespace mimic::net {

class SingleStateNet {
 public:
  // int8_hidden: the hidden layers in int8 (Int8InferenceNet); otherwise every layer bfloat16
  // (Bf16InferenceNet).
  SingleStateNet(const Network& network, bool int8_hidden);

  int input_size() const { return input_size_; }
  // The kernels compiled in: bfloat16 "avx512", "avx2" or "scalar"; int8 "avx512-vnni" or
  // "scalar".
  static const char* Bf16Kernel();
  static const char* Int8Kernel();
  // Bytes of weights, scales and biases one call reads.
  size_t weight_bytes() const { return weight_bytes_; }

  // features: input_size() finite floats (the feature extractor's always are).
  Decision Act(const float* features);
  // The raw outputs of one state (4 logits, 6 unclamped parameters, then any kick-direction
  // bins): the network's OutputLayout::size() floats.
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
    bool int8 = false;   // else bfloat16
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
  OutputLayout output_layout_;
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
