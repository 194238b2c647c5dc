// `ubsrl eval --robots N` (a policy played at another robot count than it trained with, the
// paper's scalability test) and the formation errors `ubsrl sim` and `ubsrl eval` report for
// the formation scenarios (the paper's Fig. 12), through the built binary.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_harness.h"
#include "tests/support/tiny_run.h"

namespace ubsrl::tool {
namespace {

using testing::Cli;
using testing::CliRun;
using testing::Count;
using testing::Has;
using testing::RequireUsageError;

// The number after `"key": ` in protobuf's JSON.
double JsonNumber(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": ");
  REQUIRE(at != std::string::npos);
  return std::stod(json.substr(at + key.size() + 4));
}

}  // namespace

TEST_CASE("eval --robots plays a formation policy at another robot count", "[cli]") {
  Cli cli;
  testing::TrainTinyRun(cli, "", "formation_circle");  // 3 robots
  const std::string run = " --run " + cli.path("run");

  const CliRun five = cli("eval" + run + " --robots 5 --episodes 2 --json");
  INFO(five.both());
  REQUIRE(five.code == 0);
  CHECK(Has(five.out, "\"robots\": 5"));
  CHECK(Has(five.out, "\"trainedRobots\": 3"));
  CHECK(Count(five.out, "\"distanceError\": ") == 3);  // two episodes and the summary
  CHECK(JsonNumber(five.out, "distanceError") >= 0.0);

  // The training's count, named or not, is the same evaluation.
  auto without_speed = [](const std::string& s) {
    return testing::WithoutLinesContaining(s, "envStepsPerSecond");
  };
  const CliRun three = cli("eval" + run + " --robots 3 --episodes 2 --json");
  const CliRun plain = cli("eval" + run + " --episodes 2 --json");
  REQUIRE(three.code == 0);
  CHECK(Has(three.out, "\"trainedRobots\": 3"));
  CHECK(without_speed(three.out) == without_speed(plain.out));

  const CliRun text = cli("eval" + run + " --robots 5 --episodes 1");
  INFO(text.out);
  REQUIRE(text.code == 0);
  CHECK(Has(text.out, "5 robots (trained with 3: robot i acts as trained robot i mod 3)"));
  CHECK(Has(text.out, "formation (paper Fig. 12): distance error "));

  // A trace at 5 robots: 5 rows per step, no critic values (the critics take 3 robots' state).
  const CliRun traced =
      cli("eval" + run + " --robots 5 --episodes 1 --trace " + cli.path("trace.csv"));
  REQUIRE(traced.code == 0);
  std::ifstream trace(cli.path("trace.csv"));
  std::string line;
  REQUIRE(std::getline(trace, line));
  int rows = 0;
  while (std::getline(trace, line)) {
    const std::vector<std::string> f = testing::CsvFields(line);
    REQUIRE(f.size() == 16);
    CHECK(std::stoi(f[2]) == rows % 5);
    CHECK(std::isnan(std::stod(f[12])));
    ++rows;
  }
  CHECK(rows > 0);
  CHECK(rows % 5 == 0);
}

TEST_CASE("eval --robots refuses counts the scenario or the critics do not take", "[cli]") {
  Cli cli;
  testing::TrainTinyRun(cli, "", "formation_circle");  // 3 robots
  const std::string run = " --run " + cli.path("run");
  RequireUsageError(cli("eval" + run + " --robots 1"), {"--robots", "formation_circle", "1"});
  RequireUsageError(cli("eval" + run + " --robots 9"), {"--robots", "formation_circle", "9"});
  RequireUsageError(cli("eval" + run + " --robots 0"), {"--robots", "0"});
  RequireUsageError(cli("eval" + run + " --robots 5 --critic"),
                    {"--critic needs the 3 robots the run trained with"});
  Cli single;
  testing::TrainTinyRun(single);  // circle: one robot only
  RequireUsageError(single("eval --run " + single.path("run") + " --robots 2"),
                    {"--robots", "circle"});
}

TEST_CASE("sim reports the formation errors, smaller for the scripted policy than random",
          "[cli]") {
  Cli cli;
  for (const char* scenario : {"formation_circle", "formation_nav"}) {
    INFO(scenario);
    const std::string base = std::string("sim --scenario ") + scenario + " --episodes 3 --json";
    const CliRun scripted = cli(base + " --policy scripted");
    const CliRun random = cli(base + " --policy random");
    REQUIRE(scripted.code == 0);
    REQUIRE(random.code == 0);
    CHECK(Count(scripted.out, "\"distanceError\": ") == 4);
    // The summary comes last in the JSON: its formation block is the last one.
    auto summary_error = [](const std::string& json) {
      const size_t at = json.rfind("\"distanceError\": ");
      return std::stod(json.substr(at + 17));
    };
    CHECK(summary_error(scripted.out) < summary_error(random.out));
  }
  const CliRun goal = cli("sim --scenario goal --episodes 1 --json");
  REQUIRE(goal.code == 0);
  CHECK_FALSE(Has(goal.out, "\"formation\""));
  const CliRun text = cli("sim --scenario formation_nav --episodes 1 --policy scripted");
  CHECK(Has(text.out, "formation (paper Fig. 12): distance error "));
}

}  // namespace ubsrl::tool
