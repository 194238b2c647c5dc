#include "server/trainer/run_dir.h"

#include <filesystem>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "common/io/framed_file.h"
#include "common/status.h"

namespace ubsrl::trainer {
namespace {

// The frame magic of checkpoint.pb and best.pb (common/io/framed_file.h).
constexpr absl::string_view kCheckpointMagic = "UBSRLCKP";

}  // namespace

absl::Status PrepareRunDir(const RunDir& dir, bool resume) {
  std::error_code error;
  std::filesystem::create_directories(dir.path, error);
  if (error) {
    return absl::PermissionDeniedError(
        absl::StrCat("cannot create output directory '", dir.path, "': ", error.message()));
  }
  if (!std::filesystem::is_directory(dir.path, error)) {
    return absl::FailedPreconditionError(absl::StrCat("'", dir.path, "' is not a directory"));
  }
  const bool has_checkpoint = std::filesystem::exists(dir.checkpoint(), error);
  if (!resume && has_checkpoint) {
    return absl::FailedPreconditionError(
        absl::StrCat("'", dir.path,
                     "' already holds a checkpoint; resume it or choose another output "
                     "directory"));
  }
  if (!resume && std::filesystem::exists(dir.best(), error)) {
    return absl::FailedPreconditionError(
        absl::StrCat("'", dir.path,
                     "' holds a run's best.pb but no checkpoint (a run that ended before its first "
                     "checkpoint?); move best.pb away or choose another output directory"));
  }
  if (resume && !has_checkpoint) {
    return absl::NotFoundError(absl::StrCat("no checkpoint to resume in '", dir.path, "'"));
  }
  return absl::OkStatus();
}

absl::StatusOr<proto::Checkpoint> ReadCheckpoint(const std::string& path) {
  UBSRL_ASSIGN_OR_RETURN(const std::string payload, io::ReadFramedFile(path, kCheckpointMagic));
  proto::Checkpoint checkpoint;
  if (!checkpoint.ParseFromString(payload)) {
    return io::DamagedFileError(path, "its checksum holds, but the payload is not a checkpoint");
  }
  return checkpoint;
}

absl::Status WriteCheckpoint(const std::string& path, const proto::Checkpoint& checkpoint) {
  std::string payload;
  if (!checkpoint.SerializeToString(&payload)) {
    return absl::InternalError("cannot serialize the checkpoint");
  }
  return io::WriteFramedFile(path, kCheckpointMagic, payload);
}

}  // namespace ubsrl::trainer
