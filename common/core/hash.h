// FNV-1a over raw bytes: pins determinism (bit-exact trajectories) in tests.
#pragma once

#include <cstdint>
#include <cstring>
#include <string_view>

namespace mimic {

class Fnv1a {
 public:
  void Add(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
      h_ ^= p[i];
      h_ *= 0x100000001b3ULL;
    }
  }
  void Add(double v) { Add(&v, sizeof v); }
  void Add(int64_t v) { Add(&v, sizeof v); }
  void Add(std::string_view s) { Add(s.data(), s.size()); }
  uint64_t value() const { return h_; }

 private:
  uint64_t h_ = 0xcbf29ce484222325ULL;
};

}  // namespace mimic
