// Private to common/net: one TensorLayout between the flat buffer and a proto Tensor (row-major).
#pragma once

#include <string>

#include "common/core/status.h"
#include "common/net/spec.h"

namespace mimic::proto {
class Tensor;
}

namespace mimic::net {

// Copies tensor `t` of `buffer` (flat layout) into `out` under `name`.
void WriteTensor(const ParamLayout& layout, const TensorLayout& t, const float* buffer,
                 const std::string& name, proto::Tensor* out);

// Ok when `in` has the expected name and shape (else InvalidArgument) and as many values as the
// shape says (else Corruption). The message names the tensor and what is wrong.
Status CheckTensorShape(const TensorLayout& t, const std::string& expected_name,
                        const proto::Tensor& in);
// Ok when every value is finite (and, with non_negative, none below zero); else Corruption.
Status CheckTensorValues(const std::string& name, const proto::Tensor& in, bool non_negative);
// Both of the above.
Status CheckTensor(const TensorLayout& t, const std::string& expected_name, const proto::Tensor& in,
                   bool non_negative);

// The same status with `prefix` in front of its message.
Status Prefixed(const std::string& prefix, const Status& st);

// Copies a checked tensor into the flat buffer. REQUIRES: CheckTensorShape(...).ok().
void ReadTensor(const ParamLayout& layout, const TensorLayout& t, const proto::Tensor& in,
                float* buffer);

}  // namespace mimic::net
