#include "common/storage/coding.h"

#include <zlib.h>

namespace mimic::storage {

uint32_t Crc32(std::string_view data, uint32_t crc) {
  // crc32_z takes a size_t length: no chunking needed for data over 4 GiB.
  return static_cast<uint32_t>(
      crc32_z(crc, reinterpret_cast<const Bytef*>(data.data()), data.size()));
}

}  // namespace mimic::storage
