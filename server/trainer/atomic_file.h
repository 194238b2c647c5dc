// Crash-safe replacement of a whole file (DESIGN §6): the bytes go to `path`.tmp, which is
// fsynced and renamed over `path`, and then the directory is fsynced. A reader sees either the
// old file or the complete new one, also after a power loss.
#ifndef UBSRL_SERVER_TRAINER_ATOMIC_FILE_H_
#define UBSRL_SERVER_TRAINER_ATOMIC_FILE_H_

#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace ubsrl::trainer {

// Replaces `path` with `contents`. On error the old file is left as it was and the temp file
// is removed; the status names the failed system call and file (errno mapped by Abseil).
absl::Status WriteFileAtomically(const std::string& path, std::string_view contents);

// The whole file; NotFound when it does not exist.
absl::StatusOr<std::string> ReadFile(const std::string& path);

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_ATOMIC_FILE_H_
