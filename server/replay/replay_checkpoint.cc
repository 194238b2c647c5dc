// PrioritizedReplay::Save / Load: one binary file per store.
//
// Format, version 1, little-endian (the x86-64 targets of this build; static_assert below):
//   Header   64 bytes: magic "UBSRLRPB", u32 version, u32 header bytes (64), u64 capacity,
//            u64 row_width, u64 size, u64 total_inserts, f64 alpha, u64 reserved (0).
//   Payload  slots 0 .. size-1 (the live slots of a FIFO ring always form this prefix):
//            u64 id[size], f64 priority[size] (already (|delta| + eps)^alpha),
//            f32 row[size * row_width].
//   Trailer  8 bytes: magic "RPND", u32 zlib CRC-32 of every byte before the trailer.
// Load checks, in order: magic, version, capacity / row_width / alpha against the store,
// size <= capacity with size == min(total_inserts, capacity), the exact file length, the
// trailer and CRC, then each id (slot s holds the one id in [total - capacity, total) that
// is s mod capacity) and each priority (finite, >= 0). A header that disagrees with the
// store is reported as such only when the file's CRC holds (the mismatch is real); with a
// bad CRC it is damage. Every refusal of a cut, padded or flipped file is DataLoss worded
// by io::DamagedFileError ("'<path>' is damaged: ..."); a file whose header and trailer
// magic are both wrong is a foreign file (InvalidArgument).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/io/atomic_file.h"
#include "common/io/crc32.h"
#include "common/io/framed_file.h"
#include "common/io/unique_fd.h"
#include "common/status.h"
#include "server/replay/prioritized_replay.h"

