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
// is s mod capacity) and each priority (finite, >= 0).
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <type_traits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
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

// Largest single read()/write() request; Linux caps one call at 0x7ffff000 bytes.
constexpr size_t kMaxIo = size_t{1} << 30;

// zlib's CRC-32. (zlib resets the CRC when handed a null buffer, which an empty std::vector
// gives, so empty spans are skipped.)
uint32_t CrcInit() { return static_cast<uint32_t>(crc32_z(0, Z_NULL, 0)); }
uint32_t Crc(uint32_t crc, const void* data, size_t bytes) {
  if (bytes == 0) return crc;
  return static_cast<uint32_t>(crc32_z(crc, static_cast<const Bytef*>(data), bytes));
}

// Owns a file descriptor; closes it on destruction unless Close() was called.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int Close() {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc;
  }

 private:
  int fd_;
};

absl::Status WriteAll(int fd, const void* data, size_t bytes, const std::string& path,
                      uint32_t* crc) {
  *crc = Crc(*crc, data, bytes);
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, std::min(bytes, kMaxIo));
    if (n < 0) {
      if (errno == EINTR) continue;
      return absl::ErrnoToStatus(errno, absl::StrCat("write ", path));
    }
    p += n;
    bytes -= static_cast<size_t>(n);
  }
  return absl::OkStatus();
}

absl::Status ReadAll(int fd, void* data, size_t bytes, const std::string& path, uint32_t* crc) {
  char* p = static_cast<char*>(data);
  size_t left = bytes;
  while (left > 0) {
    const ssize_t n = ::read(fd, p, std::min(left, kMaxIo));
    if (n < 0) {
      if (errno == EINTR) continue;
      return absl::ErrnoToStatus(errno, absl::StrCat("read ", path));
    }
    if (n == 0) return absl::DataLossError(absl::StrCat(path, ": unexpected end of file"));
    p += n;
    left -= static_cast<size_t>(n);
  }
  *crc = Crc(*crc, data, bytes);
  return absl::OkStatus();
}

absl::Status SyncDirectoryOf(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const std::string dir = parent.empty() ? std::string(".") : parent.string();
  Fd fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (fd.get() < 0) return absl::ErrnoToStatus(errno, absl::StrCat("open directory ", dir));
  if (::fsync(fd.get()) != 0) return absl::ErrnoToStatus(errno, absl::StrCat("fsync ", dir));
  return absl::OkStatus();
}

}  // namespace

absl::Status PrioritizedReplay::Save(const std::string& path) const {
  const std::string tmp = path + ".tmp";
  Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
  if (fd.get() < 0) return absl::ErrnoToStatus(errno, absl::StrCat("create ", tmp));

  const auto write_body = [&]() -> absl::Status {
    uint32_t crc = CrcInit();
    Header header = {};
    std::memcpy(header.magic, kMagic, sizeof(kMagic));
    header.version = kVersion;
    header.header_bytes = sizeof(Header);
    header.capacity = config_.capacity;
    header.row_width = row_width_;
    header.size = size_;
    header.total_inserts = total_inserts_;
    header.alpha = config_.alpha;
    UBSRL_RETURN_IF_ERROR(WriteAll(fd.get(), &header, sizeof(header), tmp, &crc));
    UBSRL_RETURN_IF_ERROR(WriteAll(fd.get(), slot_ids_.get(), size_ * sizeof(ItemId), tmp, &crc));
    std::array<double, 4096> chunk;
    for (size_t begin = 0; begin < size_; begin += chunk.size()) {
      const size_t n = std::min(chunk.size(), size_ - begin);
      for (size_t k = 0; k < n; ++k) chunk[k] = tree_.Get(begin + k);
      UBSRL_RETURN_IF_ERROR(WriteAll(fd.get(), chunk.data(), n * sizeof(double), tmp, &crc));
    }
    UBSRL_RETURN_IF_ERROR(
        WriteAll(fd.get(), rows_.get(), size_ * row_width_ * sizeof(float), tmp, &crc));
    Trailer trailer;
    std::memcpy(trailer.magic, kTrailerMagic, sizeof(kTrailerMagic));
    trailer.crc = crc;
    UBSRL_RETURN_IF_ERROR(WriteAll(fd.get(), &trailer, sizeof(trailer), tmp, &crc));
    if (::fsync(fd.get()) != 0) return absl::ErrnoToStatus(errno, absl::StrCat("fsync ", tmp));
    if (fd.Close() != 0) return absl::ErrnoToStatus(errno, absl::StrCat("close ", tmp));
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
      return absl::ErrnoToStatus(errno, absl::StrCat("rename ", tmp, " to ", path));
    }
    return absl::OkStatus();
  };
  const absl::Status written = write_body();
  if (!written.ok()) {
    ::unlink(tmp.c_str());
    return written;
  }
  return SyncDirectoryOf(path);
}

