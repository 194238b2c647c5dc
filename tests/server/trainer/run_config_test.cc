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
