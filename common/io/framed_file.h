// Framed files: one payload between a header and a checksum, so that a file cut short, padded
// or with flipped bits is refused instead of misread (protobuf parses many truncations of a
// message as a valid, shorter one: a cut checkpoint.pb would read as a checkpoint of step 0).
// Layout, little-endian:
//   offset 0      8 bytes  magic, chosen by the caller per kind of file (e.g. "UBSRLCKP")
//          8      u32      frame format version, kFrameVersion
//          12     u32      reserved, 0
//          16     u64      payload length P
//          24     P bytes  the payload
//          24+P   u32      zlib CRC-32 (crc32.h) of bytes [0, 24 + P)
// and nothing after it: the file is exactly kFrameOverheadBytes + P bytes.
#ifndef UBSRL_COMMON_IO_FRAMED_FILE_H_
#define UBSRL_COMMON_IO_FRAMED_FILE_H_

#include <cstddef>
#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace ubsrl::io {

inline constexpr size_t kFrameMagicBytes = 8;
inline constexpr uint32_t kFrameVersion = 1;
inline constexpr size_t kFrameHeaderBytes = 24;
inline constexpr size_t kFrameOverheadBytes = kFrameHeaderBytes + 4;

// Replaces `path` with the frame of `payload` through an AtomicFileWriter (atomic_file.h).
// `magic` is kFrameMagicBytes long (CHECKed: a programming error otherwise).
absl::Status WriteFramedFile(const std::string& path, absl::string_view magic,
                             absl::string_view payload);

// The payload of the frame in `path`. NotFound when the file does not exist,
// FailedPrecondition when it is not a regular file (ReadFile), and a DamagedFileError for
// anything but an intact frame with this `magic`: an empty file, one shorter than a header,
// wrong magic (saying so when the file looks like an unframed protobuf, as builds before
// framing wrote checkpoints), an unsupported version, a nonzero reserved field, a length
// that does not match the file size (truncated or padded), a checksum mismatch.
// One allocation: the file is read into the returned string and the payload moved to its front.
absl::StatusOr<std::string> ReadFramedFile(const std::string& path, absl::string_view magic);

// The project's one wording for a file that fails its own checks, also for formats with a
// frame of their own (the replay checkpoint): DataLoss "'<path>' is damaged: <reason>".
absl::Status DamagedFileError(absl::string_view path, absl::string_view reason);

}  // namespace ubsrl::io

#endif  // UBSRL_COMMON_IO_FRAMED_FILE_H_
