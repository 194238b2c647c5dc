// The output directory of a training run (--out DIR):
//   config.pbtxt    the resolved config (text format)
//   episodes.csv    one row per training episode
//   eval.csv        one row per evaluation
//   checkpoint.pb   proto::Checkpoint in a frame "UBSRLCKP" (common/io/framed_file.h),
//                   replaced atomically
//   best.pb         the same, of the best safe evaluation so far (LocalTrainer)
// A directory holding a checkpoint belongs to a run: it is only reused to resume that run.
#ifndef UBSRL_SERVER_TRAINER_RUN_DIR_H_
#define UBSRL_SERVER_TRAINER_RUN_DIR_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ubsrl/checkpoint.pb.h"

namespace ubsrl::trainer {

struct RunDir {
  explicit RunDir(std::string dir) : path(std::move(dir)) {}

  std::string File(const char* name) const { return path + "/" + name; }
  std::string config() const { return File("config.pbtxt"); }
  std::string episodes() const { return File("episodes.csv"); }
  std::string eval() const { return File("eval.csv"); }
  std::string checkpoint() const { return File("checkpoint.pb"); }
  std::string best() const { return File("best.pb"); }

  std::string path;
};

// Creates the directory (and its parents) if needed. A new run (`resume` false) refuses a
// directory that already holds a checkpoint or a best.pb (FailedPrecondition); a resumed run
// needs a checkpoint (NotFound).
absl::Status PrepareRunDir(const RunDir& dir, bool resume);

// Reads checkpoint.pb-style files: NotFound when missing, FailedPrecondition when not a regular
// file, DataLoss "'<path>' is damaged: <reason>" when cut, padded, flipped, unframed (written
// by an older build) or not a checkpoint inside an intact frame (io::ReadFramedFile).
absl::StatusOr<proto::Checkpoint> ReadCheckpoint(const std::string& path);
// Serializes `checkpoint` into a frame and replaces `path` atomically (io::WriteFramedFile).
absl::Status WriteCheckpoint(const std::string& path, const proto::Checkpoint& checkpoint);

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_RUN_DIR_H_
