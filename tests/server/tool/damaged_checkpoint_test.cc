// A run's checkpoint.pb and best.pb, damaged, through the built `ubsrl` binary: cut or with
// a bit flipped, each is refused by the commands that read it, with exit code 2 and one line
// naming the file and saying "damaged" (never read as a shorter, valid checkpoint).
#include <catch2/catch.hpp>
#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "tests/support/cli_harness.h"
#include "tests/support/tiny_run.h"

namespace ubsrl::testing {
namespace {

// The lengths a file of `size` bytes is cut to: every length below 64 (0 included: an empty
// file), every length in the last 64 bytes, and 40 more spread evenly between.
std::vector<size_t> CutLengths(size_t size) {
  std::set<size_t> lengths;
  for (size_t k = 0; k < 64 && k < size; ++k) {
    lengths.insert(k);
    lengths.insert(size - 1 - k);
  }
  for (size_t i = 1; i <= 40; ++i) lengths.insert(i * size / 41);
  return {lengths.begin(), lengths.end()};
}

// The bits flipped, one at a time: 32 spread evenly over the file (bit i % 8 of byte
// i * size / 32), and the last byte's top bit (the checksum).
std::vector<size_t> FlippedBits(size_t size) {
  std::vector<size_t> bits;
  for (size_t i = 0; i < 32; ++i) bits.push_back(8 * (i * size / 32) + i % 8);
  bits.push_back(8 * size - 1);
  return bits;
}

// Every damaged version of `good`, by cutting and by flipping.
std::vector<std::string> Damaged(const std::string& good) {
  std::vector<std::string> damaged;
  for (size_t length : CutLengths(good.size())) damaged.push_back(good.substr(0, length));
  for (size_t bit : FlippedBits(good.size())) {
    std::string bytes = good;
    bytes[bit / 8] = static_cast<char>(bytes[bit / 8] ^ (1 << (bit % 8)));
    damaged.push_back(bytes);
  }
  return damaged;
}

// Writes each damaged version of the file `name` inside the run, runs each of `commands`
// on it (each must refuse it: exit 2, one line naming the file and "damaged") and puts the
// good file back.
void RequireRefused(const Cli& cli, const std::string& name,
                    const std::vector<std::string>& commands) {
  const std::string file = cli.path("run/" + name);
  const std::string good = ReadText(file);
  REQUIRE(good.size() > 128);
  for (const std::string& bytes : Damaged(good)) {
    cli.Write("run/" + name, bytes);
    for (const std::string& command : commands) {
      INFO(name << " damaged to " << bytes.size() << " of " << good.size() << " bytes; ubsrl "
                << command);
      RequireUsageError(cli(command), {"'" + file + "' is damaged"});
    }
    cli.Write("run/" + name, good);
  }
}

TEST_CASE("eval and train --resume refuse a damaged checkpoint.pb or best.pb in one line",
          "[cli]") {
  Cli cli;
  TrainTinyRun(cli, "cost_limit: 1e9");  // a safe evaluation at step 1500: best.pb
  const std::string run = cli.path("run");
  RequireRefused(cli, "checkpoint.pb",
                 {"eval --run " + run + " --episodes 1",
                  "train --local --resume --out " + run + " --steps 3000"});
  RequireRefused(cli, "best.pb",
                 {"eval --run " + run + " --episodes 1 --best",
                  "train --local --resume --out " + run + " --steps 3000"});

  // The good files, put back, still work.
  const CliRun checkpoint = cli("eval --run " + run + " --episodes 1");
  INFO(checkpoint.both());
  CHECK(checkpoint.code == 0);
  const CliRun best = cli("eval --run " + run + " --episodes 1 --best");
  INFO(best.both());
  CHECK(best.code == 0);
  CHECK(Has(best.out, "best safe policy at env step 1500"));
}

}  // namespace
}  // namespace ubsrl::testing
