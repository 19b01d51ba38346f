// Little-endian fixed-width integers and the CRC32 every mimic file and snapshot uses (zlib's
// polynomial, so `python3 -c "import zlib; print(zlib.crc32(data))"` reproduces it).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace mimic::storage {

inline void EncodeFixed32(char* dst, uint32_t v) {
  for (int i = 0; i < 4; ++i) dst[i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

inline uint32_t DecodeFixed32(const char* src) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<uint32_t>(static_cast<unsigned char>(src[i])) << (8 * i);
  return v;
}

inline void PutFixed32(std::string* dst, uint32_t v) {
  char buf[4];
  EncodeFixed32(buf, v);
  dst->append(buf, 4);
}

// CRC32 (zlib) of data; with `crc`, of everything before (whose CRC32 that is) followed by data,
// so Crc32(b, Crc32(a)) == Crc32(a + b). Any length.
uint32_t Crc32(std::string_view data, uint32_t crc = 0);

}  // namespace mimic::storage
