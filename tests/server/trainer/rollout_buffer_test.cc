// RolloutBuffer (rollout_buffer.h): rows of interleaved trajectories linked by s' = s, a
// terminal row and a timeout left without successor, Clear(), and rows a real circle
// episode produces linked in order.
#include "server/trainer/rollout_buffer.h"

#include <catch2/catch.hpp>
#include <vector>

#include "common/algo/transition.h"
#include "sim/registry.h"

namespace ubsrl::trainer {
namespace {

const algo::EnvDims kDims{.robots = 1, .obs = 2, .state = 3, .action = 2};

std::vector<float> Row(const algo::TransitionLayout& layout, float s, float s2, bool done) {
  std::vector<float> row(layout.width, 0.0f);
  for (int k = 0; k < kDims.state; ++k) {
    row[layout.state + k] = s + 0.1f * k;
    row[layout.next_state + k] = s2 + 0.1f * k;
  }
  row[layout.done] = done ? 1.0f : 0.0f;
  return row;
}

TEST_CASE("Interleaved trajectories are linked by matching next states") {
  const algo::TransitionLayout layout(kDims);
  RolloutBuffer buffer(layout, 8);
  // Trajectory A: 1 -> 2 -> 3 -> 4 (terminal); B: 10 -> 11 -> 12, then a reset to 20 (a
  // timeout after 12: its next state 13 is never any row's state).
  buffer.Insert(Row(layout, 1, 2, false));    // 0
  buffer.Insert(Row(layout, 10, 11, false));  // 1
  buffer.Insert(Row(layout, 2, 3, false));    // 2
  buffer.Insert(Row(layout, 11, 12, false));  // 3
  buffer.Insert(Row(layout, 3, 4, true));     // 4 terminal
  buffer.Insert(Row(layout, 12, 13, false));  // 5 timeout
  buffer.Insert(Row(layout, 20, 21, false));  // 6 B's next episode
  // A row whose state is the terminal row's next state is not its successor.
  buffer.Insert(Row(layout, 4, 5, false));  // 7
  CHECK(buffer.full());
  const algo::Rollout r = buffer.View();
  CHECK(r.batch.size() == 8);
  const std::vector<int32_t> want = {2, 3, 4, 5, -1, -1, -1, -1};
  CHECK(std::vector<int32_t>(r.successor.begin(), r.successor.end()) == want);
  CHECK(r.batch.state()(0, 6) == 20.0f);
  CHECK(r.batch.weights.sum() == 8.0f);

  buffer.Clear();
  CHECK(buffer.size() == 0);
  buffer.Insert(Row(layout, 3, 4, false));  // row 2 of the old rollout is gone
  buffer.Insert(Row(layout, 4, 5, false));
  const algo::Rollout again = buffer.View();
  CHECK(std::vector<int32_t>(again.successor.begin(), again.successor.end()) ==
        std::vector<int32_t>{1, -1});
}

TEST_CASE("Each row of a real circle episode links to the next one") {
  auto env = sim::MakeScenario("circle", {});
  REQUIRE(env.ok());
  sim::Scenario& e = **env;
  const algo::EnvDims dims{.robots = e.spec().num_robots,
                           .obs = e.spec().obs_dim,
                           .state = e.spec().state_dim,
                           .action = 2};
  const algo::TransitionLayout layout(dims);
  RolloutBuffer buffer(layout, 300);
  e.Reset(3);
  std::vector<float> row(layout.width), state(dims.state), actions(dims.robots * dims.action, 0.3f);
  std::vector<algo::Tier> tiers(dims.robots, algo::Tier::kEvolution);
  for (int t = 0; t < 300; ++t) {
    std::copy(e.state().begin(), e.state().end(), state.begin());
    std::vector<float> obs(e.observations().begin(), e.observations().end());
    std::vector<float> trig(e.triggers().begin(), e.triggers().end());
    e.Step(actions);
    algo::PackTransition(layout,
                         {.state = state,
                          .next_state = e.state(),
                          .obs = obs,
                          .next_obs = e.observations(),
                          .actions = actions,
                          .rewards = e.rewards(),
                          .costs = e.costs(),
                          .triggers = trig,
                          .next_triggers = e.triggers(),
                          .done = false,
                          .tiers = tiers},
                         row);
    buffer.Insert(row);
    REQUIRE(!e.done());
  }
  const algo::Rollout r = buffer.View();
  for (int t = 0; t < 299; ++t) REQUIRE(r.successor[t] == t + 1);
  CHECK(r.successor[299] == -1);
}

}  // namespace
}  // namespace ubsrl::trainer
