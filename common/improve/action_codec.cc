#include "common/improve/action_codec.h"

#include <algorithm>
#include <cmath>

#include "common/net/inference.h"
#include "common/net/loss.h"
#include "common/world/action.h"

namespace mimic::improve {
using world::kParamRanges;

double HalfRange(int slot) {
  return 0.5 * (kParamRanges[slot].hi - kParamRanges[slot].lo);
}

float NormalizeParam(int slot, double value) {
  const double mid = 0.5 * (kParamRanges[slot].hi + kParamRanges[slot].lo);
  return static_cast<float>((value - mid) / HalfRange(slot));
}

double DenormalizeParam(int slot, float normalized) {
  const double mid = 0.5 * (kParamRanges[slot].hi + kParamRanges[slot].lo);
  return mid + double{normalized} * HalfRange(slot);
}

float InvertGradient(float d, float value, float lo, float hi) {
  const float width = hi - lo;
  if (d < 0.0f) return d * ((hi - value) / width);
  if (d > 0.0f) return d * ((value - lo) / width);
  return d;
}

void ActionWeights(const float* logits, float temperature, float* weights) {
  double most = logits[0] / temperature;
  for (int a = 1; a < kActionWeights; ++a) most = std::fmax(most, double{logits[a]} / temperature);
  double sum = 0.0;
  double e[kActionWeights];
  for (int a = 0; a < kActionWeights; ++a) {
    e[a] = std::exp(double{logits[a]} / temperature - most);
    sum += e[a];
  }
  for (int a = 0; a < kActionWeights; ++a) weights[a] = static_cast<float>(e[a] / sum);
}

void EncodeOutputs(const float* outputs, const net::OutputLayout& layout, const float* features,
                   const CodecOptions& options, float* action) {
  ActionWeights(outputs, options.temperature, action);
  const net::Decision d = net::InferenceNet::Decide(outputs, layout, features);
  for (int s = 0; s < net::kNumParams; ++s) {
    action[kActionWeights + s] = NormalizeParam(s, d.params[s]);
  }
}

void EncodeOutputsWithBins(const float* outputs, const net::OutputLayout& layout,
                           const float* features, const CodecOptions& options, int direction_bin,
                           int power_bin, float* scratch, float* action) {
  std::copy(outputs, outputs + layout.size(), scratch);
  // The forced bin's logit above every other's: Decide then decodes that bin with its own
  // residual (and turns the goal frame back into the body's), as it would had the network chosen
  // it.
  if (direction_bin >= 0) {
    float* logits = scratch + layout.bin_logits();
    std::fill(logits, logits + layout.kick_direction_bins, 0.0f);
    logits[direction_bin] = 1.0f;
  }
  if (power_bin >= 0) {
    float* logits = scratch + layout.power_bin_logits();
    std::fill(logits, logits + layout.kick_power_bins, 0.0f);
    logits[power_bin] = 1.0f;
  }
  EncodeOutputs(scratch, layout, features, options, action);
}

void OutputGradient(const float* outputs, const net::OutputLayout& layout, const float* d_action,
                    const CodecOptions& options, float* d_outputs) {
  std::fill(d_outputs, d_outputs + layout.size(), 0.0f);
  float p[kActionWeights];
  ActionWeights(outputs, options.temperature, p);
  double mean = 0.0;
  for (int a = 0; a < kActionWeights; ++a) mean += double{p[a]} * d_action[a];
  for (int a = 0; a < kActionWeights; ++a) {
    d_outputs[a] = static_cast<float>(double{p[a]} * (d_action[a] - mean) / options.temperature);
  }
  for (int s = 0; s < net::kNumParams; ++s) {
    const float d_param = static_cast<float>(d_action[kActionWeights + s] / HalfRange(s));
    const bool binned_direction = s == world::kKickDirection && layout.kick_direction_bins > 0;
    const bool binned_power = s == world::kKickPower && layout.kick_power_bins > 0;
    if (binned_direction || binned_power) {
      const int bins = binned_direction ? layout.kick_direction_bins : layout.kick_power_bins;
      const int logits = binned_direction ? layout.bin_logits() : layout.power_bin_logits();
      const int residuals =
          binned_direction ? layout.bin_residuals() : layout.power_bin_residuals();
      const double width = binned_direction ? layout.bin_width() : layout.power_bin_width();
      const int b = net::ChosenBin(outputs + logits, bins);
      float d = static_cast<float>(d_param * width);
      if (options.invert_gradients) d = InvertGradient(d, outputs[residuals + b], -0.5f, 0.5f);
      d_outputs[residuals + b] = d;
      continue;
    }
    float d = d_param;
    if (options.invert_gradients) {
      d = InvertGradient(d, outputs[kActionWeights + s], static_cast<float>(kParamRanges[s].lo),
                         static_cast<float>(kParamRanges[s].hi));
    }
    d_outputs[kActionWeights + s] = d;
  }
}

}  // namespace mimic::improve
