#include "common/net/tensor_io.h"

#include <cmath>

#include "proto/mimic.pb.h"

namespace mimic::net {
namespace {

std::string ShapeString(const proto::Tensor& t) {
  std::string s = "[";
  for (int i = 0; i < t.shape_size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(t.shape(i));
  }
  return s + "]";
}

std::string ExpectedShapeString(const TensorLayout& t) {
  std::string s = "[";
  s += std::to_string(t.rows);
  if (!t.is_bias) {
    s += ", ";
    s += std::to_string(t.cols);
  }
  s += "]";
  return s;
}

}  // namespace

void WriteTensor(const ParamLayout& layout, const TensorLayout& t, const float* buffer,
                 const std::string& name, proto::Tensor* out) {
  out->set_name(name);
  out->add_shape(static_cast<uint32_t>(t.rows));
  if (!t.is_bias) out->add_shape(static_cast<uint32_t>(t.cols));
  auto* data = out->mutable_data();
  data->Resize(static_cast<int>(t.size()), 0.0f);
  float* dst = data->mutable_data();
  if (t.is_bias) {
    for (int r = 0; r < t.rows; ++r) dst[r] = buffer[layout.Offset(t, r, 0)];
    return;
  }
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      dst[static_cast<size_t>(r) * t.cols + c] = buffer[layout.Offset(t, r, c)];
    }
  }
}

Status CheckTensorShape(const TensorLayout& t, const std::string& expected_name,
                        const proto::Tensor& in) {
  if (in.name() != expected_name) {
    return Status::InvalidArgument("tensor \"" + in.name() + "\" where \"" + expected_name +
                                   "\" was expected");
  }
  const bool shape_ok =
      t.is_bias ? (in.shape_size() == 1 && in.shape(0) == static_cast<uint32_t>(t.rows))
                : (in.shape_size() == 2 && in.shape(0) == static_cast<uint32_t>(t.rows) &&
                   in.shape(1) == static_cast<uint32_t>(t.cols));
  if (!shape_ok) {
    return Status::InvalidArgument("tensor " + expected_name + ": shape " + ShapeString(in) +
                                   ", expected " + ExpectedShapeString(t));
  }
  if (static_cast<size_t>(in.data_size()) != t.size()) {
    return Status::Corruption("tensor " + expected_name + ": " + std::to_string(in.data_size()) +
                              " values for shape " + ShapeString(in));
  }
  return Status::Ok();
}

Status CheckTensorValues(const std::string& name, const proto::Tensor& in, bool non_negative) {
  for (int i = 0; i < in.data_size(); ++i) {
    const float v = in.data(i);
    if (!std::isfinite(v) || (non_negative && v < 0.0f)) {
      return Status::Corruption(
          "tensor " + name + ": value " + std::to_string(v) + " at index " + std::to_string(i) +
          (non_negative ? " (must be finite and >= 0)" : " (must be finite)"));
    }
  }
  return Status::Ok();
}

Status CheckTensor(const TensorLayout& t, const std::string& expected_name, const proto::Tensor& in,
                   bool non_negative) {
  MIMIC_RETURN_IF_ERROR(CheckTensorShape(t, expected_name, in));
  return CheckTensorValues(expected_name, in, non_negative);
}

Status Prefixed(const std::string& prefix, const Status& st) {
  const std::string m = prefix + st.message();
  switch (st.code()) {
    case Status::Code::kOk:
      return st;
    case Status::Code::kInvalidArgument:
      return Status::InvalidArgument(m);
    case Status::Code::kNotFound:
      return Status::NotFound(m);
    case Status::Code::kCorruption:
      return Status::Corruption(m);
    case Status::Code::kIoError:
      return Status::IoError(m);
    case Status::Code::kUnavailable:
      return Status::Unavailable(m);
    case Status::Code::kOutOfRange:
      return Status::OutOfRange(m);
    case Status::Code::kFailedPrecondition:
      return Status::FailedPrecondition(m);
    case Status::Code::kUnimplemented:
      return Status::Unimplemented(m);
  }
  return Status::Corruption(m);
}

void ReadTensor(const ParamLayout& layout, const TensorLayout& t, const proto::Tensor& in,
                float* buffer) {
  const float* src = in.data().data();
  if (t.is_bias) {
    for (int r = 0; r < t.rows; ++r) buffer[layout.Offset(t, r, 0)] = src[r];
    return;
  }
  for (int r = 0; r < t.rows; ++r) {
    for (int c = 0; c < t.cols; ++c) {
      buffer[layout.Offset(t, r, c)] = src[static_cast<size_t>(r) * t.cols + c];
    }
  }
}

}  // namespace mimic::net
