// PPO-Lag and CPO through the one-process trainer (local_trainer.h): a run updates once per
// full rollout (exactly steps / rollout_steps times), writes its logs and checkpoint with the
// on-policy metrics, keeps no replay store, resumes from its checkpoint, and refuses a
// random warm-up; the config fills OmniSafe's values for the fields it leaves unset.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "server/trainer/checkpoint_policy.h"
#include "server/trainer/local_trainer.h"
#include "server/trainer/run_config.h"
#include "server/trainer/run_dir.h"
#include "tests/support/temp_dir.h"

namespace ubsrl::trainer {
namespace {

proto::TrainConfig Tiny(const std::string& algo) {
  proto::TrainConfig c;
  c.set_scenario("circle");
  c.set_seed(3);
  c.set_steps(2000);
  c.set_eval_every(1000);
  c.set_eval_episodes(1);
  c.set_checkpoint_every(1000);
  proto::AlgorithmConfig* a = c.mutable_algorithm();
  a->set_algo(algo);
  a->set_rollout_steps(500);
  a->set_update_iters(2);
  a->set_minibatch_size(100);
  for (proto::NetworkConfig* n : {a->mutable_actor(), a->mutable_critic()}) n->add_hidden(16);
  return c;
}

absl::StatusOr<TrainResult> Train(const proto::TrainConfig& c, const std::string& dir,
                                  bool resume = false) {
  auto trainer = LocalTrainer::Create(c, {.out_dir = dir, .resume = resume, .progress = nullptr});
  if (!trainer.ok()) return trainer.status();
  return (*trainer)->Run();
}

std::string Header(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  return line;
}

TEST_CASE("On-policy runs update once per rollout and log their own metrics",
          "[trainer][on_policy]") {
  for (const std::string algo : {"ppo_lag", "cpo"}) {
    INFO(algo);
    testing::TempDir dir;
    const auto result = Train(Tiny(algo), dir.path());
    REQUIRE(result.ok());
    CHECK(result->env_steps == 2000);
    CHECK(result->rollout_updates == 4);  // 2000 / 500
    CHECK(result->safe_updates == 0);
    CHECK(result->unsafe_updates == 0);
    const RunDir run(dir.path());
    const std::string header = Header(run.eval());
    CHECK(header.find(",kl,") != std::string::npos);
    CHECK(header.find(algo == "cpo" ? "cpo_case" : "lagrange") != std::string::npos);
    auto checkpoint = ReadCheckpoint(run.checkpoint());
    REQUIRE(checkpoint.ok());
    CHECK(checkpoint->env_steps() == 2000);
    CHECK(checkpoint->update_rounds() == 4);
    CHECK(checkpoint->config().start_steps() == 0);
    // An eval of the checkpoint acts through the squashed Gaussian policy.
    auto policy = LoadCheckpointPolicy(*checkpoint);
    REQUIRE(policy.ok());
  }
}

TEST_CASE("An on-policy run resumes from its checkpoint", "[trainer][on_policy]") {
  testing::TempDir dir;
  proto::TrainConfig c = Tiny("ppo_lag");
  c.set_steps(1000);
  REQUIRE(Train(c, dir.path()).ok());
  c.set_steps(2000);
  const auto resumed = Train(c, dir.path(), /*resume=*/true);
  REQUIRE(resumed.ok());
  CHECK(resumed->env_steps == 2000);
  auto checkpoint = ReadCheckpoint(RunDir(dir.path()).checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->update_rounds() == 4);
}

TEST_CASE("On-policy configs take OmniSafe's values and refuse a random warm-up",
          "[trainer][on_policy]") {
  proto::TrainConfig c;
  c.mutable_algorithm()->set_algo("cpo");
  const proto::TrainConfig r = ResolveConfig(c, 1);
  CHECK(r.start_steps() == 0);
  CHECK(r.update_after() == 0);
  CHECK(r.algorithm().actor_lr() == 3e-4);
  CHECK(r.algorithm().critic_lr() == 1e-3);
  CHECK(r.algorithm().target_kl() == 0.01);
  CHECK(r.algorithm().actor().activation() == "tanh");
  CHECK(r.algorithm().actor().hidden_size() == 2);
  CHECK(r.algorithm().actor().hidden(0) == 64);
  c.mutable_algorithm()->set_algo("ppo_lag");
  CHECK(ResolveConfig(c, 1).algorithm().target_kl() == 0.02);
  CHECK(ResolveConfig(c, 1).algorithm().lagrange_lr() == 0.035);
  // An off-policy config keeps the shared defaults.
  c.mutable_algorithm()->set_algo("td3");
  CHECK(ResolveConfig(c, 1).start_steps() == 5000);
  CHECK(ResolveConfig(c, 1).algorithm().actor().activation() == "relu");

  testing::TempDir dir;
  proto::TrainConfig warm = Tiny("ppo_lag");
  warm.set_start_steps(100);
  const auto refused = Train(warm, dir.path());
  REQUIRE(!refused.ok());
  CHECK(std::string(refused.status().message()).find("start_steps must be 0") != std::string::npos);
}

}  // namespace
}  // namespace ubsrl::trainer
