#include "server/trainer/csv_log.h"

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cmath>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "common/check.h"
#include "common/io/atomic_file.h"
#include "common/status.h"

namespace ubsrl::trainer {
namespace {

// Rewrites `path` keeping the header and the rows at or before `step`; checks the header.
// Sets `*last_step` to the step of the last row kept and `*dropped_step` to the largest step
// of the rows dropped (-1 if none).
absl::Status KeepThroughStep(const std::string& path, const std::string& header, int64_t step,
                             int64_t* last_step, int64_t* dropped_step) {
  *last_step = -1;
  *dropped_step = -1;
  auto text = io::ReadFile(path);
  if (absl::IsNotFound(text.status())) return absl::OkStatus();
  if (!text.ok()) return text.status();
  if (text->empty()) return absl::OkStatus();
  std::string kept;
  bool first = true;
  for (absl::string_view line : absl::StrSplit(*text, '\n', absl::SkipEmpty())) {
    if (first) {
      if (line != header) {
        return absl::FailedPreconditionError(
            absl::StrCat(path, " has the columns '", line, "'; this run writes '", header, "'"));
      }
      first = false;
    } else {
      int64_t row_step = 0;
      const absl::string_view head = line.substr(0, line.find(','));
      if (!absl::SimpleAtoi(head, &row_step)) continue;
      if (row_step > step) {
        *dropped_step = std::max(*dropped_step, row_step);
        continue;
      }
      *last_step = row_step;
    }
    absl::StrAppend(&kept, line, "\n");
  }
  return io::WriteFileAtomically(path, kept);
}

}  // namespace

absl::StatusOr<std::unique_ptr<CsvLog>> CsvLog::Open(const std::string& path,
                                                     const std::vector<std::string>& columns,
                                                     bool resume, int64_t resume_step) {
  const std::string header = absl::StrJoin(columns, ",");
  int64_t last_step = -1, dropped_step = -1;
  if (resume) {
    UBSRL_RETURN_IF_ERROR(KeepThroughStep(path, header, resume_step, &last_step, &dropped_step));
  }
  std::FILE* file = std::fopen(path.c_str(), resume ? "a" : "w");
  if (file == nullptr) return absl::ErrnoToStatus(errno, absl::StrCat("open ", path));
  std::unique_ptr<CsvLog> log(new CsvLog(path, file, last_step, dropped_step));
  if (std::fseek(file, 0, SEEK_END) != 0) return absl::ErrnoToStatus(errno, "seek " + path);
  if (std::ftell(file) == 0) {
    std::fprintf(file, "%s\n", header.c_str());
    UBSRL_RETURN_IF_ERROR(log->End());
  }
  return log;
}

CsvLog::~CsvLog() { std::fclose(file_); }

void CsvLog::Separator() {
  if (row_started_) std::fputc(',', file_);
  row_started_ = true;
}

CsvLog& CsvLog::Int(int64_t v) {
  Separator();
  std::fprintf(file_, "%" PRId64, v);
  return *this;
}

CsvLog& CsvLog::Num(double v) {
  Separator();
  if (std::isnan(v)) {
    std::fputs("nan", file_);
  } else {
    std::fprintf(file_, "%.6g", v);
  }
  return *this;
}

CsvLog& CsvLog::Str(std::string_view v) {
  UBSRL_CHECK(v.find_first_of(",\"\n") == std::string_view::npos, "CSV field needs quoting");
  Separator();
  std::fwrite(v.data(), 1, v.size(), file_);
  return *this;
}

absl::Status CsvLog::End() {
  if (row_started_) std::fputc('\n', file_);
  row_started_ = false;
  if (std::fflush(file_) != 0 || std::ferror(file_)) {
    return absl::ErrnoToStatus(errno, absl::StrCat("write ", path_));
  }
  return absl::OkStatus();
}

}  // namespace ubsrl::trainer
