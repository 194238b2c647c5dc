// The actor's stepping path allocates nothing per env step once warm: EnvBatch::Step
// (scenarios, batched Act or random actions, packing, episode ends and resets), Batcher::Add
// and the unacked buffer's push, send and ack, with batches recycled through the pool.
#include <catch2/catch.hpp>
#include <memory>

#include "actors/batch_pool.h"
#include "actors/batcher.h"
#include "actors/env_batch.h"
#include "actors/unacked_buffer.h"
#include "tests/actors/test_snapshot.h"
#include "tests/support/alloc_counter.h"

namespace ubsrl::actor {
namespace {

TEST_CASE("The actor's step, batch and ack path does not allocate", "[actors][allocation]") {
  constexpr int kEnvs = 4;
  proto::TrainConfig config;
  config.set_scenario("circle");
  auto made = EnvBatch::Create(config, kEnvs);
  REQUIRE(made.ok());
  EnvBatch& envs = **made;
  auto policy = policy::Policy::Create(testing::SmallSnapshot(envs.spec(), 1), kEnvs);
  REQUIRE(policy.ok());
  const int width = envs.layout().width;
  BatchPool pool(width, 64, 9);
  Batcher batcher({.experiment_id = "exp", .stream_epoch = 1, .width = width, .max_rows = 64},
                  &pool);
  UnackedBuffer buffer(8, &pool);
  Rng rng(2);
  envs.Start(1, 0);
  int64_t episodes = 0;
  // Steps `n` times, the learner acking every batch after 4 more have been sent.
  auto run = [&](int n, bool random) {
    for (int step = 0; step < n; ++step) {
      envs.Step(**policy, random, rng);
      for (int e = 0; e < kEnvs; ++e) {
        episodes += envs.episode_end(e) != nullptr ? 1 : 0;
        if (auto sealed = batcher.Add(envs.row(e), envs.episode_end(e), 1, Clock::now())) {
          REQUIRE(buffer.Push(std::move(sealed)) == 0);
        }
      }
      while (buffer.NextUnsent() != nullptr) buffer.MarkSent();
      if (buffer.size() > 4) buffer.AckThrough(buffer.last_sequence() - 4);
    }
  };
  run(1200, /*random=*/true);  // warm: every pooled batch has held rows and episode ends
  run(1200, /*random=*/false);
  const uint64_t before = ubsrl::testing::AllocationCount();
  run(1500, /*random=*/true);
  run(1500, /*random=*/false);
  const uint64_t allocations = ubsrl::testing::AllocationCount() - before;
  CHECK(episodes >= 4 * kEnvs * 2);  // resets happened inside the counted steps too
  CHECK(allocations == 0);
  // The counter is live: a batch beyond the pool's warm ones is allocated.
  const uint64_t probe = ubsrl::testing::AllocationCount();
  BatchPool fresh(width, 64, 1);
  const std::unique_ptr<v1::ActorMessage> taken = fresh.Take();
  CHECK(ubsrl::testing::AllocationCount() > probe);
}

}  // namespace
}  // namespace ubsrl::actor
