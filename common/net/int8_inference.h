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

#include "common/net/single_state.h"

namespace mimic::net {

class Int8InferenceNet : public SingleStateNet {
 public:
  explicit Int8InferenceNet(const Network& network) : SingleStateNet(network, true) {}
  // The int8 kernel compiled in: "avx512-vnni" or "scalar" (the output layer's is
  // Bf16InferenceNet::Kernel()).
  static const char* Kernel() { return Int8Kernel(); }
};

}  // namespace mimic::net
