#include "server/replay/beta_schedule.h"

#include <catch2/catch.hpp>

namespace ubsrl::replay {
namespace {

TEST_CASE("BetaSchedule rises linearly from beta0 to 1, then holds", "[beta_schedule]") {
  const BetaSchedule schedule(0.4, 1000);
  CHECK(schedule.At(0) == 0.4);
  CHECK(schedule.At(250) == Approx(0.55));
  CHECK(schedule.At(500) == Approx(0.7));
  CHECK(schedule.At(999) == Approx(0.4 + 0.6 * 0.999));
  CHECK(schedule.At(1000) == 1.0);
  CHECK(schedule.At(1'000'000'000) == 1.0);
}

TEST_CASE("BetaSchedule edge cases", "[beta_schedule]") {
  CHECK(BetaSchedule(0.4, 0).At(0) == 1.0);  // no annealing: 1 from the start
  CHECK(BetaSchedule(1.0, 100).At(50) == 1.0);
  CHECK(BetaSchedule(0.0, 4).At(1) == 0.25);
  ReplayConfig config;
  config.beta0 = 0.5;
  config.beta_anneal_steps = 10;
  CHECK(BetaSchedule(config).At(5) == 0.75);
}

}  // namespace
}  // namespace ubsrl::replay
