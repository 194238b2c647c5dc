#include "common/io/crc32.h"

#include <zlib.h>

namespace ubsrl::io {

uint32_t ExtendCrc32(uint32_t crc, const void* data, size_t bytes) {
  // zlib resets the CRC when handed a null buffer (what an empty vector gives): skip empties.
  if (bytes == 0) return crc;
  return static_cast<uint32_t>(crc32_z(crc, static_cast<const Bytef*>(data), bytes));
}

}  // namespace ubsrl::io