namespace ubsrl::replay {
namespace {

static_assert(std::endian::native == std::endian::little,
              "replay checkpoints are little-endian; add byte swapping for this target");

constexpr uint32_t kVersion = 1;
constexpr char kMagic[8] = {'U', 'B', 'S', 'R', 'L', 'R', 'P', 'B'};
constexpr char kTrailerMagic[4] = {'R', 'P', 'N', 'D'};

struct Header {
  char magic[8];
  uint32_t version;
  uint32_t header_bytes;
  uint64_t capacity;
  uint64_t row_width;
  uint64_t size;
  uint64_t total_inserts;
  double alpha;
  uint64_t reserved;
};
static_assert(sizeof(Header) == 64 && std::is_trivially_copyable_v<Header>);

struct Trailer {
  char magic[4];
  uint32_t crc;
};
static_assert(sizeof(Trailer) == 8 && std::is_trivially_copyable_v<Trailer>);

// Largest single read() request; Linux caps one call at 0x7ffff000 bytes.
constexpr size_t kMaxIo = size_t{1} << 30;
// The reason given when the file ends before its fstat() size: it shrank while being read.
constexpr char kCutWhileRead[] = "unexpected end of file (cut while read?)";

// Reads exactly `bytes` from `fd`'s offset into `data`, extending `*crc` over them.
absl::Status ReadAll(int fd, void* data, size_t bytes, const std::string& path, uint32_t* crc) {
  char* p = static_cast<char*>(data);
  size_t left = bytes;
  while (left > 0) {
    const ssize_t n = ::read(fd, p, std::min(left, kMaxIo));
    if (n < 0) {
      if (errno == EINTR) continue;
      return absl::ErrnoToStatus(errno, absl::StrCat("read ", path));
    }
    if (n == 0) return io::DamagedFileError(path, kCutWhileRead);
    p += n;
    left -= static_cast<size_t>(n);
  }
  *crc = io::ExtendCrc32(*crc, data, bytes);
  return absl::OkStatus();
}

// `error` (a header that disagrees with the store or this build) if the file's trailer and
// CRC hold, so that the header can be believed; else the file is damaged. Reads the whole
// file once through a 64 KiB stack buffer (an error path only).
absl::Status UnlessDamaged(int fd, uint64_t file_bytes, const std::string& path,
                           absl::Status error) {
  std::array<char, 1 << 16> buffer;
  uint32_t crc = 0;
  const uint64_t covered = file_bytes - sizeof(Trailer);
  for (uint64_t offset = 0; offset < covered;) {
    const size_t want = static_cast<size_t>(std::min<uint64_t>(buffer.size(), covered - offset));
    const ssize_t n = ::pread(fd, buffer.data(), want, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return absl::ErrnoToStatus(errno, absl::StrCat("read ", path));
    if (n == 0) return io::DamagedFileError(path, kCutWhileRead);
    crc = io::ExtendCrc32(crc, buffer.data(), static_cast<size_t>(n));
    offset += static_cast<uint64_t>(n);
  }
  Trailer trailer;
  const ssize_t n = ::pread(fd, &trailer, sizeof(trailer), static_cast<off_t>(covered));
  if (n < 0) return absl::ErrnoToStatus(errno, absl::StrCat("read ", path));
  if (n != static_cast<ssize_t>(sizeof(trailer))) {
    return io::DamagedFileError(path, kCutWhileRead);
  }
  if (std::memcmp(trailer.magic, kTrailerMagic, sizeof(kTrailerMagic)) != 0 || trailer.crc != crc) {
    return io::DamagedFileError(
        path, absl::StrCat("checksum mismatch (the header says: ", error.message(), ")"));
  }
  return error;
}

}  // namespace

absl::Status PrioritizedReplay::Save(const std::string& path) const {
  UBSRL_ASSIGN_OR_RETURN(io::AtomicFileWriter file, io::AtomicFileWriter::Open(path));
  uint32_t crc = 0;
  const auto append = [&](const void* data, size_t bytes) {
    crc = io::ExtendCrc32(crc, data, bytes);
    return file.Append(data, bytes);
  };
  Header header = {};
  std::memcpy(header.magic, kMagic, sizeof(kMagic));
  header.version = kVersion;
  header.header_bytes = sizeof(Header);
  header.capacity = config_.capacity;
  header.row_width = row_width_;
  header.size = size_;
  header.total_inserts = total_inserts_;
  header.alpha = config_.alpha;
  UBSRL_RETURN_IF_ERROR(append(&header, sizeof(header)));
  UBSRL_RETURN_IF_ERROR(append(slot_ids_.get(), size_ * sizeof(ItemId)));
  std::array<double, 4096> chunk;
  for (size_t begin = 0; begin < size_; begin += chunk.size()) {
    const size_t n = std::min(chunk.size(), size_ - begin);
    for (size_t k = 0; k < n; ++k) chunk[k] = tree_.Get(begin + k);
    UBSRL_RETURN_IF_ERROR(append(chunk.data(), n * sizeof(double)));
  }
  UBSRL_RETURN_IF_ERROR(append(rows_.get(), size_ * row_width_ * sizeof(float)));
  Trailer trailer;
  std::memcpy(trailer.magic, kTrailerMagic, sizeof(kTrailerMagic));
  trailer.crc = crc;
  UBSRL_RETURN_IF_ERROR(file.Append(&trailer, sizeof(trailer)));
  return file.Commit();
}

absl::Status PrioritizedReplay::Load(const std::string& path) {
  const absl::Status loaded = LoadInto(path);
  if (!loaded.ok()) Reset();
  return loaded;
}

absl::Status PrioritizedReplay::LoadInto(const std::string& path) {
  Reset();
  io::UniqueFd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (!fd.valid()) {
    return absl::ErrnoToStatus(errno, absl::StrCat("open replay checkpoint ", path));
  }
  struct stat st;
  if (::fstat(fd.get(), &st) != 0) return absl::ErrnoToStatus(errno, absl::StrCat("stat ", path));
  const auto file_bytes = static_cast<uint64_t>(st.st_size);
  if (file_bytes < sizeof(Header) + sizeof(Trailer)) {
    return io::DamagedFileError(
        path, absl::StrFormat("%d bytes is too short for a replay checkpoint", file_bytes));
  }

  uint32_t crc = 0;
  Header header;
  UBSRL_RETURN_IF_ERROR(ReadAll(fd.get(), &header, sizeof(header), path, &crc));
  if (std::memcmp(header.magic, kMagic, sizeof(kMagic)) != 0) {
    Trailer trailer;
    const bool ours = ::pread(fd.get(), &trailer, sizeof(trailer),
                              static_cast<off_t>(file_bytes - sizeof(Trailer))) ==
                          static_cast<ssize_t>(sizeof(trailer)) &&
                      std::memcmp(trailer.magic, kTrailerMagic, sizeof(kTrailerMagic)) == 0;
    if (ours) return io::DamagedFileError(path, "bad magic in the header");
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": not a ubsrl replay checkpoint (bad magic)"));
  }
  // Header fields that disagree with this build or this store: real only if the CRC holds.
  const auto mismatch = [&](absl::Status error) {
    return UnlessDamaged(fd.get(), file_bytes, path, std::move(error));
  };
  if (header.version != kVersion || header.header_bytes != sizeof(Header)) {
    return mismatch(absl::InvalidArgumentError(
        absl::StrFormat("%s: replay checkpoint version %d (header %d bytes); this build reads "
                        "version %d (%d bytes)",
                        path, header.version, header.header_bytes, kVersion, sizeof(Header))));
  }
  if (header.capacity != config_.capacity) {
    return mismatch(absl::FailedPreconditionError(absl::StrFormat(
        "%s: checkpoint capacity %d, store capacity %d", path, header.capacity, config_.capacity)));
  }
  if (header.row_width != row_width_) {
    return mismatch(absl::FailedPreconditionError(absl::StrFormat(
        "%s: checkpoint row_width %d, store row_width %d", path, header.row_width, row_width_)));
  }
  if (header.alpha != config_.alpha) {
    return mismatch(absl::FailedPreconditionError(
        absl::StrFormat("%s: checkpoint alpha %g, store alpha %g (priorities are stored "
                        "already raised to alpha)",
                        path, header.alpha, config_.alpha)));
  }
  const uint64_t size = header.size;
  const uint64_t total = header.total_inserts;
  if (size != std::min<uint64_t>(total, config_.capacity)) {
    return io::DamagedFileError(
        path, absl::StrFormat("size %d does not fit total_inserts %d and capacity %d", size, total,
                              config_.capacity));
  }
  const uint64_t expected_bytes =
      sizeof(Header) + size * (sizeof(ItemId) + sizeof(double) + row_width_ * sizeof(float)) +
      sizeof(Trailer);
  if (file_bytes != expected_bytes) {
    return io::DamagedFileError(
        path, absl::StrFormat("%d bytes, expected %d for %d rows (truncated or padded)", file_bytes,
                              expected_bytes, size));
  }

