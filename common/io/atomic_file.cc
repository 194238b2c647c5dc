#include "common/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <filesystem>
#include <utility>

#include "absl/strings/str_cat.h"

namespace ubsrl::io {
namespace {

// Largest single read()/write() request; Linux caps one call at 0x7ffff000 bytes.
constexpr size_t kMaxIo = size_t{1} << 30;
// Temp names taken by crashed writers (a recycled pid) are skipped up to this many times.
constexpr int kTempAttempts = 100;

absl::Status Errno(absl::string_view what, absl::string_view path) {
  return absl::ErrnoToStatus(errno, absl::StrCat(what, " '", path, "'"));
}

// Creates a fresh temp file beside `path`; sets `*temp` to its name.
absl::StatusOr<UniqueFd> CreateTemp(const std::string& path, std::string* temp) {
  static std::atomic<uint64_t> serial{0};
  for (int attempt = 0;; ++attempt) {
    *temp = absl::StrCat(path, ".tmp.", ::getpid(), ".", serial++);
    UniqueFd fd(::open(temp->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644));
    if (fd.valid()) return fd;
    if (errno != EEXIST || attempt + 1 == kTempAttempts) return Errno("create", *temp);
  }
}

absl::Status SyncDirectoryOf(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const std::string dir = parent.empty() ? std::string(".") : parent.string();
  UniqueFd fd(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (!fd.valid()) return Errno("open directory", dir);
  if (::fsync(fd.get()) != 0) return Errno("fsync directory", dir);
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<AtomicFileWriter> AtomicFileWriter::Open(std::string path) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    return absl::FailedPreconditionError(
        absl::StrCat("'", path, "' is a directory; cannot replace it with a file"));
  }
  std::string temp;
  absl::StatusOr<UniqueFd> fd = CreateTemp(path, &temp);
  if (!fd.ok()) return fd.status();
  return AtomicFileWriter(std::move(path), std::move(temp), *std::move(fd));
}

AtomicFileWriter::AtomicFileWriter(std::string path, std::string temp, UniqueFd fd)
    : path_(std::move(path)), temp_(std::move(temp)), fd_(std::move(fd)) {}

AtomicFileWriter::AtomicFileWriter(AtomicFileWriter&& other) noexcept
    : path_(std::exchange(other.path_, {})),
      temp_(std::exchange(other.temp_, {})),
      fd_(std::move(other.fd_)) {}

AtomicFileWriter& AtomicFileWriter::operator=(AtomicFileWriter&& other) noexcept {
  if (this != &other) {
    Abandon(absl::OkStatus()).IgnoreError();
    path_ = std::exchange(other.path_, {});
    temp_ = std::exchange(other.temp_, {});
    fd_ = std::move(other.fd_);
  }
  return *this;
}

AtomicFileWriter::~AtomicFileWriter() { Abandon(absl::OkStatus()).IgnoreError(); }

absl::Status AtomicFileWriter::Abandon(absl::Status error) {
  fd_.Close();
  if (!temp_.empty()) ::unlink(temp_.c_str());
  temp_.clear();
  return error;
}

absl::Status AtomicFileWriter::Append(const void* data, size_t bytes) {
  if (!fd_.valid()) {
    return absl::FailedPreconditionError(
        absl::StrCat("writing '", path_, "' after it failed or was committed"));
  }
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd_.get(), p, std::min(bytes, kMaxIo));
    if (n < 0) {
      if (errno == EINTR) continue;
      return Abandon(Errno("write", temp_));
    }
    p += n;
    bytes -= static_cast<size_t>(n);
  }
  return absl::OkStatus();
}

absl::Status AtomicFileWriter::Commit() {
  if (!fd_.valid()) {
    return absl::FailedPreconditionError(
        absl::StrCat("committing '", path_, "' after it failed or was committed"));
  }
  if (::fsync(fd_.get()) != 0) return Abandon(Errno("fsync", temp_));
  if (fd_.Close() != 0) return Abandon(Errno("close", temp_));
  if (::rename(temp_.c_str(), path_.c_str()) != 0) {
    return Abandon(
        absl::ErrnoToStatus(errno, absl::StrCat("rename '", temp_, "' to '", path_, "'")));
  }
  temp_.clear();
  return SyncDirectoryOf(path_);
}

absl::Status WriteFileAtomically(const std::string& path, absl::string_view contents) {
  absl::StatusOr<AtomicFileWriter> writer = AtomicFileWriter::Open(path);
  if (!writer.ok()) return writer.status();
  if (absl::Status s = writer->Append(contents); !s.ok()) return s;
  return writer->Commit();
}

absl::StatusOr<std::string> ReadFile(const std::string& path) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused below).
  UniqueFd fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC));
  if (!fd.valid()) return Errno("open", path);
  struct stat st;
  if (::fstat(fd.get(), &st) != 0) return Errno("stat", path);
  if (S_ISDIR(st.st_mode)) {
    return absl::FailedPreconditionError(absl::StrCat("'", path, "' is a directory, not a file"));
  }
  if (!S_ISREG(st.st_mode)) {
    return absl::FailedPreconditionError(absl::StrCat("'", path, "' is not a regular file"));
  }
  // One allocation for a file that keeps its size: the spare byte lets the read that sees
  // the end of the file land without growing the buffer.
  std::string out(static_cast<size_t>(st.st_size) + 1, '\0');
  size_t size = 0;
  while (true) {
    if (size == out.size()) out.resize(2 * out.size());  // the file grew while being read
    const ssize_t n = ::read(fd.get(), out.data() + size, std::min(out.size() - size, kMaxIo));
    if (n < 0) {
      if (errno == EINTR) continue;
      return Errno("read", path);
    }
    if (n == 0) break;
    size += static_cast<size_t>(n);
  }
  out.resize(size);
  return out;
}

}  // namespace ubsrl::io
