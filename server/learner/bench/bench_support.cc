#include "server/learner/bench/bench_support.h"

#include <signal.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>

#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace ubsrl::learner::bench {
namespace {

// The value of the first "<key>: value" line of `path` (blanks around both ignored).
std::optional<std::string> Field(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const size_t colon = line.find(':');
    if (colon != std::string::npos &&
        absl::StripAsciiWhitespace(absl::string_view(line).substr(0, colon)) == key) {
      return std::string(absl::StripAsciiWhitespace(absl::string_view(line).substr(colon + 1)));
    }
  }
  return std::nullopt;
}

}  // namespace

absl::StatusOr<Child> Child::Spawn(const std::vector<std::string>& argv, const std::string& log) {
  absl::StatusOr<ChildProcess> process = ChildProcess::Spawn(argv, log);
  if (!process.ok()) return process.status();
  return Child{.process = *std::move(process), .log = log};
}

std::string Child::LogTail(int lines) const {
  std::ifstream in(log);
  std::deque<std::string> tail;
  std::string line;
  while (std::getline(in, line)) {
    tail.push_back(line);
    if (static_cast<int>(tail.size()) > lines) tail.pop_front();
  }
  return absl::StrJoin(tail, "\n");
}

std::vector<int> StopAll(std::vector<Child>& children, std::chrono::milliseconds timeout) {
  for (Child& c : children) c.process.Signal(SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::vector<int> codes;
  for (Child& c : children) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    std::optional<int> code = c.process.Wait(std::max(left, std::chrono::milliseconds(0)));
    if (!code) {
      c.process.Signal(SIGKILL);
      code = c.process.Wait(std::chrono::seconds(5));
    }
    codes.push_back(code.value_or(-1));
  }
  return codes;
}

absl::StatusOr<double> CpuSeconds(pid_t pid) {
  std::ifstream in(absl::StrFormat("/proc/%d/stat", pid));
  std::string stat;
  if (!std::getline(in, stat)) return absl::NotFoundError(absl::StrFormat("no process %d", pid));
  // Fields after the command name (which may hold spaces) start at field 3; utime and stime
  // are fields 14 and 15.
  const size_t close = stat.rfind(')');
  if (close == std::string::npos) return absl::InternalError("unreadable /proc/PID/stat");
  const std::vector<std::string> f = absl::StrSplit(stat.substr(close + 2), ' ');
  int64_t utime = 0, stime = 0;
  if (f.size() < 13 || !absl::SimpleAtoi(f[11], &utime) || !absl::SimpleAtoi(f[12], &stime)) {
    return absl::InternalError("unreadable /proc/PID/stat");
  }
  return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double CpuSeconds(const std::vector<Child>& children) {
  double sum = 0;
  for (const Child& c : children) sum += CpuSeconds(c.process.pid()).value_or(0);
  return sum;
}

absl::StatusOr<int64_t> MemoryBytes(pid_t pid, const std::string& field) {
  const std::optional<std::string> value = Field(absl::StrFormat("/proc/%d/status", pid), field);
  int64_t kb = 0;
  if (!value || !absl::SimpleAtoi(absl::StripSuffix(*value, " kB"), &kb)) {
    return absl::NotFoundError(absl::StrFormat("no %s for process %d", field, pid));
  }
  return kb * 1024;
}

std::string CpuModel() {
  return absl::StrFormat("%s (family %s, model %s, %d logical CPUs)",
                         Field("/proc/cpuinfo", "model name").value_or("unknown CPU"),
                         Field("/proc/cpuinfo", "cpu family").value_or("?"),
                         Field("/proc/cpuinfo", "model").value_or("?"),
                         static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
}

absl::StatusOr<std::unique_ptr<TempDir>> TempDir::Create(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) {
    return absl::InternalError(absl::StrFormat("cannot make a directory like %s", pattern));
  }
  return std::unique_ptr<TempDir>(new TempDir(pattern));
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

}  // namespace ubsrl::learner::bench
