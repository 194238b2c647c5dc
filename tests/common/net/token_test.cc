#include "common/net/token.h"

#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include "tests/support/temp_dir.h"

namespace ubsrl::net {
namespace {

using testing::TempDir;
using testing::WriteBytes;

constexpr char kGood[] = "correct-horse-battery-staple";

// UBSRL_TOKEN unset while alive, restored after.
class NoTokenEnv {
 public:
  NoTokenEnv() {
    if (const char* v = std::getenv(kTokenEnv)) saved_ = v, had_ = true;
    unsetenv(kTokenEnv);
  }
  ~NoTokenEnv() {
    if (had_)
      setenv(kTokenEnv, saved_.c_str(), 1);
    else
      unsetenv(kTokenEnv);
  }

 private:
  std::string saved_;
  bool had_ = false;
};

TEST_CASE("ValidateToken takes 16 to 4096 visible ASCII characters", "[net][token]") {
  CHECK(ValidateToken(kGood).ok());
  CHECK(ValidateToken(std::string(16, 'a')).ok());
  CHECK(ValidateToken(std::string(4096, '~')).ok());
  CHECK(absl::IsInvalidArgument(ValidateToken(std::string(15, 'a'))));
  CHECK(absl::IsInvalidArgument(ValidateToken(std::string(4097, 'a'))));
  CHECK(absl::IsInvalidArgument(ValidateToken("")));
  const absl::Status space = ValidateToken("correct horse battery");
  CHECK(absl::IsInvalidArgument(space));
  CHECK(space.message().find("character 8") != std::string::npos);
  CHECK_FALSE(ValidateToken("correct-horse-battery\x01").ok());
  CHECK_FALSE(ValidateToken("correct-horse-battery-\xC3\xA9").ok());
  // The message never repeats the token.
  CHECK(space.message().find("horse") == std::string::npos);
}

TEST_CASE("LoadToken reads a file without its trailing newline and warns when others can read it",
          "[net][token]") {
  NoTokenEnv env;
  TempDir dir;
  const std::string file = dir.File("token");
  WriteBytes(file, std::string(kGood) + "\n");
  REQUIRE(chmod(file.c_str(), 0600) == 0);
  absl::StatusOr<Token> t = LoadToken(file);
  REQUIRE(t.ok());
  CHECK(t->value == kGood);
  CHECK(t->source == "--token-file " + file);
  CHECK(t->warning.empty());

  REQUIRE(chmod(file.c_str(), 0644) == 0);
  t = LoadToken(file);
  REQUIRE(t.ok());
  CHECK(t->warning.find("can be read by other users (mode 0644)") != std::string::npos);

  WriteBytes(file, "short\n");
  t = LoadToken(file);
  CHECK(absl::IsInvalidArgument(t.status()));
  CHECK(t.status().message().find("--token-file " + file + ": the token has 5 characters") !=
        std::string::npos);

  t = LoadToken(dir.File("missing"));
  CHECK(absl::IsNotFound(t.status()));
  CHECK(t.status().message().find("--token-file: cannot read") != std::string::npos);
}

TEST_CASE("LoadToken falls back to UBSRL_TOKEN, and to no token", "[net][token]") {
  NoTokenEnv env;
  absl::StatusOr<Token> t = LoadToken("");
  REQUIRE(t.ok());
  CHECK(t->value.empty());
  CHECK(t->source.empty());

  setenv(kTokenEnv, kGood, 1);
  t = LoadToken("");
  REQUIRE(t.ok());
  CHECK(t->value == kGood);
  CHECK(t->source == "UBSRL_TOKEN");

  setenv(kTokenEnv, "tiny", 1);
  t = LoadToken("");
  CHECK(absl::IsInvalidArgument(t.status()));
  CHECK(t.status().message().find("UBSRL_TOKEN: the token has 4 characters") != std::string::npos);

  // The file wins over the environment.
  TempDir dir;
  WriteBytes(dir.File("token"), "from-the-file-0123456789");
  REQUIRE(chmod(dir.File("token").c_str(), 0600) == 0);
  t = LoadToken(dir.File("token"));
  REQUIRE(t.ok());
  CHECK(t->value == "from-the-file-0123456789");
}

TEST_CASE("BearerMatches accepts exactly 'Bearer <token>'", "[net][token]") {
  const std::string good = BearerValue(kGood);
  CHECK(good == std::string("Bearer ") + kGood);
  CHECK(BearerMatches(kGood, good));
  CHECK_FALSE(BearerMatches(kGood, std::string("Bearer ") + "correct-horse-battery-stapl"));
  CHECK_FALSE(BearerMatches(kGood, good + "e"));
  CHECK_FALSE(BearerMatches(kGood, std::string("bearer ") + kGood));
  CHECK_FALSE(BearerMatches(kGood, kGood));
  CHECK_FALSE(BearerMatches(kGood, ""));
  CHECK_FALSE(BearerMatches(kGood, "Bearer "));
  std::string flipped = good;
  flipped.back() ^= 1;
  CHECK_FALSE(BearerMatches(kGood, flipped));
  // No expected token never matches (a learner without one does not call this).
  CHECK_FALSE(BearerMatches("", "Bearer "));
}

}  // namespace
}  // namespace ubsrl::net
