#include "common/algo/config_validation.h"

#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace ubsrl::algo {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
const EnvDims kDims{.robots = 3, .obs = 34, .state = 24, .action = 2};

// A bad value and the words its error must contain (the field path and the value).
struct Rule {
  std::string name;
  std::function<void(proto::TrainConfig*)> breaks;
  std::vector<std::string> says;
};

proto::AlgorithmConfig* A(proto::TrainConfig* c) { return c->mutable_algorithm(); }

std::vector<Rule> Rules() {
  return {
      {"unknown algo",
       [](auto* c) { A(c)->set_algo("ppo"); },
       {"algorithm.algo", "'ppo'",
        "ubsrl, simplified_ubsrl, td3, sac, td3_lag, sac_lag, ppo_lag, cpo, cvpo"}},
      {"unknown network activation",
       [](auto* c) { A(c)->mutable_critic()->set_activation("sigmoid"); },
       {"algorithm.critic.activation 'sigmoid' is unknown; known: relu, tanh"}},
      {"identity is no hidden activation",
       [](auto* c) { A(c)->mutable_actor()->set_activation("identity"); },
       {"algorithm.actor.activation 'identity' is unknown"}},
      {"on-policy rollout_steps 0",
       [](auto* c) {
         A(c)->set_algo("ppo_lag");
         A(c)->set_rollout_steps(0);
       },
       {"algorithm.rollout_steps must be >= 1, got 0"}},
      {"on-policy rollout_steps too many",
       [](auto* c) {
         A(c)->set_algo("cpo");
         A(c)->set_rollout_steps(20000000);
       },
       {"algorithm.rollout_steps", "20000000"}},
      {"on-policy clip_ratio 1",
       [](auto* c) {
         A(c)->set_algo("ppo_lag");
         A(c)->set_clip_ratio(1);
       },
       {"algorithm.clip_ratio must be in (0, 1)"}},
      {"on-policy target_kl 0",
       [](auto* c) {
         A(c)->set_algo("cpo");
         A(c)->set_target_kl(0);
       },
       {"algorithm.target_kl must be > 0, got 0"}},
      {"on-policy minibatch 0",
       [](auto* c) {
         A(c)->set_algo("ppo_lag");
         A(c)->set_minibatch_size(0);
       },
       {"algorithm.minibatch_size must be >= 1, got 0"}},
      {"on-policy cg_iters 0",
       [](auto* c) {
         A(c)->set_algo("cpo");
         A(c)->set_cg_iters(0);
       },
       {"algorithm.cg_iters must be >= 1, got 0"}},
      {"cvpo samples 0",
       [](auto* c) {
         A(c)->set_algo("cvpo");
         A(c)->set_cvpo_samples(0);
       },
       {"algorithm.cvpo_samples must be >= 1, got 0"}},
      {"cvpo kl_std 0",
       [](auto* c) {
         A(c)->set_algo("cvpo");
         A(c)->set_cvpo_kl_std(0);
       },
       {"algorithm.cvpo_kl_std must be > 0, got 0"}},
      {"cvpo E-step batch too large",
       [](auto* c) {
         A(c)->set_algo("cvpo");
         A(c)->set_cvpo_samples(100000);
       },
       {"algorithm.batch_size * algorithm.cvpo_samples (512 * 100000)"}},
      {"on-policy with a random warm-up",
       [](auto* c) {
         A(c)->set_algo("ppo_lag");
         c->set_start_steps(10);
       },
       {"start_steps must be 0 for the on-policy algorithm 'ppo_lag'", "got 10"}},
      {"actor_lr <= 0",
       [](auto* c) { A(c)->set_actor_lr(-1); },
       {"algorithm.actor_lr must be > 0, got -1"}},
      {"critic_lr NaN",
       [](auto* c) { A(c)->set_critic_lr(kNan); },
       {"algorithm.critic_lr must be > 0, got nan"}},
      {"lyapunov_lr 0",
       [](auto* c) { A(c)->set_lyapunov_lr(0); },
       {"algorithm.lyapunov_lr must be > 0, got 0"}},
      {"reward_scale <= 0",
       [](auto* c) { A(c)->set_reward_scale(-2); },
       {"algorithm.reward_scale must be > 0, got -2"}},
      {"concurrent_tiers without a recovery tier",
       [](auto* c) {
         A(c)->set_algo("td3");
         A(c)->set_concurrent_tiers(true);
       },
       {"algorithm.concurrent_tiers", "'td3' has no recovery tier"}},
      {"recovery_smoothness < 0",
       [](auto* c) { A(c)->set_recovery_smoothness(-0.5); },
       {"algorithm.recovery_smoothness must be finite and >= 0, got -0.5"}},
      {"unknown precision",
       [](auto* c) { A(c)->set_precision("fp16"); },
       {"algorithm.precision 'fp16' is unknown; known: fp32, bf16"}},
      {"batch_size 0",
       [](auto* c) { A(c)->set_batch_size(0); },
       {"algorithm.batch_size must be >= 1, got 0"}},
      {"batch_size > safe capacity",
       [](auto* c) { A(c)->mutable_safe_replay()->set_capacity(100); },
       {"algorithm.batch_size (512)", "algorithm.safe_replay.capacity (100)"}},
      {"batch_size > unsafe capacity",
       [](auto* c) { A(c)->mutable_unsafe_replay()->set_capacity(511); },
       {"algorithm.batch_size (512)", "algorithm.unsafe_replay.capacity (511)"}},
      {"gamma 0", [](auto* c) { A(c)->set_gamma(0); }, {"algorithm.gamma must be in (0, 1]"}},
      {"gamma > 1",
       [](auto* c) { A(c)->set_gamma(1.01); },
       {"algorithm.gamma must be in (0, 1], got 1.01"}},
      {"tau 1", [](auto* c) { A(c)->set_tau(1); }, {"algorithm.tau must be in (0, 1), got 1"}},
      {"max_grad_norm < 0",
       [](auto* c) { A(c)->set_max_grad_norm(-0.5); },
       {"algorithm.max_grad_norm", "-0.5"}},
      {"actor width 0",
       [](auto* c) {
         A(c)->mutable_actor()->add_hidden(64);
         A(c)->mutable_actor()->add_hidden(0);
       },
       {"algorithm.actor.hidden[1]", "got 0"}},
      {"critic width < 0",
       [](auto* c) { A(c)->mutable_critic()->add_hidden(-8); },
       {"algorithm.critic.hidden[0]", "got -8"}},
      {"lyapunov width huge",
       [](auto* c) { A(c)->mutable_lyapunov()->add_hidden(1 << 24); },
       {"algorithm.lyapunov.hidden[0]", "in [1, 65536]"}},
      {"lyapunov_features 0",
       [](auto* c) { A(c)->set_lyapunov_features(0); },
       {"algorithm.lyapunov_features must be >= 1, got 0"}},
      {"policy_delay 0",
       [](auto* c) { A(c)->set_policy_delay(0); },
       {"algorithm.policy_delay must be >= 1, got 0"}},
      {"negative policy_noise",
       [](auto* c) { A(c)->set_policy_noise(-0.2); },
       {"algorithm.policy_noise", "-0.2"}},
      {"negative noise_clip",
       [](auto* c) { A(c)->set_noise_clip(-1); },
       {"algorithm.noise_clip", "-1"}},
      {"negative exploration_noise",
       [](auto* c) { A(c)->set_exploration_noise(-0.1); },
       {"algorithm.exploration_noise", "-0.1"}},
      {"sac_alpha_init 0",
       [](auto* c) { A(c)->set_sac_alpha_init(0); },
       {"algorithm.sac_alpha_init must be > 0, got 0"}},
      {"sac_target_entropy inf",
       [](auto* c) { A(c)->set_sac_target_entropy(std::numeric_limits<double>::infinity()); },
       {"algorithm.sac_target_entropy", "inf"}},
      {"trigger_threshold 0",
       [](auto* c) { A(c)->set_trigger_threshold(0); },
       {"algorithm.trigger_threshold must be in (0, 1], got 0"}},
      {"trigger_threshold > 1",
       [](auto* c) { A(c)->set_trigger_threshold(1.5); },
       {"algorithm.trigger_threshold must be in (0, 1], got 1.5"}},
      {"gamma_cost 0", [](auto* c) { A(c)->set_gamma_cost(0); }, {"algorithm.gamma_cost"}},
      {"gamma_cost 1", [](auto* c) { A(c)->set_gamma_cost(1); }, {"algorithm.gamma_cost"}},
      {"safety_factor 0",
       [](auto* c) { A(c)->set_safety_factor(0); },
       {"algorithm.safety_factor must be > 0"}},
      {"negative lyapunov_alpha",
       [](auto* c) { A(c)->set_lyapunov_alpha(-1); },
       {"algorithm.lyapunov_alpha", "-1"}},
      {"lambda_lr 0", [](auto* c) { A(c)->set_lambda_lr(0); }, {"algorithm.lambda_lr"}},
      {"lambda_max 0", [](auto* c) { A(c)->set_lambda_max(0); }, {"algorithm.lambda_max"}},
      {"lambda_init > lambda_max",
       [](auto* c) { A(c)->set_lambda_init(200); },
       {"algorithm.lambda_init must be in [0, algorithm.lambda_max = 100], got 200"}},
      {"critic_unsafe_fraction > 1",
       [](auto* c) { A(c)->set_critic_unsafe_fraction(1.5); },
       {"algorithm.critic_unsafe_fraction must be in [0, 1], got 1.5"}},
      {"negative cost_limit",
       [](auto* c) { A(c)->set_cost_limit(-25); },
       {"algorithm.cost_limit", "-25"}},
      {"lagrange_lr 0", [](auto* c) { A(c)->set_lagrange_lr(0); }, {"algorithm.lagrange_lr"}},
      {"negative lagrange_init",
       [](auto* c) { A(c)->set_lagrange_init(-1); },
       {"algorithm.lagrange_init"}},
      {"lagrange_init > lambda_max",
       [](auto* c) { A(c)->set_lagrange_init(101); },
       {"algorithm.lagrange_init must be in [0, algorithm.lambda_max = 100], got 101"}},
      {"lagrange_window 0",
       [](auto* c) { A(c)->set_lagrange_window(0); },
       {"algorithm.lagrange_window must be in [1, 1000] episodes, got 0"}},
      {"gamma_cost_lag > 1",
       [](auto* c) { A(c)->set_gamma_cost_lag(2); },
       {"algorithm.gamma_cost_lag"}},
      {"replay capacity 0",
       [](auto* c) { A(c)->mutable_safe_replay()->set_capacity(0); },
       {"algorithm.safe_replay.capacity must be >= 1, got 0"}},
      {"replay alpha NaN",
       [](auto* c) { A(c)->mutable_unsafe_replay()->set_alpha(kNan); },
       {"algorithm.unsafe_replay.alpha", "nan"}},
      {"replay beta0 > 1",
       [](auto* c) { A(c)->mutable_safe_replay()->set_beta0(1.2); },
       {"algorithm.safe_replay.beta0 must be in [0, 1], got 1.2"}},
      {"replay eps 0",
       [](auto* c) { A(c)->mutable_safe_replay()->set_eps(0); },
       {"algorithm.safe_replay.eps must be > 0, got 0"}},
      {"empty scenario", [](auto* c) { c->set_scenario(""); }, {"scenario must be"}},
      {"negative robots", [](auto* c) { c->set_robots(-2); }, {"robots must be >= 0, got -2"}},
      {"steps 0", [](auto* c) { c->set_steps(0); }, {"steps must be >= 1, got 0"}},
      {"negative start_steps", [](auto* c) { c->set_start_steps(-1); }, {"start_steps"}},
      {"negative update_after", [](auto* c) { c->set_update_after(-5); }, {"update_after"}},
      {"update_every 0",
       [](auto* c) { c->set_update_every(0); },
       {"update_every must be >= 1, got 0"}},
      {"updates_per_round 0",
       [](auto* c) { c->set_updates_per_round(0); },
       {"updates_per_round must be >= 1"}},
      {"eval_every 0", [](auto* c) { c->set_eval_every(0); }, {"eval_every must be >= 1"}},
      {"negative eval_episodes", [](auto* c) { c->set_eval_episodes(-1); }, {"eval_episodes"}},
      {"checkpoint_every 0",
       [](auto* c) { c->set_checkpoint_every(0); },
       {"checkpoint_every must be >= 1"}},
  };
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("ubsrl_config_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::trunc);
  f << text;
}

TEST_CASE("The default configs are valid", "[algo][config]") {
  CHECK(ValidateTrainConfig(proto::TrainConfig()).ok());
  CHECK(ValidateAlgorithmConfig(proto::AlgorithmConfig(), kDims).ok());
  for (const std::string& algo : AlgorithmNames()) {
    proto::TrainConfig c;
    c.mutable_algorithm()->set_algo(algo);
    CHECK(ValidateTrainConfig(c).ok());
  }
  CHECK(AlgorithmNames().size() == 9);
  CHECK(AlgorithmIsOnPolicy("ppo_lag"));
  CHECK(AlgorithmIsOnPolicy("cpo"));
  CHECK_FALSE(AlgorithmIsOnPolicy("sac_lag"));
  CHECK(AlgorithmUsesUnsafeStore("ubsrl"));
  CHECK(AlgorithmUsesUnsafeStore("simplified_ubsrl"));
  CHECK_FALSE(AlgorithmUsesUnsafeStore("td3_lag"));
}

TEST_CASE("Every config rule names its field and the bad value", "[algo][config]") {
  for (const Rule& rule : Rules()) {
    DYNAMIC_SECTION(rule.name) {
      proto::TrainConfig c;
      rule.breaks(&c);
      const absl::Status s = ValidateTrainConfig(c);
      REQUIRE(absl::IsInvalidArgument(s));
      for (const std::string& words : rule.says) {
        INFO(s.message());
        CHECK(std::string(s.message()).find(words) != std::string::npos);
      }
    }
  }
}

TEST_CASE("The unsafe store is only checked for the UBSRL variants", "[algo][config]") {
  proto::TrainConfig c;
  c.mutable_algorithm()->mutable_unsafe_replay()->set_capacity(0);
  const absl::Status s = ValidateTrainConfig(c);
  REQUIRE(absl::IsInvalidArgument(s));
  CHECK(std::string(s.message()).find("algorithm.unsafe_replay.capacity") != std::string::npos);
  c.mutable_algorithm()->set_algo("sac_lag");
  CHECK(ValidateTrainConfig(c).ok());
}

TEST_CASE("Algorithm configs are checked against the env sizes", "[algo][config]") {
  EnvDims no_obs = kDims;
  no_obs.obs = 0;
  const absl::Status s = ValidateAlgorithmConfig(proto::AlgorithmConfig(), no_obs);
  REQUIRE(absl::IsInvalidArgument(s));
  CHECK(std::string(s.message()).find("observation size") != std::string::npos);
  proto::AlgorithmConfig bad;
  bad.set_tau(0);
  CHECK(std::string(ValidateAlgorithmConfig(bad, kDims).message()).find("algorithm.tau") !=
        std::string::npos);
}

TEST_CASE("Text-format configs load with defaults for the rest", "[algo][config]") {
  const std::string path = TempPath("good.pbtxt");
  WriteText(path,
            "# a comment\n"
            "scenario: \"formation_circle\"\n"
            "robots: 4\n"
            "algorithm { algo: \"td3\" critic { hidden: [64, 32] } }\n");
  const auto c = LoadTrainConfig(path);
  REQUIRE(c.ok());
  CHECK(c->scenario() == "formation_circle");
  CHECK(c->robots() == 4);
  CHECK(c->algorithm().algo() == "td3");
  REQUIRE(c->algorithm().critic().hidden_size() == 2);
  CHECK(c->algorithm().critic().hidden(1) == 32);
  CHECK(c->steps() == 300000);
  CHECK(c->algorithm().batch_size() == 512);
  std::filesystem::remove(path);
}

TEST_CASE("Text-format parse errors give file, line and column", "[algo][config]") {
  const std::string path = TempPath("bad.pbtxt");
  SECTION("unknown field") {
    WriteText(path, "scenario: \"circle\"\n  stepz: 10\n");
    const auto c = LoadTrainConfig(path);
    REQUIRE(absl::IsInvalidArgument(c.status()));
    const std::string m(c.status().message());
    INFO(m);
    CHECK(m.rfind(path + ":2:", 0) == 0);  // line 2; the column is where protobuf stopped
    CHECK(m.find("stepz") != std::string::npos);
  }
  SECTION("malformed value") {
    WriteText(path, "steps: 10\nalgorithm {\n  batch_size: \"big\"\n}\n");
    const auto c = LoadTrainConfig(path);
    REQUIRE(absl::IsInvalidArgument(c.status()));
    INFO(c.status().message());
    CHECK(std::string(c.status().message()).rfind(path + ":3:", 0) == 0);
  }
  std::filesystem::remove(path);
  const auto missing = LoadTrainConfig(TempPath("missing.pbtxt"));
  REQUIRE(absl::IsNotFound(missing.status()));
  CHECK(std::string(missing.status().message()).find(TempPath("missing.pbtxt")) !=
        std::string::npos);
}

TEST_CASE("Every file in deploy/configs parses and validates", "[algo][config]") {
  // CMake compiles tests from their absolute path; the repo root is three directories up.
  const std::filesystem::path configs =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path().parent_path() /
      "deploy" / "configs";
  REQUIRE(std::filesystem::is_directory(configs));
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(configs)) {
    if (!entry.is_regular_file()) continue;
    const std::string path = entry.path().string();
    DYNAMIC_SECTION(entry.path().filename().string()) {
      const auto c = LoadTrainConfig(path);
      INFO(c.status().message());
      REQUIRE(c.ok());
      const absl::Status valid = ValidateTrainConfig(*c);
      INFO(valid.message());
      CHECK(valid.ok());
    }
    names.push_back(entry.path().filename().string());
  }
  for (const char* expected :
       {"circle_ubsrl.pbtxt", "circle_td3.pbtxt", "formation_circle_ubsrl.pbtxt",
        "circle_simplified_ubsrl.pbtxt", "formation_circle_simplified_ubsrl.pbtxt"}) {
    CHECK(std::find(names.begin(), names.end(), expected) != names.end());
  }
}

TEST_CASE("The Simplified-UBSRL configs are their UBSRL configs but for the algorithm",
          "[algo][config]") {
  // The paper's ablation compares the two on equal terms (deploy/bench/compare-tables.sh).
  const std::filesystem::path configs =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path().parent_path() /
      "deploy" / "configs";
  for (const std::string scenario : {"circle", "formation_circle"}) {
    INFO(scenario);
    auto full = LoadTrainConfig((configs / (scenario + "_ubsrl.pbtxt")).string());
    auto simplified = LoadTrainConfig((configs / (scenario + "_simplified_ubsrl.pbtxt")).string());
    REQUIRE(full.ok());
    REQUIRE(simplified.ok());
    CHECK(simplified->algorithm().algo() == "simplified_ubsrl");
    simplified->mutable_algorithm()->set_algo(full->algorithm().algo());
    CHECK(simplified->DebugString() == full->DebugString());
  }
}

}  // namespace
}  // namespace ubsrl::algo
