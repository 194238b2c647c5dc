// `ubsrl train` through the built binary (UBSRL_BIN, set by ubsrl_test): exit codes, error
// lines, a tiny run, resume, and a clean stop on SIGINT.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "server/trainer/run_dir.h"

namespace ubsrl::trainer {
namespace {

const char* kTinyConfig = R"pb(
  scenario: "circle"
  steps: 3000
  start_steps: 1000
  update_after: 1000
  eval_every: 1500
  eval_episodes: 1
  checkpoint_every: 1000
  algorithm {
    algo: "td3"
    batch_size: 32
    actor { hidden: [ 16, 16 ] }
    critic { hidden: [ 16, 16 ] }
    safe_replay { capacity: 5000 }
  }
)pb";

struct Run {
  int code = -1;
  std::string output;  // stdout and stderr
};

class Cli {
 public:
  Cli()
      : dir_((std::filesystem::temp_directory_path() /
              ("ubsrl_train_cli_" + std::to_string(::getpid())))
                 .string()) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    const char* bin = std::getenv("UBSRL_BIN");
    REQUIRE(bin != nullptr);
    binary_ = std::string(bin) + "/ubsrl";
    std::ofstream(config()) << kTinyConfig;
  }
  ~Cli() { std::filesystem::remove_all(dir_); }

  std::string config() const { return dir_ + "/tiny.pbtxt"; }
  std::string out() const { return dir_ + "/run"; }
  const std::string& binary() const { return binary_; }

  // Runs `script` with sh, $BIN set to the binary; collects its exit code and output.
  Run Shell(const std::string& script) const {
    const std::string log = dir_ + "/output.txt";
    const std::string command =
        "BIN='" + binary_ + "'; export BIN; (" + script + ") > '" + log + "' 2>&1";
    const int status = std::system(command.c_str());
    Run r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream f(log);
    std::stringstream s;
    s << f.rdbuf();
    r.output = s.str();
    return r;
  }
  Run Train(const std::string& flags) const { return Shell("\"$BIN\" train " + flags); }

 private:
  std::string dir_;
  std::string binary_;
};

bool Has(const Run& r, const std::string& words) {
  return r.output.find(words) != std::string::npos;
}

TEST_CASE("train rejects bad input with exit code 2 and one error line", "[trainer][cli]") {
  Cli cli;
  const std::string out = " --out '" + cli.out() + "'";
  struct Case {
    std::string flags, says;
  };
  const Case cases[] = {
      {"--scenario circle" + out, "distributed learner is not available"},
      {"--local --scenario circle", "--out DIR is required"},
      {"--local extra" + out, "unexpected argument 'extra'"},
      {"--local --algo ppo" + out, "algorithm.algo 'ppo' is unknown"},
      {"--local --steps -5" + out, "steps must be >= 1, got -5"},
      {"--local --scenario nowhere" + out, "nowhere"},
      {"--local --robots 3 --scenario circle" + out, "robot"},
      {"--local --config /no/such/file.pbtxt" + out, "cannot open config file"},
      {"--local --resume" + out, "no checkpoint in"},
  };
  for (const Case& c : cases) {
    INFO(c.flags);
    const Run r = cli.Train(c.flags);
    INFO(r.output);
    CHECK(r.code == 2);
    CHECK(Has(r, "ubsrl: "));
    CHECK(Has(r, c.says));
  }
  std::ofstream(cli.config()) << "scenario: \"circle\"\nsteps: many\n";
  const Run parse = cli.Train("--local --config '" + cli.config() + "'" + out);
  INFO(parse.output);
  CHECK(parse.code == 2);
  CHECK(Has(parse, cli.config() + ":2:"));
  CHECK_FALSE(std::filesystem::exists(RunDir(cli.out()).checkpoint()));
}

TEST_CASE("train runs, refuses to overwrite, and resumes", "[trainer][cli]") {
  Cli cli;
  const std::string base = "--local --config '" + cli.config() + "' --out '" + cli.out() + "'";
  const Run first = cli.Train(base + " --seed 3");
  INFO(first.output);
  REQUIRE(first.code == 0);
  CHECK(Has(first, "done at env step 3000"));
  const RunDir run(cli.out());
  CHECK(std::filesystem::exists(run.episodes()));
  CHECK(std::filesystem::exists(run.eval()));
  CHECK(std::filesystem::exists(run.config()));
  auto checkpoint = ReadCheckpoint(run.checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->config().seed() == 3);  // the flag overrides the file

  const Run again = cli.Train(base + " --seed 3");
  CHECK(again.code == 2);
  CHECK(Has(again, "already holds a checkpoint"));

  const Run other = cli.Train(base + " --seed 3 --algo sac --resume");
  CHECK(other.code == 2);
  CHECK(Has(other, "algorithm.algo"));

  // Without --config, --resume starts from the checkpoint's config.
  const Run resumed = cli.Train("--local --resume --steps 4000 --out '" + cli.out() + "'");
  INFO(resumed.output);
  REQUIRE(resumed.code == 0);
  CHECK(Has(resumed, "resuming td3 on circle"));
  checkpoint = ReadCheckpoint(run.checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->env_steps() == 4000);
  CHECK(checkpoint->config().seed() == 3);
}

TEST_CASE("SIGINT stops train cleanly with a final checkpoint", "[trainer][cli]") {
  Cli cli;
  const RunDir run(cli.out());
  // Waits for the first logged episode (the loop is running) before the signal.
  const Run r = cli.Shell("\"$BIN\" train --local --config '" + cli.config() +
                          "' --steps 100000000 --out '" + cli.out() +
                          "' & pid=$!; "
                          "until [ \"$(wc -l < '" +
                          run.episodes() +
                          "' 2>/dev/null || echo 0)\" -ge 2 ]; do sleep 0.05; done; "
                          "kill -INT $pid; wait $pid");
  INFO(r.output);
  CHECK(r.code == 0);
  CHECK(Has(r, "stopped at env step"));
  CHECK(Has(r, "--resume"));
  const auto checkpoint = ReadCheckpoint(run.checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->env_steps() > 0);
  CHECK(checkpoint->env_steps() < 100000000);
}

}  // namespace
}  // namespace ubsrl::trainer
