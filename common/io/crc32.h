// zlib's CRC-32 (the IEEE 802.3 polynomial, as in gzip and PNG), for the checksums of the
// project's binary files (framed_file.h, the replay checkpoint). O(bytes), no allocation.
#ifndef UBSRL_COMMON_IO_CRC32_H_
#define UBSRL_COMMON_IO_CRC32_H_

#include <cstddef>
#include <cstdint>

namespace ubsrl::io {

// The CRC-32 of (the bytes `crc` is the CRC-32 of) followed by `data[0, bytes)`. The CRC-32
// of nothing is 0, so ExtendCrc32(ExtendCrc32(0, a), b) is the CRC-32 of a then b.
uint32_t ExtendCrc32(uint32_t crc, const void* data, size_t bytes);

}  // namespace ubsrl::io

#endif  // UBSRL_COMMON_IO_CRC32_H_
