// Test harness for the project's binaries (`ubsrl`, `ubsrl-learner`, `ubsrl-actor`), run as
// real processes from the build tree: UBSRL_BIN (set by ubsrl_test) names build/bin.
// Each Cli owns a fresh temporary directory, removed with it. A command runs to its end
// (Cli::operator(), Shell) or in the background (Cli::Start: a Process, stopped, killed and
// waited for by its pid; its destructor kills and reaps it, so a failing test leaves nothing
// running). Header-only; the helpers use Catch2 assertions, so call them from inside a test
// case.
#ifndef UBSRL_TESTS_SUPPORT_CLI_HARNESS_H_
#define UBSRL_TESTS_SUPPORT_CLI_HARNESS_H_

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/child_process.h"

extern char** environ;

namespace ubsrl::testing {

// What one command printed and how it ended.
struct CliRun {
  int code = -1;    // exit status; 128 + N when killed by signal N
  std::string out;  // stdout
  std::string err;  // stderr
  std::string both() const { return out + err; }
};

// The lines of `text`, without their '\n'.
inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// How often `what` occurs in `text`.
inline size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

inline bool Has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// `text` without the lines that contain `what` (e.g. a JSON's wall-clock speed field).
inline std::string WithoutLinesContaining(const std::string& text, const std::string& what) {
  std::string kept;
  for (const std::string& line : Lines(text)) {
    if (line.find(what) == std::string::npos) kept += line + "\n";
  }
  return kept;
}

// Each line of `text` without its last comma-separated field (e.g. episodes.csv without its
// wall_seconds, the one figure timing may change).
inline std::string WithoutLastField(const std::string& text) {
  std::string kept;
  for (const std::string& line : Lines(text)) kept += line.substr(0, line.rfind(',')) + "\n";
  return kept;
}

// A CSV line split at commas (for files without quoted fields).
inline std::vector<std::string> CsvFields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, ',');) out.push_back(field);
  return out;
}

inline std::string ReadText(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Polls `condition` every `poll` until it holds or `timeout` passes; returns whether it held.
inline bool Eventually(const std::function<bool()>& condition, std::chrono::milliseconds timeout,
                       std::chrono::milliseconds poll = std::chrono::milliseconds(50)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    if (condition()) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(poll);
  }
}

// One binary running in the background, stdin from /dev/null, stdout and stderr together in
// one log file. Everything acts on this child's pid only. Not thread-safe.
class Process {
 public:
  // Starts `binary` with `args` (argv[1..]); REQUIREs that it started. (ChildProcess:
  // default signal handling, stdin from /dev/null.)
  Process(const std::string& binary, const std::vector<std::string>& args, std::string log_path)
      : log_path_(std::move(log_path)), child_(Start(binary, args, log_path_)) {}
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return child_.pid(); }
  // Whether the child still runs (reaps it when it has ended).
  bool Running() { return !child_.Poll().has_value(); }
  // Sends `signal` to the child (nothing once it has been reaped).
  void Signal(int signal) { child_.Signal(signal); }
  void Stop() { Signal(SIGTERM); }
  void Kill() { Signal(SIGKILL); }
  // The exit status once the child has ended (128 + N when killed by signal N), waiting at
  // most `timeout`; nullopt when it still runs then.
  std::optional<int> Wait(std::chrono::milliseconds timeout) { return child_.Wait(timeout); }
  // Kill() and Wait() for it.
  int KillAndWait() {
    Kill();
    return Wait(std::chrono::seconds(30)).value_or(-1);
  }
  // What the child printed so far (stdout and stderr).
  std::string log() const { return ReadText(log_path_); }
  const std::string& log_path() const { return log_path_; }

 private:
  static ChildProcess Start(const std::string& binary, const std::vector<std::string>& args,
                            const std::string& log_path) {
    std::vector<std::string> argv = {binary};
    argv.insert(argv.end(), args.begin(), args.end());
    absl::StatusOr<ChildProcess> child = ChildProcess::Spawn(argv, log_path);
    INFO("starting " << binary << ": " << child.status());
    REQUIRE(child.ok());
    return *std::move(child);
  }

  std::string log_path_;
  ChildProcess child_;  // killed (SIGKILL) and reaped on destruction if it still runs
};

class Cli {
 public:
  Cli() {
    const char* bin = std::getenv("UBSRL_BIN");
    REQUIRE(bin != nullptr);  // before the directory, which a throwing constructor would leave
    bin_ = bin;
    static std::atomic<int> serial{0};
    dir_ = (std::filesystem::temp_directory_path() /
            ("ubsrl_cli_" + std::to_string(::getpid()) + "_" + std::to_string(serial++)))
               .string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~Cli() { std::filesystem::remove_all(dir_); }
  Cli(const Cli&) = delete;
  Cli& operator=(const Cli&) = delete;

  // A path inside this test's directory.
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  // build/bin/NAME.
  std::string binary(const std::string& name = "ubsrl") const { return bin_ + "/" + name; }
  // Writes `text` to path(name) and returns that path.
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
    return path(name);
  }

  // Starts build/bin/BINARY with `args` in the background, its output in path(log).
  std::unique_ptr<Process> Start(const std::string& binary, const std::vector<std::string>& args,
                                 const std::string& log) const {
    return std::make_unique<Process>(this->binary(binary), args, path(log));
  }

  // Runs `build/bin/ubsrl ARGS` (ARGS as a shell would split them), stdin from /dev/null.
  CliRun operator()(const std::string& args) const { return Shell("\"$BIN\" " + args); }

  // Runs `script` with sh; $BIN is build/bin/ubsrl, $BINDIR is build/bin, $DIR this test's
  // directory. stdout and stderr are collected apart.
  CliRun Shell(const std::string& script) const {
    const std::string out = path(".stdout"), err = path(".stderr");
    const std::string command = "BIN='" + binary() + "' BINDIR='" + bin_ + "' DIR='" + dir_ +
                                "'; export BIN BINDIR DIR; (" + script + ") < /dev/null > '" + out +
                                "' 2> '" + err + "'";
    const int status = std::system(command.c_str());
    CliRun r;
    if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.code = 128 + WTERMSIG(status);
    r.out = ReadText(out);
    r.err = ReadText(err);
    return r;
  }

 private:
  std::string dir_, bin_;
};

// The house format for refused input: exit 2, and stderr is exactly one line
// "<prefix>..." (default "ubsrl: ") that contains each of `words`. Nothing is asserted about
// stdout.
inline void RequireUsageError(const CliRun& r, const std::vector<std::string>& words,
                              const std::string& prefix = "ubsrl: ") {
  INFO("stdout: " << r.out);
  INFO("stderr: " << r.err);
  CHECK(r.code == 2);
  const std::vector<std::string> lines = Lines(r.err);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].rfind(prefix, 0) == 0);
  for (const std::string& w : words) {
    INFO("expected words: " << w);
    CHECK(Has(lines[0], w));
  }
}

}  // namespace ubsrl::testing

#endif  // UBSRL_TESTS_SUPPORT_CLI_HARNESS_H_
