#include "common/net/dataset.h"

#include <cassert>
#include <cmath>
#include <cstring>
#include <string>

namespace mimic::net {

Dataset::Dataset(int feature_size, size_t capacity)
    : feature_size_(feature_size), capacity_(capacity) {
  assert(feature_size >= 1 && feature_size <= kMaxInputSize);
  assert(capacity >= 1);
  chunks_.resize((capacity + kChunk - 1) / kChunk);
}

Status Dataset::Add(const float* features, int action, const float* params) {
  const size_t n = size_.load(std::memory_order_relaxed);
  if (n >= capacity_) {
    return Status::OutOfRange("dataset full at " + std::to_string(capacity_) + " samples");
  }
  if (action < 0 || action >= kNumActions) {
    return Status::InvalidArgument("sample action " + std::to_string(action) + " outside [0, 4)");
  }
  for (int i = 0; i < feature_size_; ++i) {
    if (!std::isfinite(features[i])) {
      return Status::InvalidArgument("sample feature " + std::to_string(i) + " is not finite");
    }
  }
  for (int j = 0; j < kNumParams; ++j) {
    if (!std::isfinite(params[j])) {
      return Status::InvalidArgument("sample parameter " + std::to_string(j) + " is not finite");
    }
  }
  std::unique_ptr<Chunk>& chunk = chunks_[n / kChunk];
  if (!chunk) chunk = std::make_unique<Chunk>(feature_size_);
  const size_t k = n % kChunk;
  std::memcpy(chunk->features.data() + k * static_cast<size_t>(feature_size_), features,
              static_cast<size_t>(feature_size_) * sizeof(float));
  std::memcpy(chunk->params.data() + k * kNumParams, params, kNumParams * sizeof(float));
  chunk->actions[k] = static_cast<uint8_t>(action);
  // Publishes the sample (and a new chunk) to readers.
  size_.store(n + 1, std::memory_order_release);
  return Status::Ok();
}

}  // namespace mimic::net
