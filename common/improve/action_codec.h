// Between the mimic network's outputs and the critic's action input (critic.h), both ways.
//
// Forward (EncodeOutputs): the action weights are softmax(logits / T), the mimic's own
// probabilities (its logits are unbounded, PA-DDPG's four action outputs were bounded in [-1, 1];
// the softmax bounds them without a clamp); the six parameters are the values the mimic plays
// (net::InferenceNet::Decide: powers clamped, directions wrapped, binned kick directions and
// powers decoded, the goal frame turned back into the body's), each mapped from its legal range
// onto [-1, 1] (NormalizeParam).
//
// Backward (OutputGradient): from dL/d(critic action input) to dL/d(network outputs):
//   logits     dL/dz_i = (1/T) p_i (g_i - sum_j p_j g_j), g = dL/d(weights)
//   parameter  dL/dp = dL/dx / half_range, taken through Decide's clamp and wrap as if they
//              were the identity (straight through); then, with invert_gradients, Hausknecht &
//              Stone's inverting gradients (section 4.3.3) on the raw output p in [lo, hi]:
//                dL/dp *= (hi - p) / (hi - lo)   where the step would increase p (dL/dp < 0)
//                dL/dp *= (p - lo) / (hi - lo)   where it would decrease p
//              so a parameter slows down as it nears a bound and is pushed back once past it.
//   binned     a binned kick direction (power) is (b* + 0.5 + r_b*) W from the chosen bin b*:
//              the gradient goes to that bin's residual, dL/dr = W dL/dp, inverted on r in
//              [-0.5, 0.5]; the bins' logits get none (the choice of bin is discrete: the
//              behaviour-cloning term still trains them); outputs 8 and 9 get none.
// Every other output (unused regressed slots of a binned network, the other bins' residuals)
// gets zero.
#pragma once

#include <array>
#include <cstdint>

#include "common/improve/critic.h"
#include "common/net/spec.h"

namespace mimic::improve {

struct CodecOptions {
  float temperature = 1.0f;      // of the action weights' softmax; > 0
  bool invert_gradients = true;  // PA-DDPG's; off: the plain chain rule
};

// A parameter's value onto [-1, 1] from its legal range (world::kParamRanges) and back.
float NormalizeParam(int slot, double value);
double DenormalizeParam(int slot, float normalized);
// Half the width of a slot's legal range (50 for a power, 180 for a direction).
double HalfRange(int slot);

// Hausknecht & Stone's inverting gradient of a loss gradient d for an output at `value` bounded
// by [lo, hi] (see above).
float InvertGradient(float d, float value, float lo, float hi);

// softmax(logits / T) of the four action logits into weights.
void ActionWeights(const float* logits, float temperature, float* weights);

// The critic's action input (kCriticActionSize floats) for one sample's network outputs and
// features (the network's input, for the kick direction's goal frame).
void EncodeOutputs(const float* outputs, const net::OutputLayout& layout, const float* features,
                   const CodecOptions& options, float* action);

// EncodeOutputs as if the network had chosen kick-direction bin direction_bin and kick-power bin
// power_bin (-1: the network's own choice), each decoded with that bin's own residual, in the
// layout's frame, as Decide would. The action weights are the network's own. scratch:
// layout.size() floats. REQUIRES: a forced bin within the layout's bins.
void EncodeOutputsWithBins(const float* outputs, const net::OutputLayout& layout,
                           const float* features, const CodecOptions& options, int direction_bin,
                           int power_bin, float* scratch, float* action);

// dL/d(outputs) (layout.size() floats, overwritten) from dL/d(action input) of the same sample.
void OutputGradient(const float* outputs, const net::OutputLayout& layout, const float* d_action,
                    const CodecOptions& options, float* d_outputs);

}  // namespace mimic::improve
