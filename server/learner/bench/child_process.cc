#include "server/learner/bench/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

extern char** environ;

namespace ubsrl::learner::bench {
namespace {

int ExitCode(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return -1;
}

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

absl::StatusOr<std::unique_ptr<ChildProcess>> ChildProcess::Spawn(
    const std::vector<std::string>& argv, const std::string& log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int error = posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) {
    return absl::InternalError(absl::StrFormat("cannot start %s: %s", argv[0], strerror(error)));
  }
  return std::unique_ptr<ChildProcess>(new ChildProcess(pid, log_path));
}

ChildProcess::~ChildProcess() {
  if (!Poll()) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
}

std::optional<int> ChildProcess::Poll() {
  if (exit_code_) return exit_code_;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) == pid_) exit_code_ = ExitCode(status);
  return exit_code_;
}

void ChildProcess::Terminate() {
  if (terminated_ || Poll()) return;
  kill(pid_, SIGTERM);
  terminated_ = true;
}

int ChildProcess::Stop(std::chrono::milliseconds timeout) {
  Terminate();
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!Poll() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!exit_code_) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    exit_code_ = ExitCode(status);
  }
  return *exit_code_;
}

std::vector<int> StopAll(const std::vector<std::unique_ptr<ChildProcess>>& children,
                         std::chrono::milliseconds timeout) {
  for (const std::unique_ptr<ChildProcess>& c : children) c->Terminate();
  std::vector<int> codes;
  for (const std::unique_ptr<ChildProcess>& c : children) codes.push_back(c->Stop(timeout));
  return codes;
}

std::string ChildProcess::LogTail(int lines) const {
  std::ifstream in(log_path_);
  std::deque<std::string> tail;
  std::string line;
  while (std::getline(in, line)) {
    tail.push_back(line);
    if (static_cast<int>(tail.size()) > lines) tail.pop_front();
  }
  return absl::StrJoin(tail, "\n");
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

double CpuSeconds(const std::vector<std::unique_ptr<ChildProcess>>& children) {
  double sum = 0;
  for (const std::unique_ptr<ChildProcess>& c : children) sum += CpuSeconds(c->pid()).value_or(0);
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

std::string ExecutableDir() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().string();
}

std::string CpuModel() {
  const std::string name = Field("/proc/cpuinfo", "model name").value_or("unknown CPU");
  return absl::StrFormat("%s (family %s, model %s, %d logical CPUs)", name,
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
