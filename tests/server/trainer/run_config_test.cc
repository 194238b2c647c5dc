#include "server/trainer/run_config.h"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/algo/config_validation.h"

namespace ubsrl::trainer {
namespace {

TEST_CASE("ResolveConfig writes every default out and resolves robots", "[trainer][config]") {
  proto::TrainConfig c;
  c.set_steps(1234);
  c.mutable_algorithm()->mutable_actor()->add_hidden(64);
  const proto::TrainConfig r = ResolveConfig(c, 3);
  CHECK(r.robots() == 3);
  CHECK(r.has_scenario());
  CHECK(r.scenario() == "circle");
  CHECK(r.steps() == 1234);
  CHECK(r.has_seed());
  REQUIRE(r.has_algorithm());
  CHECK(r.algorithm().has_batch_size());
  CHECK(r.algorithm().batch_size() == 512);
  CHECK(r.algorithm().has_sac_target_entropy());
  CHECK(std::isnan(r.algorithm().sac_target_entropy()));
  CHECK(r.algorithm().safe_replay().has_capacity());
  CHECK(r.algorithm().unsafe_replay().has_beta0());
  REQUIRE(r.algorithm().actor().hidden_size() == 1);  // repeated fields are kept as given
  CHECK(r.algorithm().critic().hidden_size() == 0);

  proto::TrainConfig explicit_robots;
  explicit_robots.set_robots(5);
  CHECK(ResolveConfig(explicit_robots, 3).robots() == 5);
}

TEST_CASE("A resumed run may change only its length and bookkeeping", "[trainer][config]") {
  const proto::TrainConfig base = ResolveConfig(proto::TrainConfig(), 1);
  proto::TrainConfig longer = base;
  longer.set_steps(base.steps() * 2);
  longer.set_eval_every(7);
  longer.set_eval_episodes(1);
  longer.set_checkpoint_every(9);
  CHECK(CheckResumable(base, longer).ok());

  proto::TrainConfig other = base;
  other.mutable_algorithm()->set_algo("td3");
  other.set_seed(99);
  const absl::Status s = CheckResumable(base, other);
  REQUIRE(absl::IsFailedPrecondition(s));
  const std::string m(s.message());
  INFO(m);
  CHECK(m.find("algorithm.algo") != std::string::npos);
  CHECK(m.find("seed") != std::string::npos);
  CHECK(m.find('\n') == std::string::npos);
  CHECK(m.find("ignored") == std::string::npos);
}

TEST_CASE("The Lagrangian baselines take OmniSafe's multiplier values where unset",
          "[trainer][config]") {
  for (const char* algo : {"td3_lag", "sac_lag"}) {
    INFO(algo);
    proto::TrainConfig c;
    c.mutable_algorithm()->set_algo(algo);
    const proto::TrainConfig r = ResolveConfig(c, 1);
    CHECK(r.algorithm().lagrange_lr() == 0.002);
    CHECK(r.algorithm().lagrange_init() == 0.001);
    CHECK(r.algorithm().lagrange_window() == 10);
    c.mutable_algorithm()->set_lagrange_lr(0.01);
    CHECK(ResolveConfig(c, 1).algorithm().lagrange_lr() == 0.01);  // a given value is kept

    // A run recorded under the per-episode schedule of before (its config says lagrange_lr
    // 0.05, lagrange_init 0, and has no lagrange_window) is another config: not resumed.
    proto::TrainConfig before = r;
    before.mutable_algorithm()->set_lagrange_lr(0.05);
    before.mutable_algorithm()->set_lagrange_init(0.0);
    before.mutable_algorithm()->clear_lagrange_window();
    const absl::Status s = CheckResumable(ResolveConfig(before, 1), r);
    REQUIRE(absl::IsFailedPrecondition(s));
    CHECK_THAT(std::string(s.message()), Catch::Contains("algorithm.lagrange_lr"));
  }
  // The other algorithms record the shared defaults unchanged (so their runs from before
  // lagrange_window existed still resume).
  proto::TrainConfig ubsrl;
  ubsrl.mutable_algorithm()->set_algo("ubsrl");
  const proto::TrainConfig r = ResolveConfig(ubsrl, 1);
  CHECK(r.algorithm().lagrange_lr() == 0.05);
  CHECK(r.algorithm().lagrange_init() == 0.0);
  proto::TrainConfig old_ubsrl = r;
  old_ubsrl.mutable_algorithm()->clear_lagrange_window();
  CHECK(CheckResumable(ResolveConfig(old_ubsrl, 1), r).ok());
}

TEST_CASE("ConfigText reads back through LoadTrainConfig", "[trainer][config]") {
  proto::TrainConfig c;
  c.set_scenario("formation_circle");
  c.mutable_algorithm()->mutable_critic()->add_hidden(48);
  const proto::TrainConfig resolved = ResolveConfig(c, 3);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("ubsrl_run_config_" + std::to_string(::getpid()) + ".pbtxt"))
                               .string();
  std::ofstream(path) << ConfigText(resolved);
  const auto loaded = algo::LoadTrainConfig(path);
  std::filesystem::remove(path);
  REQUIRE(loaded.ok());
  CHECK(CheckResumable(resolved, *loaded).ok());
  CHECK(loaded->algorithm().critic().hidden(0) == 48);
}

}  // namespace
}  // namespace ubsrl::trainer
