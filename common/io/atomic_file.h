// Crash-safe replacement of whole files (docs/design.md §6), the one way the project writes a file
// that readers may open at any time (checkpoints, best.pb, config.pbtxt, replay stores, SVG
// pictures; append-only CSV logs are not replaced and do not use it). A reader of the path
// sees the old file or the complete new one, also after a crash or a power loss.
#ifndef UBSRL_COMMON_IO_ATOMIC_FILE_H_
#define UBSRL_COMMON_IO_ATOMIC_FILE_H_

#include <cstddef>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/io/unique_fd.h"

namespace ubsrl::io {

// Streams a new version of one file. Open() creates a temp file beside `path`, named
// `path`.tmp.<pid>.<n> and created exclusively, so two writers (threads or processes) never
// share one; Append() writes to it; Commit() fsyncs and closes it, renames it over `path` and
// fsyncs the directory. Until Commit() has renamed, `path` is untouched: a writer destroyed
// without Commit(), or one whose Append()/Commit() failed, removes its temp file.
// Move-only; one thread at a time. Errors name the system call and the file (errno mapped by
// Abseil: a missing directory is NotFound, a read-only one PermissionDenied).
class AtomicFileWriter {
 public:
  // Refuses (FailedPrecondition) a `path` that is a directory.
  static absl::StatusOr<AtomicFileWriter> Open(std::string path);

  AtomicFileWriter(AtomicFileWriter&& other) noexcept;
  // Abandons this writer's own temp file, then takes over `other`'s.
  AtomicFileWriter& operator=(AtomicFileWriter&& other) noexcept;
  ~AtomicFileWriter();

  // Writes `bytes` at the end of the temp file: straight write(2) calls, no buffering, so
  // append pieces of KiBs rather than single fields. The first error abandons the writer
  // (temp removed); later calls return FailedPrecondition.
  absl::Status Append(const void* data, size_t bytes);
  absl::Status Append(absl::string_view bytes) { return Append(bytes.data(), bytes.size()); }

  // Makes the appended bytes the contents of `path`. Call once. An error before the rename
  // leaves `path` as it was and removes the temp file; an error fsyncing the directory after
  // the rename is reported, but `path` already holds the new contents.
  absl::Status Commit();

  const std::string& path() const { return path_; }
  // The temp file's name; empty once committed or abandoned.
  const std::string& temp_path() const { return temp_; }

 private:
  AtomicFileWriter(std::string path, std::string temp, UniqueFd fd);
  // Closes and removes the temp file (if any); returns `error`.
  absl::Status Abandon(absl::Status error);

  std::string path_;
  std::string temp_;
  UniqueFd fd_;
};

// Replaces `path` with `contents` through an AtomicFileWriter.
absl::Status WriteFileAtomically(const std::string& path, absl::string_view contents);

// The whole file. NotFound when it does not exist; FailedPrecondition for a directory or
// anything else that is not a regular file (a FIFO is refused, never waited on).
absl::StatusOr<std::string> ReadFile(const std::string& path);

}  // namespace ubsrl::io

#endif  // UBSRL_COMMON_IO_ATOMIC_FILE_H_
