// The trainer's env-step loop allocates nothing per step: a run's allocation count does not
// grow with its length. Acting is uniform random and updates never start, so the count covers
// the trainer's own work (step, pack, route, insert, episode logging and reset).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "server/trainer/local_trainer.h"
#include "tests/support/alloc_counter.h"

namespace ubsrl::trainer {
namespace {

// Allocations during Run() of a td3 run of `steps` env steps on circle.
uint64_t RunAllocations(int64_t steps) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("ubsrl_trainer_alloc_" + std::to_string(::getpid())))
                              .string();
  std::filesystem::remove_all(dir);
  proto::TrainConfig c;
  c.set_scenario("circle");
  c.set_steps(steps);
  c.set_start_steps(steps);
  c.set_update_after(steps);
  c.set_eval_every(steps);
  c.set_eval_episodes(0);
  c.set_checkpoint_every(steps);
  proto::AlgorithmConfig* a = c.mutable_algorithm();
  a->set_algo("td3");
  a->set_batch_size(16);
  a->mutable_actor()->add_hidden(8);
  a->mutable_critic()->add_hidden(8);
  a->mutable_safe_replay()->set_capacity(8000);
  auto trainer = LocalTrainer::Create(c, {.out_dir = dir, .progress = nullptr});
  REQUIRE(trainer.ok());
  const uint64_t before = testing::AllocationCount();
  const auto result = (*trainer)->Run();
  const uint64_t allocations = testing::AllocationCount() - before;
  REQUIRE(result.ok());
  REQUIRE(result->env_steps == steps);
  std::filesystem::remove_all(dir);
  return allocations;
}

TEST_CASE("The env-step loop does not allocate", "[trainer][local][allocation]") {
  const uint64_t short_run = RunAllocations(1000);  // 2 episodes
  const uint64_t long_run = RunAllocations(6000);   // 12 episodes
  CHECK(short_run > 0);  // the counter is live: Run() starts an episode, writes a checkpoint
  CHECK(long_run == short_run);
}

}  // namespace
}  // namespace ubsrl::trainer
