#include "common/net/single_state.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "common/net/bf16_layer.h"

#if defined(__AVX512VNNI__) && defined(__AVX512F__)
#include <immintrin.h>
#define MIMIC_INT8_VNNI 1
#endif

// GCC 12 warns that the intrinsics read an uninitialised operand (its bug 105593, the intrinsics'
// internal _mm512_undefined_*); nothing here is read uninitialised.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

namespace mimic::net {
namespace {

constexpr int kUnits = 16;  // units per int8 block (one 512-bit vector of int32 sums)
constexpr int kRun = 8;     // blocks per run (16 accumulators in flight: 8 per code byte)

int Groups(int in) {
  return (in + 3) / 4;
}
int Blocks16(int out) {
  return (out + kUnits - 1) / kUnits;
}
size_t Int8Bytes(int in, int out) {
  return static_cast<size_t>(Blocks16(out)) * kUnits * 4 * static_cast<size_t>(Groups(in));
}

#if defined(MIMIC_INT8_VNNI)
// One run of kBlocks blocks over both bytes of the inputs' codes: high[16 j + k] = sum_p
// high_codes[p] W8(unit 16 j + k, p), and low[] the same over low_codes. The block count is a
// template argument so the accumulators stay in registers; each weight vector is loaded once.
template <int kBlocks>
void VnniRun(const uint8_t* high_codes, const uint8_t* low_codes, const int8_t* run, int groups,
             int32_t* high, int32_t* low) {
  __m512i acc_high[kBlocks], acc_low[kBlocks];
  for (int j = 0; j < kBlocks; ++j) acc_high[j] = acc_low[j] = _mm512_setzero_si512();
  for (int q = 0; q < groups; ++q) {
    int32_t four_high, four_low;
    std::memcpy(&four_high, high_codes + 4 * q, 4);
    std::memcpy(&four_low, low_codes + 4 * q, 4);
    const __m512i xh = _mm512_set1_epi32(four_high), xl = _mm512_set1_epi32(four_low);
    const int8_t* wq = run + static_cast<size_t>(q) * kBlocks * 64;
    for (int j = 0; j < kBlocks; ++j) {
      const __m512i wj = _mm512_load_si512(wq + j * 64);
      acc_high[j] = _mm512_dpbusd_epi32(acc_high[j], xh, wj);
      acc_low[j] = _mm512_dpbusd_epi32(acc_low[j], xl, wj);
    }
  }
  for (int j = 0; j < kBlocks; ++j) {
    _mm512_storeu_si512(high + j * kUnits, acc_high[j]);
    _mm512_storeu_si512(low + j * kUnits, acc_low[j]);
  }
}

using VnniRunFn = void (*)(const uint8_t*, const uint8_t*, const int8_t*, int, int32_t*, int32_t*);
// kVnniRuns[n] runs n blocks.
constexpr VnniRunFn kVnniRuns[kRun + 1] = {nullptr,    VnniRun<1>, VnniRun<2>,
                                           VnniRun<3>, VnniRun<4>, VnniRun<5>,
                                           VnniRun<6>, VnniRun<7>, VnniRun<8>};
#endif

}  // namespace

const char* SingleStateNet::Bf16Kernel() {
#if defined(__AVX512F__)
  return "avx512";
#elif defined(__AVX2__) && defined(__FMA__)
  return "avx2";
#else
  return "scalar";
#endif
}

const char* SingleStateNet::Int8Kernel() {
#if defined(MIMIC_INT8_VNNI)
  return "avx512-vnni";
#else
  return "scalar";
#endif
}

size_t SingleStateNet::ByteOffset(const Layer& layer, int u, int p) const {
  const int b = u / kUnits, k = u % kUnits, q = p / 4, i = p % 4;
  const int run = b / kRun, j = b % kRun;
  const int run_blocks = std::min(kRun, Blocks16(layer.out) - run * kRun);
  const size_t groups = static_cast<size_t>(Groups(layer.in));
  return layer.weights + static_cast<size_t>(run) * kRun * groups * 64 +
         (static_cast<size_t>(q) * run_blocks + j) * 64 + static_cast<size_t>(k) * 4 + i;
}

SingleStateNet::SingleStateNet(const Network& network, bool int8_hidden)
    : input_size_(network.spec().input_size), output_layout_(network.spec().outputs()) {
  const float* params = network.parameters();
  size_t words = 0, bytes = 0, biases = 0, units = 0;
  int widest = input_size_;
  for (const TowerLayout& t : network.layout().towers()) {
    Tower tower;
    tower.output_offset = t.spec.output_offset;
    tower.slope = t.spec.leaky_slope;
    for (size_t li = 0; li < t.layers.size(); ++li) {
      const LayerLayout& l = t.layers[li];
      Layer layer;
      layer.in = l.in;
      layer.out = l.out;
      layer.hidden = l.hidden;
      // The output layer stays bfloat16 in both: it gives the action's parameters.
      layer.int8 = int8_hidden && l.hidden;
      layer.bias = biases;
      if (layer.int8) {
        layer.weights = bytes;
        layer.unit = units;
        bytes += Int8Bytes(l.in, l.out);
        units += static_cast<size_t>(Blocks16(l.out)) * kUnits;
        weight_bytes_ += Int8Bytes(l.in, l.out) + static_cast<size_t>(l.out) * 8;
      } else {
        layer.weights = words;
        words += bf16::PackedWords(l);
        weight_bytes_ += bf16::PackedWords(l) * 2;
      }
      weight_bytes_ += static_cast<size_t>(l.out) * sizeof(float);
      biases += static_cast<size_t>(bf16::Blocks(l.out)) * bf16::kBlock;
      widest = std::max(widest, bf16::Blocks(l.out) * bf16::kBlock);
      tower.layers.push_back(layer);
    }
    towers_.push_back(std::move(tower));
  }
  bf16_words_ = FloatBuffer((words + 1) / 2);
  int8_words_ = FloatBuffer((bytes + 3) / 4);
  bias_ = FloatBuffer(biases);
  scale_ = FloatBuffer(units);
  row_sum_.assign(units, 0);
  for (size_t ti = 0; ti < towers_.size(); ++ti) {
    const TowerLayout& t = network.layout().towers()[ti];
    for (size_t li = 0; li < t.layers.size(); ++li) {
      const LayerLayout& l = t.layers[li];
      const Layer& layer = towers_[ti].layers[li];
      if (!layer.int8) {
        bf16::Pack(params, l, bf16() + layer.weights, bias_.data() + layer.bias);
        continue;
      }
      for (int u = 0; u < l.out; ++u) {
        // Network weights are column-major (out x in): W(u, p) at u + p * out.
        auto weight = [&](int p) {
          return params[l.weight_offset + static_cast<size_t>(p) * l.out + u];
        };
        float largest = 0.0f;
        for (int p = 0; p < l.in; ++p) largest = std::max(largest, std::fabs(weight(p)));
        const float scale = largest > 0.0f ? largest / 127.0f : 0.0f;
        const float inverse = largest > 0.0f ? 127.0f / largest : 0.0f;
        int32_t sum = 0;
        for (int p = 0; p < l.in; ++p) {
          const float code = std::clamp(std::nearbyint(weight(p) * inverse), -127.0f, 127.0f);
          int8()[ByteOffset(layer, u, p)] = static_cast<int8_t>(code);
          sum += static_cast<int32_t>(code);
        }
        scale_[layer.unit + u] = scale;
        row_sum_[layer.unit + u] = sum;
        bias_[layer.bias + u] = params[l.bias_offset + u];
      }
    }
  }
  scratch_stride_ = static_cast<size_t>(bf16::Blocks(widest) * bf16::kBlock);
  scratch_ = FloatBuffer(2 * scratch_stride_);
  codes_stride_ = static_cast<size_t>(Groups(widest)) * 4;
  codes_.assign(2 * codes_stride_, 0);
  sums_stride_ = static_cast<size_t>(Blocks16(widest)) * kUnits;
  sums_.assign(2 * sums_stride_, 0);
}

bool SingleStateNet::IsInt8(int tower, int layer) const {
  return towers_[static_cast<size_t>(tower)].layers[static_cast<size_t>(layer)].int8;
}

int8_t SingleStateNet::QuantizedWeight(int tower, int layer, int u, int p) const {
  const Layer& l = towers_[static_cast<size_t>(tower)].layers[static_cast<size_t>(layer)];
  return int8()[ByteOffset(l, u, p)];
}

float SingleStateNet::UnitScale(int tower, int layer, int u) const {
  const Layer& l = towers_[static_cast<size_t>(tower)].layers[static_cast<size_t>(layer)];
  return scale_[l.unit + static_cast<size_t>(u)];
}

template <bool kScalar>
void SingleStateNet::ForwardInt8(const Layer& layer, float slope, const float* x, float* y) {
  // The input's codes: the same bits from both kernels (min and max are exact in any order, and
  // the vector conversion rounds to nearest even as std::nearbyint does).
  float lo = x[0], hi = x[0];
  int p0 = 0;
  if constexpr (!kScalar) {
#if defined(MIMIC_INT8_VNNI)
    __m512 bottom = _mm512_set1_ps(x[0]), top = bottom;
    for (; p0 + 16 <= layer.in; p0 += 16) {
      const __m512 v = _mm512_loadu_ps(x + p0);
      bottom = _mm512_min_ps(bottom, v);
      top = _mm512_max_ps(top, v);
    }
    lo = _mm512_reduce_min_ps(bottom);
    hi = _mm512_reduce_max_ps(top);
#endif
  }
  for (int p = p0; p < layer.in; ++p) {
    lo = std::min(lo, x[p]);
    hi = std::max(hi, x[p]);
  }
  const float a = hi > lo ? (hi - lo) / 65535.0f : 0.0f;
  const float inverse = hi > lo ? 65535.0f / (hi - lo) : 0.0f;
  uint8_t* high_codes = codes_.data();
  uint8_t* low_codes = codes_.data() + codes_stride_;
  p0 = 0;
  if constexpr (!kScalar) {
#if defined(MIMIC_INT8_VNNI)
    const __m512 offset = _mm512_set1_ps(lo), scale = _mm512_set1_ps(inverse),
                 zero = _mm512_setzero_ps(), top = _mm512_set1_ps(65535.0f);
    const __m512i byte = _mm512_set1_epi32(255);
    for (; p0 + 16 <= layer.in; p0 += 16) {
      const __m512 v = _mm512_mul_ps(_mm512_sub_ps(_mm512_loadu_ps(x + p0), offset), scale);
      const __m512i c = _mm512_cvtps_epi32(_mm512_min_ps(_mm512_max_ps(v, zero), top));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(high_codes + p0),
                       _mm512_cvtepi32_epi8(_mm512_srli_epi32(c, 8)));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(low_codes + p0),
                       _mm512_cvtepi32_epi8(_mm512_and_si512(c, byte)));
    }
#endif
  }
  for (int p = p0; p < layer.in; ++p) {
    // max(0, v) then min, as the vector path: a NaN becomes 0, never an undefined conversion.
    const float v = (x[p] - lo) * inverse;
    const float c = std::nearbyint(std::min(std::max(0.0f, v), 65535.0f));
    const int code = static_cast<int>(c);
    high_codes[p] = static_cast<uint8_t>(code >> 8);
    low_codes[p] = static_cast<uint8_t>(code & 255);
  }
  const int groups = Groups(layer.in);
  for (int p = layer.in; p < groups * 4; ++p) high_codes[p] = low_codes[p] = 0;  // weights 0

  // The integer sums over each byte of the codes: sum_p X16(p) W8(u, p) is 256 high + low.
  const int blocks = Blocks16(layer.out);
  const int8_t* w = int8() + layer.weights;
  int32_t* high = sums_.data();
  int32_t* low = sums_.data() + sums_stride_;
  int run = 0;
  if constexpr (!kScalar) {
#if defined(MIMIC_INT8_VNNI)
    for (; run * kRun < blocks; ++run) {
      const int nb = std::min(kRun, blocks - run * kRun);
      const int8_t* wr = w + static_cast<size_t>(run) * kRun * groups * 64;
      const int first = run * kRun * kUnits;
      kVnniRuns[nb](high_codes, low_codes, wr, groups, high + first, low + first);
    }
#endif
  }
  for (; run * kRun < blocks; ++run) {  // the portable kernel
    const int nb = std::min(kRun, blocks - run * kRun);
    const int8_t* wr = w + static_cast<size_t>(run) * kRun * groups * 64;
    const int first = run * kRun * kUnits;
    std::fill(high + first, high + first + nb * kUnits, 0);
    std::fill(low + first, low + first + nb * kUnits, 0);
    for (int q = 0; q < groups; ++q) {
      for (int j = 0; j < nb; ++j) {
        const int8_t* wb = wr + (static_cast<size_t>(q) * nb + j) * 64;
        for (int k = 0; k < kUnits; ++k) {
          int32_t dh = 0, dl = 0;
          for (int i = 0; i < 4; ++i) {
            dh += static_cast<int32_t>(high_codes[4 * q + i]) * wb[4 * k + i];
            dl += static_cast<int32_t>(low_codes[4 * q + i]) * wb[4 * k + i];
          }
          high[first + j * kUnits + k] += dh;
          low[first + j * kUnits + k] += dl;
        }
      }
    }
  }

  // Back to floats, shared by both kernels: x_p = lo + a X16(p), so
  // sum_p W(u, p) x_p = w_u (a (256 high_u + low_u) + lo sum_p W8(u, p)).
  const float* scale = scale_.data() + layer.unit;
  const int32_t* row_sum = row_sum_.data() + layer.unit;
  const float* bias = bias_.data() + layer.bias;
  for (int u = 0; u < layer.out; ++u) {
    const float step = a * scale[u];
    float z = std::fma(static_cast<float>(row_sum[u]), lo * scale[u], bias[u]);
    z = std::fma(static_cast<float>(low[u]), step, z);
    z = std::fma(static_cast<float>(high[u]), 256.0f * step, z);
    y[u] = std::max(z, z * slope);  // every int8 layer is hidden
  }
}

template <bool kScalar>
void SingleStateNet::Run(const float* features, float* out) {
  for (const Tower& tower : towers_) {
    const float* x = features;
    for (size_t li = 0; li < tower.layers.size(); ++li) {
      const Layer& layer = tower.layers[li];
      float* y = scratch_.data() + (li % 2) * scratch_stride_;
      if (layer.int8) {
        ForwardInt8<kScalar>(layer, tower.slope, x, y);
      } else {
        bf16::Forward<kScalar>(bf16() + layer.weights, bias_.data() + layer.bias, layer.in,
                               layer.out, layer.hidden, tower.slope, x, y);
      }
      if (!layer.hidden) std::memcpy(out + tower.output_offset, y, sizeof(float) * layer.out);
      x = y;
    }
  }
}

void SingleStateNet::Outputs(const float* features, float* out) {
  Run<false>(features, out);
}

void SingleStateNet::OutputsScalar(const float* features, float* out) {
  Run<true>(features, out);
}

Decision SingleStateNet::Act(const float* features) {
  alignas(64) float outputs[kMaxOutputs];
  Run<false>(features, outputs);
  return InferenceNet::Decide(outputs, output_layout_, features);
}

}  // namespace mimic::net
