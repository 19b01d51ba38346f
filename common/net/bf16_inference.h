// Fast single-state inference: the network with its weights rounded to bfloat16 and everything
// else in float32, for actors that act with a mimic every cycle (DAgger) and evaluators.
//
// Why: at batch 1 a forward pass is a chain of matrix-vector products, bound by reading the
// weights, not by arithmetic. The paper's unified network holds 2.7 MB of float32 weights, more
// than a core's L2 on the machines this runs on (1-2 MB), so the exact path (InferenceNet) streams
// them from L3 at every call (about 80 us). Rounded to bfloat16 they take 1.4 MB, stay in L2
// between calls, and are widened to float32 by one shift or mask per 16 values.
//
// Arithmetic: each unit is one float32 fused multiply-add chain over its inputs in order, from +0,
// then + bias, then leaky ReLU; the inputs and activations stay float32. The AVX-512, AVX2 and
// scalar kernels give the same bits (std::fma is exact), so a policy acts the same on any CPU.
// It is not InferenceNet's result: a weight moves by at most 2^-8 of itself (round to nearest
// even), and docs/BENCHMARKS.md measures how often the chosen action differs.
//
// Layout: per layer, blocks of 32 units; in a block, input p's 32 weights sit in 16 32-bit words,
// word k holding unit k in its low half and unit 16 + k in its high half. A shift left by 16
// gives units 0-15 as float32 and a mask gives units 16-31 (AVX2: the same for 8 words at a time).
//
// Thread safety: Act uses the instance's scratch: one instance per thread.
#pragma once

#include "common/net/bf16_layer.h"  // ToBf16, FromBf16
#include "common/net/single_state.h"

namespace mimic::net {

class Bf16InferenceNet : public SingleStateNet {
 public:
  explicit Bf16InferenceNet(const Network& network) : SingleStateNet(network, false) {}
  // The kernel compiled in: "avx512", "avx2" or "scalar".
  static const char* Kernel() { return Bf16Kernel(); }
};

}  // namespace mimic::net
