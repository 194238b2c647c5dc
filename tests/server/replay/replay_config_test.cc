#include "server/replay/replay_config.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <string>

namespace ubsrl::replay {
namespace {

TEST_CASE("ReplayConfig defaults are valid (UBSRL Table 1, Schaul et al.)", "[replay_config]") {
  const ReplayConfig config;
  CHECK(config.Validate().ok());
  CHECK(config.capacity == 1'000'000);
  CHECK(config.batch_size == 512);
}

TEST_CASE("ReplayConfig::Validate names the bad field", "[replay_config]") {
  struct Case {
    std::string field;
    std::function<void(ReplayConfig&)> spoil;
  };
  const Case cases[] = {
      {"capacity", [](ReplayConfig& c) { c.capacity = 0; }},
      {"batch_size", [](ReplayConfig& c) { c.batch_size = 0; }},
      {"batch_size",
       [](ReplayConfig& c) {
         c.capacity = 100;
         c.batch_size = 101;
       }},
      {"alpha", [](ReplayConfig& c) { c.alpha = -0.1; }},
      {"alpha", [](ReplayConfig& c) { c.alpha = NAN; }},
      {"alpha", [](ReplayConfig& c) { c.alpha = INFINITY; }},
      {"beta0", [](ReplayConfig& c) { c.beta0 = -0.01; }},
      {"beta0", [](ReplayConfig& c) { c.beta0 = 1.01; }},
      {"beta0", [](ReplayConfig& c) { c.beta0 = NAN; }},
      {"eps", [](ReplayConfig& c) { c.eps = 0.0; }},
      {"eps", [](ReplayConfig& c) { c.eps = -1e-6; }},
      {"eps", [](ReplayConfig& c) { c.eps = INFINITY; }},
  };
  for (const Case& c : cases) {
    ReplayConfig config;
    c.spoil(config);
    const absl::Status status = config.Validate();
    INFO(status.message());
    CHECK(status.code() == absl::StatusCode::kInvalidArgument);
    CHECK(std::string(status.message()).find("ReplayConfig." + c.field + " ") != std::string::npos);
  }
}

TEST_CASE("ReplayConfig accepts the edges of each range", "[replay_config]") {
  ReplayConfig config;
  config.capacity = 1;
  config.batch_size = 1;
  config.alpha = 0.0;
  config.beta0 = 1.0;
  config.beta_anneal_steps = 0;
  CHECK(config.Validate().ok());
  config.beta0 = 0.0;
  CHECK(config.Validate().ok());
}

}  // namespace
}  // namespace ubsrl::replay
