// GAE over linked rows (gae.h) against a sequence computed by hand: two trajectories
// interleaved, one ending at a terminal state, one cut by a timeout (bootstrapped from V(s')).
#include "common/algo/gae.h"

#include <catch2/catch.hpp>
#include <vector>

namespace ubsrl::algo {
namespace {

TEST_CASE("GAE matches the hand-computed advantages and targets of two interleaved trajectories") {
  // Rows in arrival order: A0, B0, A1, B1 (timeout), A2 (terminal).
  const std::vector<float> signal = {1, 0, 2, 1, 5};
  const std::vector<float> done = {0, 0, 0, 0, 1};
  const std::vector<float> value = {1.0f, 0.5f, 2.0f, 1.5f, 0.0f};
  const std::vector<float> next_value = {2.0f, 1.5f, 0.0f, 3.0f, 7.0f};  // 7: ignored (terminal)
  const std::vector<int32_t> successor = {2, 3, 4, -1, -1};
  std::vector<float> adv(5), ret(5);
  ComputeGae({signal, done, value, next_value, successor}, /*gamma=*/0.9f, /*lambda=*/0.5f, adv,
             ret);
  // By hand (gamma lambda = 0.45):
  //   A2: delta = 5 - 0 = 5                        A = 5
  //   B1: delta = 1 + 0.9 * 3 - 1.5 = 2.2          A = 2.2 (cut: nothing carried)
  //   A1: delta = 2 + 0.9 * 0 - 2 = 0              A = 0 + 0.45 * 5 = 2.25
  //   B0: delta = 0 + 0.9 * 1.5 - 0.5 = 0.85       A = 0.85 + 0.45 * 2.2 = 1.84
  //   A0: delta = 1 + 0.9 * 2 - 1 = 1.8            A = 1.8 + 0.45 * 2.25 = 2.8125
  const std::vector<float> want_adv = {2.8125f, 1.84f, 2.25f, 2.2f, 5.0f};
  for (int k = 0; k < 5; ++k) {
    INFO("row " << k);
    CHECK(adv[k] == Approx(want_adv[k]).epsilon(1e-6));
    CHECK(ret[k] == Approx(want_adv[k] + value[k]).epsilon(1e-6));
  }
}

TEST_CASE("GAE with lambda 0 is the one-step TD error and with lambda 1 the discounted return") {
  // One trajectory of three steps ending at a terminal state, V = 0 everywhere.
  const std::vector<float> signal = {1, 2, 4}, done = {0, 0, 1}, zero = {0, 0, 0};
  const std::vector<int32_t> successor = {1, 2, -1};
  std::vector<float> adv(3), ret(3);
  ComputeGae({signal, done, zero, zero, successor}, 0.5f, 0.0f, adv, ret);
  CHECK(adv == std::vector<float>{1, 2, 4});
  ComputeGae({signal, done, zero, zero, successor}, 0.5f, 1.0f, adv, ret);
  CHECK(adv == std::vector<float>{1 + 0.5f * 2 + 0.25f * 4, 2 + 0.5f * 4, 4});
}

}  // namespace
}  // namespace ubsrl::algo
