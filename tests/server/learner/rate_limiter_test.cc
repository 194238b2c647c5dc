#include "server/learner/rate_limiter.h"

#include <catch2/catch.hpp>
#include <cstdint>

namespace ubsrl::learner {
namespace {

// The local trainer's rule (server/trainer/local_trainer.cc): after env step s (counted from
// 1), a round when s >= update_after and s % update_every == 0.
int64_t LocalTrainerRounds(int64_t update_after, int64_t update_every, int64_t env_steps) {
  int64_t rounds = 0;
  for (int64_t s = 1; s <= env_steps; ++s) {
    if (s >= update_after && s % update_every == 0) ++rounds;
  }
  return rounds;
}

TEST_CASE("RoundsDue counts a round at every even step from 1000", "[learner][rate_limiter]") {
  const RateLimiter limiter(1000, 2, 0);
  CHECK(limiter.RoundsDue(0) == 0);
  CHECK(limiter.RoundsDue(999) == 0);
  CHECK(limiter.RoundsDue(1000) == 1);
  CHECK(limiter.RoundsDue(1001) == 1);
  CHECK(limiter.RoundsDue(1002) == 2);
  CHECK(limiter.RoundsDue(3000) == 1001);
  for (int64_t s = 0; s <= 3000; ++s) {
    INFO("env step " << s);
    REQUIRE(limiter.RoundsDue(s) == LocalTrainerRounds(1000, 2, s));
  }
}

TEST_CASE("RoundsDue with an odd update_after starts at the next multiple",
          "[learner][rate_limiter]") {
  const RateLimiter limiter(5, 2, 0);
  CHECK(limiter.RoundsDue(4) == 0);
  CHECK(limiter.RoundsDue(5) == 0);
  CHECK(limiter.RoundsDue(6) == 1);
  CHECK(limiter.RoundsDue(7) == 1);
  CHECK(limiter.RoundsDue(8) == 2);
  CHECK(limiter.RoundsDue(10) == 3);
  for (int64_t s = 0; s <= 200; ++s) {
    INFO("env step " << s);
    REQUIRE(limiter.RoundsDue(s) == LocalTrainerRounds(5, 2, s));
  }
}

TEST_CASE("RoundsDue with update_after 0 has rounds at steps 2, 4, ...",
          "[learner][rate_limiter]") {
  const RateLimiter limiter(0, 2, 0);
  CHECK(limiter.RoundsDue(0) == 0);
  CHECK(limiter.RoundsDue(1) == 0);
  CHECK(limiter.RoundsDue(2) == 1);
  CHECK(limiter.RoundsDue(3) == 1);
  CHECK(limiter.RoundsDue(4) == 2);
  const RateLimiter every_step(0, 1, 0);
  CHECK(every_step.RoundsDue(0) == 0);
  CHECK(every_step.RoundsDue(1) == 1);
  CHECK(every_step.RoundsDue(50) == 50);
  for (int64_t s = 0; s <= 200; ++s) {
    INFO("env step " << s);
    REQUIRE(limiter.RoundsDue(s) == LocalTrainerRounds(0, 2, s));
    REQUIRE(every_step.RoundsDue(s) == LocalTrainerRounds(0, 1, s));
  }
}

TEST_CASE("RoundsDue matches the local trainer for other schedules", "[learner][rate_limiter]") {
  const int64_t schedules[][2] = {{1, 1}, {3, 3}, {7, 5}, {10, 4}, {50, 50}, {51, 50}};
  for (const auto& [after, every] : schedules) {
    const RateLimiter limiter(after, every, 0);
    for (int64_t s = 0; s <= 300; ++s) {
      INFO("update_after " << after << " update_every " << every << " env step " << s);
      REQUIRE(limiter.RoundsDue(s) == LocalTrainerRounds(after, every, s));
    }
  }
}

TEST_CASE("CanUpdate while rounds done are fewer than due", "[learner][rate_limiter]") {
  const RateLimiter limiter(1000, 2, 3);
  CHECK_FALSE(limiter.CanUpdate(999, 0));
  CHECK(limiter.CanUpdate(1000, 0));
  CHECK_FALSE(limiter.CanUpdate(1000, 1));
  CHECK(limiter.CanUpdate(1006, 3));  // 4 due
  CHECK_FALSE(limiter.CanUpdate(1006, 4));
}

TEST_CASE("CanIngest up to a backlog of exactly the tolerance", "[learner][rate_limiter]") {
  const RateLimiter limiter(1000, 2, 3);
  CHECK(limiter.tolerance_rounds() == 3);
  CHECK(limiter.update_every() == 2);
  // At 1006 env steps 4 rounds are due.
  CHECK(limiter.CanIngest(1006, 4));        // backlog 0
  CHECK(limiter.CanIngest(1006, 1));        // backlog 3 == tolerance
  CHECK_FALSE(limiter.CanIngest(1006, 0));  // backlog 4 == tolerance + 1
  CHECK(limiter.CanIngest(999, 0));         // nothing due yet

  const RateLimiter strict(0, 1, 0);
  CHECK(strict.CanIngest(5, 5));
  CHECK_FALSE(strict.CanIngest(5, 4));
}

}  // namespace
}  // namespace ubsrl::learner
