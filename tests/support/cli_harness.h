// Test harness for the project's binaries (`ubsrl`, and the learner and actor to come), run
// as real processes from the build tree: UBSRL_BIN (set by ubsrl_test) names build/bin.
// Each Cli owns a fresh temporary directory, removed with it. Header-only; the helpers use
// Catch2 assertions, so call them from inside a test case.
#ifndef UBSRL_TESTS_SUPPORT_CLI_HARNESS_H_
#define UBSRL_TESTS_SUPPORT_CLI_HARNESS_H_

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ubsrl::testing {

// What one command printed and how it ended.
struct CliRun {
  int code = -1;       // exit status; 128 + N when killed by signal N
  std::string out;     // stdout
  std::string err;     // stderr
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

inline std::string ReadText(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

class Cli {
 public:
  Cli() {
    static std::atomic<int> serial{0};
    dir_ = (std::filesystem::temp_directory_path() /
            ("ubsrl_cli_" + std::to_string(::getpid()) + "_" + std::to_string(serial++)))
               .string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    const char* bin = std::getenv("UBSRL_BIN");
    REQUIRE(bin != nullptr);
    bin_ = bin;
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

  // Runs `build/bin/ubsrl ARGS` (ARGS as a shell would split them), stdin from /dev/null.
  CliRun operator()(const std::string& args) const { return Shell("\"$BIN\" " + args); }

  // Runs `script` with sh; $BIN is build/bin/ubsrl, $BINDIR is build/bin, $DIR this test's
  // directory. stdout and stderr are collected apart.
  CliRun Shell(const std::string& script) const {
    const std::string out = path(".stdout"), err = path(".stderr");
    const std::string command = "BIN='" + binary() + "' BINDIR='" + bin_ + "' DIR='" + dir_ +
                                "'; export BIN BINDIR DIR; (" + script + ") < /dev/null > '" +
                                out + "' 2> '" + err + "'";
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
// "ubsrl: ..." that contains each of `words`. Nothing is asserted about stdout.
inline void RequireUsageError(const CliRun& r, const std::vector<std::string>& words) {
  INFO("stdout: " << r.out);
  INFO("stderr: " << r.err);
  CHECK(r.code == 2);
  const std::vector<std::string> lines = Lines(r.err);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].rfind("ubsrl: ", 0) == 0);
  for (const std::string& w : words) {
    INFO("expected words: " << w);
    CHECK(Has(lines[0], w));
  }
}

}  // namespace ubsrl::testing

#endif  // UBSRL_TESTS_SUPPORT_CLI_HARNESS_H_
