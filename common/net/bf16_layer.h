// One layer of the single-state kernels with its weights in bfloat16: the rounding, the packing and
// the forward pass that Bf16InferenceNet runs for every layer and Int8InferenceNet for the output
// layer. See bf16_inference.h for the layout and the arithmetic.
#pragma once

#include <cstddef>
#include <cstdint>

#include "common/net/network.h"

namespace mimic::net {

// Round to nearest even, NaN kept a NaN.
uint16_t ToBf16(float value);
float FromBf16(uint16_t value);

namespace bf16 {

constexpr int kBlock = 32;  // units per block

inline int Blocks(int units) {
  return (units + kBlock - 1) / kBlock;
}
// uint16 words one layer's packed weights take.
inline size_t PackedWords(const LayerLayout& l) {
  return static_cast<size_t>(Blocks(l.out)) * kBlock * static_cast<size_t>(l.in);
}

// Rounds layer l of `params` (Network's column-major weights) into `weights` (PackedWords(l)
// words) and copies its biases into `bias` (Blocks(l.out) * 32 floats, zero padded).
void Pack(const float* params, const LayerLayout& l, uint16_t* weights, float* bias);

// y = the layer's output of x (in floats), leaky ReLU after a hidden layer; y holds
// Blocks(out) * 32 floats, 64-byte aligned. kScalar picks the portable kernel (same bits).
template <bool kScalar>
void Forward(const uint16_t* weights, const float* bias, int in, int out, bool hidden, float slope,
             const float* x, float* y);

}  // namespace bf16
}  // namespace mimic::net
