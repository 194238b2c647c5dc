#include "common/child_process.h"

#include <signal.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <string>

#include "tests/support/temp_dir.h"

namespace ubsrl {
namespace {

TEST_CASE("a spawned child writes both stdout and stderr to its log", "[child_process]") {
  testing::TempDir dir;
  const std::string log = dir.File("child.log");
  auto child =
      ChildProcess::Spawn({"/bin/sh", "-c", "echo to-stdout; echo to-stderr >&2; exit 7"}, log);
  REQUIRE(child.ok());
  CHECK(child->Wait(std::chrono::seconds(30)) == 7);
  const std::string text = testing::ReadBytes(log);
  CHECK(text.find("to-stdout\n") != std::string::npos);
  CHECK(text.find("to-stderr\n") != std::string::npos);
}

TEST_CASE("a child starts with default SIGTERM handling and is stopped by its pid",
          "[child_process]") {
  // This process ignores SIGTERM; the child must not inherit that.
  struct sigaction ignore = {}, previous = {};
  ignore.sa_handler = SIG_IGN;
  REQUIRE(sigaction(SIGTERM, &ignore, &previous) == 0);
  auto child = ChildProcess::Spawn({"/bin/sleep", "30"}, "");
  sigaction(SIGTERM, &previous, nullptr);
  REQUIRE(child.ok());
  CHECK_FALSE(child->Poll().has_value());
  CHECK(child->Stop(std::chrono::seconds(10)) == 128 + SIGTERM);
}

TEST_CASE("a binary that does not exist is an error naming it", "[child_process]") {
  auto child = ChildProcess::Spawn({"/no/such/binary"}, "");
  REQUIRE_FALSE(child.ok());
  CHECK(std::string(child.status().message()).find("/no/such/binary") != std::string::npos);
}

}  // namespace
}  // namespace ubsrl
