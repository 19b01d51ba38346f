// The teacher samples a Trainer learns from: features (float32, as the feature extractor made
// them), the teacher's action id and its 6 parameters in raw units. Append-only and growing.
//
// Storage is chunked and never moves, so one writer may Add() while other threads (the trainer)
// read any sample below size().
//
// Thread safety: one thread calls Add(); any thread may call the const methods for i < size().
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "common/core/status.h"
#include "common/net/buffer.h"
#include "common/net/spec.h"

namespace mimic::net {

class Dataset {
 public:
  // REQUIRES: 1 <= feature_size <= kMaxInputSize; capacity >= 1 samples.
  Dataset(int feature_size, size_t capacity);

  int feature_size() const { return feature_size_; }
  size_t capacity() const { return capacity_; }
  size_t size() const { return size_.load(std::memory_order_acquire); }

  // Copies one sample in. features: feature_size() floats; params: kNumParams floats (only the
  // slots of `action` matter, the others are stored as given). Refused with InvalidArgument for an
  // action outside [0, 4) or a non-finite value, OutOfRange when the dataset is full.
  Status Add(const float* features, int action, const float* params);

  // REQUIRES: i < size().
  const float* features(size_t i) const {
    return chunks_[i / kChunk]->features.data() + (i % kChunk) * static_cast<size_t>(feature_size_);
  }
  int action(size_t i) const { return chunks_[i / kChunk]->actions[i % kChunk]; }
  const float* params(size_t i) const {
    return chunks_[i / kChunk]->params.data() + (i % kChunk) * kNumParams;
  }

 private:
  static constexpr size_t kChunk = 16384;
  struct Chunk {
    Chunk(int feature_size)
        : features(kChunk * static_cast<size_t>(feature_size)),
          params(kChunk * kNumParams),
          actions(new uint8_t[kChunk]) {}
    FloatBuffer features;
    FloatBuffer params;
    std::unique_ptr<uint8_t[]> actions;
  };

  const int feature_size_;
  const size_t capacity_;
  std::vector<std::unique_ptr<Chunk>> chunks_;  // sized once; filled as samples arrive
  std::atomic<size_t> size_{0};
};

}  // namespace mimic::net