  std::vector<double> priorities(size);
  UBSRL_RETURN_IF_ERROR(ReadAll(fd.get(), slot_ids_.get(), size * sizeof(ItemId), path, &crc));
  UBSRL_RETURN_IF_ERROR(ReadAll(fd.get(), priorities.data(), size * sizeof(double), path, &crc));
  UBSRL_RETURN_IF_ERROR(
      ReadAll(fd.get(), rows_.get(), size * row_width_ * sizeof(float), path, &crc));
  const uint32_t payload_crc = crc;
  Trailer trailer;
  UBSRL_RETURN_IF_ERROR(ReadAll(fd.get(), &trailer, sizeof(trailer), path, &crc));
  if (std::memcmp(trailer.magic, kTrailerMagic, sizeof(kTrailerMagic)) != 0 ||
      trailer.crc != payload_crc) {
    return io::DamagedFileError(path, "checksum mismatch");
  }

  for (size_t slot = 0; slot < size; ++slot) {
    const ItemId id = slot_ids_[slot];
    if (id >= total || total - id > config_.capacity || SlotOf(id) != slot) {
      return io::DamagedFileError(
          path,
          absl::StrFormat("slot %d holds id %d, impossible after %d inserts", slot, id, total));
    }
    if (!std::isfinite(priorities[slot]) || priorities[slot] < 0.0) {
      return io::DamagedFileError(
          path, absl::StrFormat("slot %d has priority %g", slot, priorities[slot]));
    }
  }
  for (size_t slot = 0; slot < size; ++slot) tree_.Set(slot, priorities[slot]);
  size_ = size;
  total_inserts_ = total;
  next_slot_ = SlotOf(total);
  return absl::OkStatus();
}

}  // namespace ubsrl::replay
