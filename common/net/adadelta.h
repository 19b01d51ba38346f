// AdaDelta (Zeiler 2012), as Caffe and PyTorch implement it:
//   E[g^2]  = decay E[g^2] + (1 - decay) g^2
//   delta   = sqrt((E[dx^2] + epsilon) / (E[g^2] + epsilon)) g
//   E[dx^2] = decay E[dx^2] + (1 - decay) delta^2
//   w      -= learning_rate delta
// The accumulators share the network's flat layout, so a step is one pass over one array and can
// be split into ranges among threads (element-wise, so the split never changes a bit).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "common/core/status.h"
#include "common/net/buffer.h"
#include "common/net/spec.h"

namespace mimic::proto {
class OptimizerState;
}

namespace mimic::net {

struct AdaDeltaOptions {
  float decay = 0.95f;  // the paper's "momentum"
  float learning_rate = 1.0f;
  float epsilon = 1e-6f;
};

class AdaDelta {
 public:
  // Accumulators for a network with this layout, all zero.
  AdaDelta(const ParamLayout& layout, const AdaDeltaOptions& options);

  const AdaDeltaOptions& options() const { return options_; }
  // The rate the next steps use (the trainer's schedule sets it; the accumulators do not depend
  // on it, so a checkpoint needs no record of it).
  void set_learning_rate(float rate) { options_.learning_rate = rate; }
  uint64_t steps() const { return steps_; }

  // Updates params[begin, end) from grads[begin, end). REQUIRES: end <= layout.total_floats().
  // Thread safety: disjoint ranges may run concurrently; call FinishStep() once afterwards.
  void UpdateRange(float* params, const float* grads, size_t begin, size_t end) {
    UpdateSpan(params, begin, grads + begin, end - begin);
  }
  // Updates params[offset, offset + count) from grads[0, count) (a gradient held elsewhere, e.g.
  // a chunk still in cache). Same thread-safety rule.
  void UpdateSpan(float* params, size_t offset, const float* grads, size_t count);
  void FinishStep() { ++steps_; }

  const float* mean_square_grad() const { return mean_square_grad_.data(); }
  const float* mean_square_delta() const { return mean_square_delta_.data(); }

  // kind "adadelta", per snapshot tensor (in order) "<name>.mean_square_grad" then
  // "<name>.mean_square_delta" with the tensor's shape, and the step count.
  void Save(proto::OptimizerState* out) const;
  // Refused (InvalidArgument / Corruption) unless it is an adadelta state for exactly this layout
  // with finite, non-negative accumulators. On error nothing changes.
  Status Restore(const proto::OptimizerState& in);

 private:
  ParamLayout layout_;
  AdaDeltaOptions options_;
  FloatBuffer mean_square_grad_;
  FloatBuffer mean_square_delta_;
  uint64_t steps_ = 0;
};

}  // namespace mimic::net
