// An append-only CSV file of training records (episodes.csv, eval.csv): a header line, then
// one line per record whose first column is the env step it was written at. Every row is
// flushed, so a crashed or stopped run leaves whole lines behind.
// Not thread-safe. Writing a row formats straight into the stdio buffer (no heap use).
#ifndef UBSRL_SERVER_TRAINER_CSV_LOG_H_
#define UBSRL_SERVER_TRAINER_CSV_LOG_H_

#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace ubsrl::trainer {

class CsvLog {
 public:
  // A new run truncates `path` and writes `columns` as the header. A resumed run (`resume`)
  // keeps the file, drops the rows past `resume_step` (written after the checkpoint it
  // resumes from) and appends; FailedPrecondition when the kept header differs from
  // `columns`. A missing file is created either way.
  static absl::StatusOr<std::unique_ptr<CsvLog>> Open(const std::string& path,
                                                      const std::vector<std::string>& columns,
                                                      bool resume, int64_t resume_step);
  ~CsvLog();
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;

  // One row, field by field in header order, then End(). Doubles print with 6 significant
  // digits ("nan" when not a number).
  CsvLog& Int(int64_t v);
  CsvLog& Num(double v);
  CsvLog& Str(std::string_view v);  // written verbatim: no commas or quotes (CHECKed)
  // Ends the row and flushes it; an I/O error so far becomes the status.
  absl::Status End();

  const std::string& path() const { return path_; }
  // The step of the last row kept from before a resume; -1 when there is none.
  int64_t resumed_last_step() const { return resumed_last_step_; }
  // The largest step of the rows a resume dropped (written after the checkpoint, by a run
  // that then crashed); -1 when there were none.
  int64_t resumed_dropped_step() const { return resumed_dropped_step_; }

 private:
  CsvLog(std::string path, std::FILE* file, int64_t resumed_last_step, int64_t resumed_dropped_step)
      : path_(std::move(path)),
        file_(file),
        resumed_last_step_(resumed_last_step),
        resumed_dropped_step_(resumed_dropped_step) {}
  void Separator();

  std::string path_;
  std::FILE* file_;
  int64_t resumed_last_step_;
  int64_t resumed_dropped_step_;
  bool row_started_ = false;
};

}  // namespace ubsrl::trainer

#endif  // UBSRL_SERVER_TRAINER_CSV_LOG_H_
