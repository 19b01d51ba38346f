#include "common/net/adadelta.h"

#include <cmath>
#include <string>

#include "common/net/tensor_io.h"
#include "proto/mimic.pb.h"

namespace mimic::net {
namespace {

constexpr const char* kKind = "adadelta";
constexpr const char* kGradSuffix = ".mean_square_grad";
constexpr const char* kDeltaSuffix = ".mean_square_delta";

}  // namespace

AdaDelta::AdaDelta(const ParamLayout& layout, const AdaDeltaOptions& options)
    : layout_(layout),
      options_(options),
      mean_square_grad_(layout.total_floats()),
      mean_square_delta_(layout.total_floats()) {}

namespace {

// The update, element by element: one division and one square root per parameter, no fused
// multiply-add (-ffp-contract=off), so any vector width gives the same bits. Cloned for AVX-512
// (chosen at load time, like the GEMM's kernels at first use) so a portable build, compiled for
// AVX2, still updates 16 parameters an instruction where the CPU can. The network's fused
// backward pass calls it on each gradient tile while the tile is in L1.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__AVX512F__)
__attribute__((target_clones("avx512f", "default")))
#endif
void UpdateElements(float decay, float eps, float lr, float* __restrict sg, float* __restrict sd,
                    float* __restrict w, const float* __restrict g, size_t count) {
  const float keep = 1.0f - decay;
  for (size_t i = 0; i < count; ++i) {
    const float gi = g[i];
    const float eg = decay * sg[i] + keep * (gi * gi);
    const float delta = std::sqrt((sd[i] + eps) / (eg + eps)) * gi;
    sg[i] = eg;
    sd[i] = decay * sd[i] + keep * (delta * delta);
    w[i] -= lr * delta;
  }
}

}  // namespace

void AdaDelta::UpdateSpan(float* params, size_t offset, const float* grads, size_t count) {
  UpdateElements(options_.decay, options_.epsilon, options_.learning_rate,
                 mean_square_grad_.data() + offset, mean_square_delta_.data() + offset,
                 params + offset, grads, count);
}

void AdaDelta::Save(proto::OptimizerState* out) const {
  out->Clear();
  out->set_kind(kKind);
  for (const TensorLayout& t : layout_.tensors()) {
    WriteTensor(layout_, t, mean_square_grad_.data(), t.name + kGradSuffix,
                out->add_accumulators());
    WriteTensor(layout_, t, mean_square_delta_.data(), t.name + kDeltaSuffix,
                out->add_accumulators());
  }
  out->set_step(steps_);
}

Status AdaDelta::Restore(const proto::OptimizerState& in) {
  if (in.kind() != kKind) {
    return Status::InvalidArgument("optimizer state: kind \"" + in.kind() + "\", expected \"" +
                                   kKind + "\"");
  }
  const auto& tensors = layout_.tensors();
  if (static_cast<size_t>(in.accumulators_size()) != 2 * tensors.size()) {
    return Status::InvalidArgument("optimizer state: " + std::to_string(in.accumulators_size()) +
                                   " accumulators, expected " + std::to_string(2 * tensors.size()) +
                                   " for this network");
  }
  for (size_t i = 0; i < tensors.size(); ++i) {
    for (int k = 0; k < 2; ++k) {
      const std::string name = tensors[i].name + (k == 0 ? kGradSuffix : kDeltaSuffix);
      Status st = CheckTensor(tensors[i], name, in.accumulators(static_cast<int>(2 * i + k)), true);
      if (!st.ok()) return Prefixed("optimizer state: ", st);
    }
  }
  for (size_t i = 0; i < tensors.size(); ++i) {
    ReadTensor(layout_, tensors[i], in.accumulators(static_cast<int>(2 * i)),
               mean_square_grad_.data());
    ReadTensor(layout_, tensors[i], in.accumulators(static_cast<int>(2 * i + 1)),
               mean_square_delta_.data());
  }
  steps_ = in.step();
  return Status::Ok();
}

}  // namespace mimic::net
