// heldout.json (server/tool/heldout_eval.h): what HeldoutJson writes, ParseHeldoutJson reads
// back, with JSON null for the figures that are not finite and for a missing recovery tier;
// anything else is refused.
#include "server/tool/heldout_eval.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "absl/status/status.h"

namespace ubsrl::tool {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

HeldoutResult Example(bool recovery_tier) {
  HeldoutResult r;
  r.checkpoint_env_steps = 300000;
  r.summary.set_scenario("circle");
  r.summary.set_policy("ubsrl");
  r.summary.set_robots(1);
  r.summary.set_seed(1001);
  r.summary.set_episodes(50);
  r.summary.set_mean_return(41.3);
  r.summary.set_success_rate(0.96);
  r.summary.set_timeout_rate(0.04);
  r.mean_success_steps = 487.25;
  r.has_recovery_tier = recovery_tier;
  if (recovery_tier) {
    r.recovery.spells = 132;
    r.recovery.recovered = 131;
    r.recovery.mean = 3.9770992366412212;
    r.recovery.p95 = 8;
    r.recovery.max = 87;
    r.recovery.never_recovered_share = 1.0 / 132;
  }
  return r;
}

}  // namespace

TEST_CASE("heldout.json reads back what was written", "[compare]") {
  for (const bool tier : {true, false}) {
    INFO("recovery tier: " << tier);
    const HeldoutResult written = Example(tier);
    const std::string json = HeldoutJson(written);
    CHECK(json.find(tier ? "\"recovery\": {\"spells\": 132" : "\"recovery\": null") !=
          std::string::npos);
    const absl::StatusOr<HeldoutResult> read = ParseHeldoutJson(json);
    REQUIRE(read.ok());
    CHECK(read->checkpoint_env_steps == 300000);
    CHECK(read->mean_success_steps == 487.25);
    CHECK(read->summary.SerializeAsString() == written.summary.SerializeAsString());
    CHECK(read->has_recovery_tier == tier);
    if (tier) {
      CHECK(read->recovery.spells == 132);
      CHECK(read->recovery.recovered == 131);
      CHECK(read->recovery.mean == 3.9770992366412212);  // %.17g: the double itself
      CHECK(read->recovery.p95 == 8);
      CHECK(read->recovery.max == 87);
      CHECK(read->recovery.never_recovered_share == 1.0 / 132);
    }
  }
}

TEST_CASE("heldout.json: figures that are not finite are null and read back as NaN", "[compare]") {
  HeldoutResult r = Example(true);
  r.mean_success_steps = kNan;  // no episode succeeded
  r.recovery.recovered = 0;     // none of the spells recovered
  r.recovery.never_recovered_share = 1.0;
  r.recovery.mean = r.recovery.p95 = r.recovery.max = kNan;
  const std::string json = HeldoutJson(r);
  CHECK(json.find("\"meanSuccessSteps\": null") != std::string::npos);
  CHECK(json.find("\"mean\": null, \"p95\": null, \"max\": null") != std::string::npos);
  const absl::StatusOr<HeldoutResult> read = ParseHeldoutJson(json);
  REQUIRE(read.ok());
  CHECK(std::isnan(read->mean_success_steps));
  CHECK(std::isnan(read->recovery.mean));
  CHECK(std::isnan(read->recovery.p95));
  CHECK(std::isnan(read->recovery.max));
  CHECK(read->recovery.never_recovered_share == 1.0);
  CHECK(read->recovery.spells == 132);
}

TEST_CASE("heldout.json: anything else is refused", "[compare]") {
  const std::string good = HeldoutJson(Example(true));
  const auto refused = [](const std::string& text) {
    const absl::StatusOr<HeldoutResult> r = ParseHeldoutJson(text);
    return !r.ok() && absl::IsInvalidArgument(r.status());
  };
  CHECK(refused(""));
  CHECK(refused("[1, 2]"));
  CHECK(refused(good.substr(0, good.size() / 2)));  // cut
  CHECK(refused("{\"episodes\": 50}"));             // no checkpoint step, no summary
  CHECK(refused("{\"checkpointEnvSteps\": 10}"));   // no summary
  CHECK(refused("{\"checkpointEnvSteps\": 10, \"summary\": {\"robots\": \"three\"}}"));
  CHECK(refused("{\"checkpointEnvSteps\": 10, \"summary\": {}, \"speed\": 3}"));  // unknown key
  CHECK(refused("{\"checkpointEnvSteps\": \"ten\", \"summary\": {}}"));
  CHECK_FALSE(refused("{\"checkpointEnvSteps\": 10, \"summary\": {}}"));  // the minimum
}

}  // namespace ubsrl::tool
