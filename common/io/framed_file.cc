#include "common/io/framed_file.h"

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/check.h"
#include "common/io/atomic_file.h"
#include "common/io/crc32.h"

namespace ubsrl::io {
namespace {

static_assert(std::endian::native == std::endian::little,
              "framed files are little-endian; add byte swapping for this target");

template <typename T>
T Load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

template <typename T>
void Store(T v, char* p) {
  std::memcpy(p, &v, sizeof(T));
}

// Whether `first` can begin a protobuf message whose lowest field present is 1, 2 or 3 (a
// key with wire type varint, fixed64, length-delimited or fixed32; a Checkpoint starts with
// 0x0A). These keys are control characters, so text and other frames' magic never match.
bool LooksLikeProtobuf(unsigned char first) {
  const int field = first >> 3;
  const int wire_type = first & 7;
  return field >= 1 && field <= 3 &&
         (wire_type == 0 || wire_type == 1 || wire_type == 2 || wire_type == 5);
}

// How many bits of `found` differ from `expected` (both kFrameMagicBytes long).
int BitsApart(absl::string_view found, absl::string_view expected) {
  int bits = 0;
  for (size_t i = 0; i < kFrameMagicBytes; ++i) {
    bits += std::popcount(static_cast<unsigned char>(found[i] ^ expected[i]));
  }
  return bits;
}

absl::Status WrongMagic(absl::string_view path, absl::string_view found, absl::string_view magic) {
  std::string reason = absl::StrFormat("wrong magic \"%s\" (expected \"%s\")",
                                       absl::CHexEscape(found), absl::CHexEscape(magic));
  // A flipped bit or two in the magic is damage to a frame; anything else may be another
  // kind of file.
  if (BitsApart(found, magic) > 2 && LooksLikeProtobuf(static_cast<unsigned char>(found[0]))) {
    absl::StrAppend(&reason,
                    "; it looks like an unframed protobuf, as written by builds before checkpoints "
                    "were framed, which cannot be checked and is not read");
  }
  return DamagedFileError(path, reason);
}

}  // namespace

absl::Status DamagedFileError(absl::string_view path, absl::string_view reason) {
  return absl::DataLossError(absl::StrCat("'", path, "' is damaged: ", reason));
}

absl::Status WriteFramedFile(const std::string& path, absl::string_view magic,
                             absl::string_view payload) {
  UBSRL_CHECK(magic.size() == kFrameMagicBytes, "a frame magic is 8 bytes");
  std::array<char, kFrameHeaderBytes> header;
  std::memcpy(header.data(), magic.data(), kFrameMagicBytes);
  Store<uint32_t>(kFrameVersion, header.data() + 8);
  Store<uint32_t>(0, header.data() + 12);
  Store<uint64_t>(payload.size(), header.data() + 16);
  std::array<char, 4> trailer;
  Store<uint32_t>(
      ExtendCrc32(ExtendCrc32(0, header.data(), header.size()), payload.data(), payload.size()),
      trailer.data());

  absl::StatusOr<AtomicFileWriter> file = AtomicFileWriter::Open(path);
  if (!file.ok()) return file.status();
  for (absl::string_view piece : {absl::string_view(header.data(), header.size()), payload,
                                  absl::string_view(trailer.data(), trailer.size())}) {
    if (absl::Status s = file->Append(piece); !s.ok()) return s;
  }
  return file->Commit();
}

absl::StatusOr<std::string> ReadFramedFile(const std::string& path, absl::string_view magic) {
  UBSRL_CHECK(magic.size() == kFrameMagicBytes, "a frame magic is 8 bytes");
  absl::StatusOr<std::string> bytes = ReadFile(path);
  if (!bytes.ok()) return bytes.status();
  const size_t size = bytes->size();
  const char* p = bytes->data();
  if (size == 0) return DamagedFileError(path, "the file is empty");
  if (size < kFrameHeaderBytes) {
    return DamagedFileError(
        path, absl::StrFormat("%d bytes, shorter than a %d-byte frame header (truncated)", size,
                              kFrameHeaderBytes));
  }
  const absl::string_view found(p, kFrameMagicBytes);
  if (found != magic) return WrongMagic(path, found, magic);
  if (const uint32_t version = Load<uint32_t>(p + 8); version != kFrameVersion) {
    return DamagedFileError(
        path, absl::StrFormat("unsupported frame version %d (this build reads version %d)", version,
                              kFrameVersion));
  }
  if (const uint32_t reserved = Load<uint32_t>(p + 12); reserved != 0) {
    return DamagedFileError(path, absl::StrFormat("reserved header field is %d, not 0", reserved));
  }
  const uint64_t length = Load<uint64_t>(p + 16);
  // No overflow: a file's size is far below 2^64 - kFrameOverheadBytes.
  const uint64_t frame = length <= size ? length + kFrameOverheadBytes : UINT64_MAX;
  if (size < frame) {
    return DamagedFileError(
        path, absl::StrFormat("the header gives a %d-byte payload, but the file has only %d "
                              "bytes (truncated)",
                              length, size));
  }
  if (size > frame) {
    return DamagedFileError(
        path, absl::StrFormat("%d byte(s) after the end of the %d-byte frame (padded)",
                              size - frame, frame));
  }
  const uint32_t stored = Load<uint32_t>(p + kFrameHeaderBytes + length);
  const uint32_t computed = ExtendCrc32(0, p, kFrameHeaderBytes + length);
  if (stored != computed) {
    return DamagedFileError(
        path, absl::StrFormat("checksum mismatch (stored %08x, computed %08x)", stored, computed));
  }
  bytes->erase(0, kFrameHeaderBytes);
  bytes->resize(length);
  return bytes;
}

}  // namespace ubsrl::io
