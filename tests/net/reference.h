// A plain double-precision forward pass and dual loss, written apart from the Eigen code, for
// checking it: the engine's outputs against RefOutputs, its gradients against finite differences
// of RefLoss.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "common/core/rng.h"
#include "common/net/loss.h"
#include "common/net/network.h"

namespace mimic::net::testing {

struct RefBatch {
  int n = 0;
  std::vector<float> features;  // n x input_size, one sample after another
  std::vector<uint8_t> actions;
  std::vector<float> params;  // n x 6
};

inline RefBatch RandomBatch(int input_size, int n, uint64_t seed, double param_scale = 1.0) {
  Rng rng(seed);
  RefBatch b;
  b.n = n;
  for (int i = 0; i < n * input_size; ++i)
    b.features.push_back(static_cast<float>(rng.Uniform(-1, 1)));
  for (int i = 0; i < n; ++i) b.actions.push_back(static_cast<uint8_t>(rng.UniformInt(4)));
  for (int i = 0; i < n * 6; ++i) {
    b.params.push_back(static_cast<float>(param_scale * rng.Uniform(-1, 1)));
  }
  return b;
}

// The network's parameters as doubles, in its flat layout.
inline std::vector<double> ParamsOf(const Network& net) {
  const size_t n = net.layout().total_floats();
  return std::vector<double>(net.parameters(), net.parameters() + n);
}

// Outputs (4 logits, 6 parameters, then any kick-direction bins, then any kick-power bins) of
// sample j.
inline std::vector<double> RefOutputs(const Network& net, const std::vector<double>& p,
                                      const RefBatch& b, int j) {
  const int in0 = net.spec().input_size;
  std::vector<double> out(
      static_cast<size_t>(10 + 2 * net.spec().kick_direction_bins + 2 * net.spec().kick_power_bins),
      0.0);
  for (const TowerLayout& tower : net.layout().towers()) {
    std::vector<double> h(b.features.begin() + static_cast<long>(j) * in0,
                          b.features.begin() + static_cast<long>(j + 1) * in0);
    for (const LayerLayout& layer : tower.layers) {
      std::vector<double> z(static_cast<size_t>(layer.out));
      for (int r = 0; r < layer.out; ++r) {
        double s = p[layer.bias_offset + r];
        for (int c = 0; c < layer.in; ++c) {
          s += p[layer.weight_offset + static_cast<size_t>(c) * layer.out + r] * h[c];
        }
        if (layer.hidden && s <= 0.0) s *= tower.spec.leaky_slope;
        z[r] = s;
      }
      h = z;
    }
    for (size_t r = 0; r < h.size(); ++r) out[tower.spec.output_offset + r] = h[r];
  }
  return out;
}

inline int RefOwner(int slot) {
  return slot < 2 ? 0 : slot == 2 ? 1 : slot == 3 ? 2 : 3;
}

// An angle onto [-180, 180) through atan2 (apart from the engine's fmod).
inline double RefWrap(double deg) {
  const double rad = deg * M_PI / 180.0;
  const double w = std::atan2(std::sin(rad), std::cos(rad)) * 180.0 / M_PI;
  return w >= 180.0 ? w - 360.0 : w;
}

// beta (L_A + L_B) + (1 - beta) L_P over the batch, straight from the paper's equations, with the
// slot weights and circular directions of LossOptions (the circle through atan2, not fmod) and,
// for a network with kick-direction (or kick-power) bins, the bin's cross-entropy and residual
// (loss.h).
inline double RefLoss(const Network& net, const std::vector<double>& p, const RefBatch& b,
                      const LossOptions& options) {
  const double beta = options.beta;
  const int bins = net.spec().kick_direction_bins;
  const int power_bins = net.spec().kick_power_bins;
  const int power_at = 10 + 2 * bins;  // the power bins' logits, then their residuals
  double la = 0.0, lp = 0.0;
  for (int j = 0; j < b.n; ++j) {
    const std::vector<double> o = RefOutputs(net, p, b, j);
    double z = 0.0;
    for (int k = 0; k < 4; ++k) z += std::exp(o[k]);
    la -= std::log(std::exp(o[b.actions[j]]) / z);
    for (int s = 0; s < 6; ++s) {
      if (RefOwner(s) != b.actions[j]) continue;
      if (s == 5 && bins > 0) {
        const double width = 360.0 / bins;
        const double place = (RefWrap(b.params[j * 6 + 5]) + 180.0) / width;
        const int bin = static_cast<int>(std::floor(place));
        double zb = 0.0;
        for (int k = 0; k < bins; ++k) zb += std::exp(o[10 + k]);
        la -= std::log(std::exp(o[10 + bin]) / zb);
        const double e = width * (o[10 + bins + bin] - (place - bin - 0.5));
        lp += options.param_weight[s] * e * e;
        continue;
      }
      if (s == 4 && power_bins > 0) {
        const double width = 100.0 / power_bins;
        const double place = std::min(std::max(double{b.params[j * 6 + 4]}, 0.0), 100.0) / width;
        const int bin = std::min(static_cast<int>(std::floor(place)), power_bins - 1);
        double zb = 0.0;
        for (int k = 0; k < power_bins; ++k) zb += std::exp(o[power_at + k]);
        la -= std::log(std::exp(o[power_at + bin]) / zb);
        const double target = std::min(std::max(place - bin - 0.5, -0.5), 0.5);
        const double e = width * (o[power_at + power_bins + bin] - target);
        lp += options.param_weight[s] * e * e;
        continue;
      }
      double e = o[4 + s] - b.params[j * 6 + s];
      const bool direction = s == 1 || s == 2 || s == 3 || s == 5;
      if (options.circular_directions && direction) {
        const double rad = e * M_PI / 180.0;
        e = std::atan2(std::sin(rad), std::cos(rad)) * 180.0 / M_PI;
        const double excess = std::fabs(o[4 + s]) - 180.0;
        if (excess > 0) lp += kCircleAnchor * excess * excess;  // halved with lp below
      }
      lp += options.param_weight[s] * e * e;
    }
  }
  la /= b.n;
  lp /= 2.0 * b.n;
  return beta * la + (1.0 - beta) * lp;
}

}  // namespace mimic::net::testing