absl::Status PrioritizedReplay::Load(const std::string& path) {
  const absl::Status loaded = LoadInto(path);
  if (!loaded.ok()) Reset();
  return loaded;
}

absl::Status PrioritizedReplay::LoadInto(const std::string& path) {
  Reset();
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) {
    return absl::ErrnoToStatus(errno, absl::StrCat("open replay checkpoint ", path));
  }
  struct stat st;
  if (::fstat(fd.get(), &st) != 0) return absl::ErrnoToStatus(errno, absl::StrCat("stat ", path));
  const auto file_bytes = static_cast<uint64_t>(st.st_size);
  if (file_bytes < sizeof(Header) + sizeof(Trailer)) {
    return absl::DataLossError(
        absl::StrFormat("%s: %d bytes is too short for a replay checkpoint", path, file_bytes));
  }

  uint32_t crc = CrcInit();
  Header header;
  UBSRL_RETURN_IF_ERROR(ReadAll(fd.get(), &header, sizeof(header), path, &crc));
  if (std::memcmp(header.magic, kMagic, sizeof(kMagic)) != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ": not a ubsrl replay checkpoint (bad magic)"));
  }
  if (header.version != kVersion || header.header_bytes != sizeof(Header)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("%s: replay checkpoint version %d (header %d bytes); this build reads "
                        "version %d (%d bytes)",
                        path, header.version, header.header_bytes, kVersion, sizeof(Header)));
  }
  if (header.capacity != config_.capacity) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "%s: checkpoint capacity %d, store capacity %d", path, header.capacity, config_.capacity));
  }
  if (header.row_width != row_width_) {
    return absl::FailedPreconditionError(absl::StrFormat(
        "%s: checkpoint row_width %d, store row_width %d", path, header.row_width, row_width_));
  }
  if (header.alpha != config_.alpha) {
    return absl::FailedPreconditionError(
        absl::StrFormat("%s: checkpoint alpha %g, store alpha %g (priorities are stored "
                        "already raised to alpha)",
                        path, header.alpha, config_.alpha));
  }
  const uint64_t size = header.size;
  const uint64_t total = header.total_inserts;
  if (size != std::min<uint64_t>(total, config_.capacity)) {
    return absl::DataLossError(
        absl::StrFormat("%s: size %d does not fit total_inserts %d and capacity %d", path, size,
                        total, config_.capacity));
  }
  const uint64_t expected_bytes =
      sizeof(Header) + size * (sizeof(ItemId) + sizeof(double) + row_width_ * sizeof(float)) +
      sizeof(Trailer);
  if (file_bytes != expected_bytes) {
    return absl::DataLossError(
        absl::StrFormat("%s: %d bytes, expected %d for %d rows (truncated or padded)", path,
                        file_bytes, expected_bytes, size));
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
    return absl::DataLossError(absl::StrCat(path, ": checksum mismatch (corrupted file)"));
  }

  for (size_t slot = 0; slot < size; ++slot) {
    const ItemId id = slot_ids_[slot];
    if (id >= total || total - id > config_.capacity || SlotOf(id) != slot) {
      return absl::DataLossError(absl::StrFormat(
          "%s: slot %d holds id %d, impossible after %d inserts", path, slot, id, total));
    }
    if (!std::isfinite(priorities[slot]) || priorities[slot] < 0.0) {
      return absl::DataLossError(
          absl::StrFormat("%s: slot %d has priority %g", path, slot, priorities[slot]));
    }
  }
  for (size_t slot = 0; slot < size; ++slot) tree_.Set(slot, priorities[slot]);
  size_ = size;
  total_inserts_ = total;
  next_slot_ = SlotOf(total);
  return absl::OkStatus();
}

}  // namespace ubsrl::replay
