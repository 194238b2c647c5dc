// `ubsrl status`'s table (server/tool/status_table.h) from hand-made status messages: the
// stores and rate limiter of an off-policy run, the rollout of an on-policy one, the actors.
#include "server/tool/status_table.h"

#include <catch2/catch.hpp>
#include <string>

#include "tests/support/cli_harness.h"

namespace ubsrl::tool {
namespace {

using testing::Has;

v1::LearnerStatus Base() {
  v1::LearnerStatus s;
  s.set_experiment_id("circle-ubsrl-s1-0123");
  s.set_state("training");
  s.set_algo("ubsrl");
  s.set_scenario("circle");
  s.set_robots(1);
  s.set_env_steps(150000);
  s.set_env_steps_budget(300000);
  s.set_episodes(300);
  s.set_parameter_version(42);
  s.mutable_ingest()->set_batches_received(10);
  s.mutable_ingest()->set_transitions_received(320);
  s.mutable_ingest()->set_transitions_stored(300);
  return s;
}

TEST_CASE("the status table shows an off-policy run's stores and rate limiter", "[status]") {
  v1::LearnerStatus s = Base();
  s.set_safe_update_rounds(72500);
  s.set_unsafe_update_rounds(70000);
  s.mutable_safe_store()->set_size(120000);
  s.mutable_safe_store()->set_capacity(300000);
  s.mutable_unsafe_store()->set_size(30000);
  s.mutable_rate_limiter()->set_samples_per_insert(256);
  s.mutable_rate_limiter()->set_tolerance_rounds(16);
  v1::ActorStatus* a = s.add_actors();
  a->set_actor_id("actor-1");
  a->set_connected(true);
  a->set_policy_version(40);
  a->set_version_lag(2);
  const std::string t = StatusTable(s);
  INFO(t);
  CHECK(Has(t,
            "progress env step 150000 / 300000 (50.0%), 300 episodes, update rounds 72500 "
            "safe + 70000 unsafe, parameter version 42\n"));
  CHECK(Has(t, "U_S"));
  CHECK(Has(t, "U_D"));
  CHECK(Has(t, "limiter  256.0 samples per insert (tolerance 16 rounds)"));
  CHECK_FALSE(Has(t, "rollout"));
  CHECK(Has(t, "actors   1\n"));
  CHECK(Has(t, "actor-1"));
}

TEST_CASE("the status table shows an on-policy run's rollout instead of stores", "[status]") {
  v1::LearnerStatus s = Base();
  s.set_algo("ppo_lag");
  s.set_safe_update_rounds(7);
  s.mutable_rollout()->set_size(1920);
  s.mutable_rollout()->set_capacity(20000);
  s.mutable_rollout()->set_version(41);  // the board's, a moment older than the live 42
  s.mutable_ingest()->set_stale_transitions(64);
  const std::string t = StatusTable(s);
  INFO(t);
  CHECK(Has(t, "300 episodes, 7 rollout updates, parameter version 42\n"));
  CHECK(Has(t, "rollout  1920 / 20000 transitions of parameter version 41 (64 stale dropped)\n"));
  CHECK_FALSE(Has(t, "U_S"));
  CHECK_FALSE(Has(t, "limiter"));
  CHECK(Has(t, "ingest   10 batches, 320 transitions received, 300 stored"));
}

}  // namespace
}  // namespace ubsrl::tool
