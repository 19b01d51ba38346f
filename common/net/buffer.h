// A zero-initialised float array on a 64-byte boundary (one AVX-512 register, one cache line).
#pragma once

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>

namespace mimic::net {

class FloatBuffer {
 public:
  FloatBuffer() = default;
  explicit FloatBuffer(size_t n) : size_(n) {
    if (n == 0) return;
    const size_t bytes = (n * sizeof(float) + 63) / 64 * 64;
    data_.reset(static_cast<float*>(std::aligned_alloc(64, bytes)));
    if (!data_) throw std::bad_alloc();
    std::memset(data_.get(), 0, bytes);
  }
  FloatBuffer(const FloatBuffer& o) : FloatBuffer(o.size_) {
    if (size_ > 0) std::memcpy(data_.get(), o.data_.get(), size_ * sizeof(float));
  }
  FloatBuffer& operator=(const FloatBuffer& o) {
    if (this != &o) *this = FloatBuffer(o);
    return *this;
  }
  FloatBuffer(FloatBuffer&&) noexcept = default;
  FloatBuffer& operator=(FloatBuffer&&) noexcept = default;

  float* data() { return data_.get(); }
  const float* data() const { return data_.get(); }
  size_t size() const { return size_; }
  float& operator[](size_t i) { return data_[i]; }
  float operator[](size_t i) const { return data_[i]; }
  void Fill(float v) {
    for (size_t i = 0; i < size_; ++i) data_[i] = v;
  }

 private:
  struct Free {
    void operator()(float* p) const { std::free(p); }
  };
  std::unique_ptr<float[], Free> data_;
  size_t size_ = 0;
};

}  // namespace mimic::net
