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

void AdaDelta::UpdateSpan(float* params, size_t offset, const float* grads, size_t count) {
  UpdateSpanInline(params, offset, grads, count);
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
