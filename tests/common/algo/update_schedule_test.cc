// update_schedule.h against the local trainer's schedule: rounds at multiples of
// update_every from update_after, rollouts at multiples of rollout_steps, and the steps
// after which acting changes (an update, the warm-up's end, a checkpoint, the budget).
#include "common/algo/update_schedule.h"

#include <catch2/catch.hpp>
#include <vector>

namespace ubsrl::algo {
namespace {

std::vector<int64_t> Steps(const proto::TrainConfig& c,
                           bool (*due)(const proto::TrainConfig&, int64_t), int64_t to) {
  std::vector<int64_t> out;
  for (int64_t t = 0; t <= to; ++t) {
    if (due(c, t)) out.push_back(t);
  }
  return out;
}

TEST_CASE("UpdateDueAfter: off-policy rounds at multiples of update_every from update_after",
          "[algo][schedule]") {
  proto::TrainConfig c;
  c.set_update_after(5);
  c.set_update_every(3);
  c.mutable_algorithm()->set_algo("td3");
  CHECK(Steps(c, UpdateDueAfter, 14) == std::vector<int64_t>{6, 9, 12});
  c.set_update_after(0);
  c.set_update_every(1);
  CHECK(Steps(c, UpdateDueAfter, 3) == std::vector<int64_t>{1, 2, 3});  // never at step 0
}

TEST_CASE("UpdateDueAfter: on-policy at multiples of rollout_steps", "[algo][schedule]") {
  proto::TrainConfig c;
  c.mutable_algorithm()->set_algo("cpo");
  c.mutable_algorithm()->set_rollout_steps(4);
  c.set_update_after(100);  // not the on-policy schedule's
  CHECK(Steps(c, UpdateDueAfter, 13) == std::vector<int64_t>{4, 8, 12});
  CHECK(AlgorithmIsOnPolicy("ppo_lag"));
  CHECK_FALSE(AlgorithmIsOnPolicy("ubsrl"));
}

TEST_CASE("ActingChangesAfter: updates, the warm-up's end, checkpoints and the budget",
          "[algo][schedule]") {
  proto::TrainConfig c;
  c.mutable_algorithm()->set_algo("ubsrl");
  c.set_start_steps(7);
  c.set_update_after(10);
  c.set_update_every(4);
  c.set_checkpoint_every(9);
  c.set_steps(23);
  CHECK(Steps(c, ActingChangesAfter, 30) ==
        std::vector<int64_t>{7, 9, 12, 16, 18, 20, 23, 24, 27, 28});
  c.set_start_steps(0);  // no warm-up: nothing changes at step 0
  CHECK(Steps(c, ActingChangesAfter, 9) == std::vector<int64_t>{9});
}

}  // namespace
}  // namespace ubsrl::algo
