#include "common/net/bf16_inference.h"

#include <algorithm>
#include <cstring>

#include "common/net/bf16_layer.h"

namespace mimic::net {

using bf16::kBlock;

const char* Bf16InferenceNet::Kernel() {
#if defined(__AVX512F__)
  return "avx512";
#elif defined(__AVX2__) && defined(__FMA__)
  return "avx2";
#else
  return "scalar";
#endif
}

Bf16InferenceNet::Bf16InferenceNet(const Network& network)
    : input_size_(network.spec().input_size) {
  const float* params = network.parameters();
  size_t words = 0, biases = 0;
  int widest = input_size_;
  for (const TowerLayout& t : network.layout().towers()) {
    Tower tower;
    tower.output_offset = t.spec.output_offset;
    tower.slope = t.spec.leaky_slope;
    for (const LayerLayout& l : t.layers) {
      Layer layer;
      layer.in = l.in;
      layer.out = l.out;
      layer.hidden = l.hidden;
      layer.weights = words;
      layer.bias = biases;
      words += bf16::PackedWords(l);
      biases += static_cast<size_t>(bf16::Blocks(l.out)) * kBlock;
      widest = std::max(widest, bf16::Blocks(l.out) * kBlock);
      tower.layers.push_back(layer);
    }
    towers_.push_back(std::move(tower));
  }
  weight_words_ = FloatBuffer((words + 1) / 2);
  bias_ = FloatBuffer(biases);
  size_t t_index = 0;
  for (const TowerLayout& t : network.layout().towers()) {
    for (size_t li = 0; li < t.layers.size(); ++li) {
      const Layer& layer = towers_[t_index].layers[li];
      bf16::Pack(params, t.layers[li], weights() + layer.weights, bias_.data() + layer.bias);
    }
    ++t_index;
  }
  // Whole blocks, so the second vector stays 64-byte aligned for the vector stores.
  scratch_stride_ = static_cast<size_t>((widest + kBlock - 1) / kBlock * kBlock);
  scratch_ = FloatBuffer(2 * scratch_stride_);
}

template <bool kScalar>
void Bf16InferenceNet::Run(const float* features, float* out) {
  for (const Tower& tower : towers_) {
    const float* x = features;
    for (size_t li = 0; li < tower.layers.size(); ++li) {
      const Layer& layer = tower.layers[li];
      float* y = scratch_.data() + (li % 2) * scratch_stride_;
      bf16::Forward<kScalar>(weights() + layer.weights, bias_.data() + layer.bias, layer.in,
                             layer.out, layer.hidden, tower.slope, x, y);
      if (!layer.hidden) std::memcpy(out + tower.output_offset, y, sizeof(float) * layer.out);
      x = y;
    }
  }
}

void Bf16InferenceNet::Outputs(const float* features, float* out) {
  Run<false>(features, out);
}

void Bf16InferenceNet::OutputsScalar(const float* features, float* out) {
  Run<true>(features, out);
}

Decision Bf16InferenceNet::Act(const float* features) {
  alignas(64) float outputs[kNumOutputs];
  Run<false>(features, outputs);
  return InferenceNet::Decide(outputs);
}

}  // namespace mimic::net
