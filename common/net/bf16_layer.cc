#include "common/net/bf16_layer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif

// GCC 12 warns that the shift and max intrinsics read an uninitialised operand (its bug 105593,
// the intrinsics' internal _mm512_undefined_*); nothing here is read uninitialised.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

namespace mimic::net {
namespace {

using bf16::kBlock;

// std::max(z, z * slope), as network.cc's Leaky.
inline float Leaky(float z, float slope) {
  return std::max(z, z * slope);
}

// Unit u of a block from its weight words: low half for u < 16, high half otherwise.
inline float WeightOf(const uint16_t* block_p, int u) {
  return FromBf16(block_p[u < 16 ? 2 * u : 2 * (u - 16) + 1]);
}

}  // namespace

uint16_t ToBf16(float value) {
  uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  if (std::isnan(value)) return static_cast<uint16_t>((bits >> 16) | 0x40);  // stays a NaN
  const uint32_t rounding = 0x7FFF + ((bits >> 16) & 1);
  return static_cast<uint16_t>((bits + rounding) >> 16);
}

float FromBf16(uint16_t value) {
  const uint32_t bits = static_cast<uint32_t>(value) << 16;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

namespace bf16 {

void Pack(const float* params, const LayerLayout& l, uint16_t* weights, float* bias) {
  for (int u = 0; u < l.out; ++u) {
    const int b = u / kBlock, k = u % kBlock;
    const int word = k < 16 ? 2 * k : 2 * (k - 16) + 1;
    for (int p = 0; p < l.in; ++p) {
      // Network weights are column-major (out x in): W(u, p) at u + p * out.
      const float w = params[l.weight_offset + static_cast<size_t>(p) * l.out + u];
      weights[(static_cast<size_t>(b) * l.in + p) * kBlock + word] = ToBf16(w);
    }
    bias[u] = params[l.bias_offset + u];
  }
}

template <bool kScalar>
void Forward(const uint16_t* w, const float* bias, int in, int out, bool hidden, float slope_value,
             const float* x, float* y) {
  const int blocks = Blocks(out);
  const size_t block_words = static_cast<size_t>(in) * kBlock;
  int b = 0;
  if constexpr (!kScalar) {
#if defined(__AVX512F__)
    // Four blocks (128 units, 8 accumulators) per pass over the inputs.
    const __m512i high = _mm512_set1_epi32(static_cast<int>(0xFFFF0000u));
    const __m512 slope = _mm512_set1_ps(slope_value);
    for (; b < blocks; b += 4) {
      const int nb = std::min(4, blocks - b);
      __m512 acc[8];
      for (__m512& a : acc) a = _mm512_setzero_ps();
      const uint16_t* wb = w + static_cast<size_t>(b) * block_words;
      if (nb == 4) {
        for (int p = 0; p < in; ++p) {
          const __m512 xp = _mm512_set1_ps(x[p]);
          for (int j = 0; j < 4; ++j) {
            const __m512i raw = _mm512_load_si512(wb + j * block_words + p * kBlock);
            acc[2 * j] =
                _mm512_fmadd_ps(_mm512_castsi512_ps(_mm512_slli_epi32(raw, 16)), xp, acc[2 * j]);
            acc[2 * j + 1] = _mm512_fmadd_ps(_mm512_castsi512_ps(_mm512_and_si512(raw, high)), xp,
                                             acc[2 * j + 1]);
          }
        }
      } else {
        for (int p = 0; p < in; ++p) {
          const __m512 xp = _mm512_set1_ps(x[p]);
          for (int j = 0; j < nb; ++j) {
            const __m512i raw = _mm512_load_si512(wb + j * block_words + p * kBlock);
            acc[2 * j] =
                _mm512_fmadd_ps(_mm512_castsi512_ps(_mm512_slli_epi32(raw, 16)), xp, acc[2 * j]);
            acc[2 * j + 1] = _mm512_fmadd_ps(_mm512_castsi512_ps(_mm512_and_si512(raw, high)), xp,
                                             acc[2 * j + 1]);
          }
        }
      }
      for (int v = 0; v < 2 * nb; ++v) {
        const int u0 = b * kBlock + 16 * v;
        __m512 z = _mm512_add_ps(acc[v], _mm512_load_ps(bias + u0));
        if (hidden) z = _mm512_max_ps(_mm512_mul_ps(z, slope), z);
        _mm512_store_ps(y + u0, z);
      }
    }
#elif defined(__AVX2__) && defined(__FMA__)
    // Two blocks (64 units, 8 accumulators) per pass over the inputs.
    const __m256i high = _mm256_set1_epi32(static_cast<int>(0xFFFF0000u));
    const __m256 slope = _mm256_set1_ps(slope_value);
    for (; b < blocks; b += 2) {
      const int nb = std::min(2, blocks - b);
      __m256 acc[8];  // per block: units 0-7, 16-23, 8-15, 24-31
      for (__m256& a : acc) a = _mm256_setzero_ps();
      const uint16_t* wb = w + static_cast<size_t>(b) * block_words;
      for (int p = 0; p < in; ++p) {
        const __m256 xp = _mm256_set1_ps(x[p]);
        for (int j = 0; j < nb; ++j) {
          const uint16_t* q = wb + j * block_words + p * kBlock;
          const __m256i lo = _mm256_load_si256(reinterpret_cast<const __m256i*>(q));
          const __m256i hi = _mm256_load_si256(reinterpret_cast<const __m256i*>(q + 16));
          acc[4 * j] =
              _mm256_fmadd_ps(_mm256_castsi256_ps(_mm256_slli_epi32(lo, 16)), xp, acc[4 * j]);
          acc[4 * j + 1] =
              _mm256_fmadd_ps(_mm256_castsi256_ps(_mm256_and_si256(lo, high)), xp, acc[4 * j + 1]);
          acc[4 * j + 2] =
              _mm256_fmadd_ps(_mm256_castsi256_ps(_mm256_slli_epi32(hi, 16)), xp, acc[4 * j + 2]);
          acc[4 * j + 3] =
              _mm256_fmadd_ps(_mm256_castsi256_ps(_mm256_and_si256(hi, high)), xp, acc[4 * j + 3]);
        }
      }
      for (int j = 0; j < nb; ++j) {
        static constexpr int kFirstUnit[4] = {0, 16, 8, 24};
        for (int v = 0; v < 4; ++v) {
          const int u0 = (b + j) * kBlock + kFirstUnit[v];
          __m256 z = _mm256_add_ps(acc[4 * j + v], _mm256_load_ps(bias + u0));
          if (hidden) z = _mm256_max_ps(_mm256_mul_ps(z, slope), z);
          _mm256_store_ps(y + u0, z);
        }
      }
    }
#endif
  }
  for (; b < blocks; ++b) {  // the scalar kernel (and the portable build)
    const uint16_t* wb = w + static_cast<size_t>(b) * block_words;
    for (int k = 0; k < kBlock; ++k) {
      float acc = 0.0f;
      for (int p = 0; p < in; ++p) acc = std::fma(WeightOf(wb + p * kBlock, k), x[p], acc);
      const float z = acc + bias[b * kBlock + k];
      y[b * kBlock + k] = hidden ? Leaky(z, slope_value) : z;
    }
  }
}

template void Forward<false>(const uint16_t*, const float*, int, int, bool, float, const float*,
                             float*);
template void Forward<true>(const uint16_t*, const float*, int, int, bool, float, const float*,
                            float*);

}  // namespace bf16

}  // namespace mimic::net
