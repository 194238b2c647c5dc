// The tiny training run the CLI tests share: UBSRL on circle, 1,500 env steps, 16-unit
// networks, one evaluation of one episode at the end. A few seconds on one core.
#ifndef UBSRL_TESTS_SUPPORT_TINY_RUN_H_
#define UBSRL_TESTS_SUPPORT_TINY_RUN_H_

#include <catch2/catch.hpp>
#include <string>

#include "tests/support/cli_harness.h"

namespace ubsrl::testing {

// Trains the tiny run into cli.path("run") (its config at cli.path("tiny.pbtxt")) and
// REQUIREs that it succeeds. `algorithm_fields` go into its `algorithm { }` block, e.g.
// "cost_limit: 1e9" so that its evaluation is safe and writes best.pb; `scenario` replaces
// circle (e.g. formation_circle, 3 robots).
inline void TrainTinyRun(const Cli& cli, const std::string& algorithm_fields = "",
                         const std::string& scenario = "circle") {
  const std::string config = cli.Write("tiny.pbtxt", "scenario: \"" + scenario + "\"\n" + R"(
    steps: 1500
    start_steps: 500
    update_after: 500
    eval_every: 1500
    eval_episodes: 1
    algorithm {
      algo: "ubsrl"
      batch_size: 32
      actor { hidden: [ 16 ] }
      critic { hidden: [ 16 ] }
      lyapunov { hidden: [ 16 ] }
      safe_replay { capacity: 2000 }
      unsafe_replay { capacity: 2000 }
      )" + algorithm_fields + "\n    }\n");
  const CliRun train = cli("train --local --config " + config + " --out " + cli.path("run"));
  INFO(train.both());
  REQUIRE(train.code == 0);
}

}  // namespace ubsrl::testing

#endif  // UBSRL_TESTS_SUPPORT_TINY_RUN_H_
