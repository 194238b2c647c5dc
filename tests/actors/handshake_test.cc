#include "actors/handshake.h"

#include <catch2/catch.hpp>

#include "common/algo/transition.h"

namespace ubsrl::actor {
namespace {

constexpr const char* kBuild = "ubsrl 0.1.0 (Release build, native code, sanitizer none)";

LocalDims Dims() {
  return {.robots = 3, .obs_dim = 40, .state_dim = 20, .action_dim = 2, .transition_width = 301};
}

v1::Experiment Matching() {
  v1::Experiment e;
  e.set_experiment_id("exp-1");
  e.set_build_version(kBuild);
  e.mutable_config()->set_scenario("formation_circle");
  e.mutable_config()->set_robots(3);
  e.set_robots(3);
  e.set_obs_dim(40);
  e.set_state_dim(20);
  e.set_action_dim(2);
  e.set_transition_width(301);
  return e;
}

TEST_CASE("CheckExperiment accepts the same build and shapes", "[actors][handshake]") {
  CHECK(CheckExperiment(Matching(), kBuild, Dims()).ok());
}

TEST_CASE("CheckExperiment refuses another build", "[actors][handshake]") {
  v1::Experiment e = Matching();
  e.set_build_version("ubsrl 0.2.0 (Release build, native code, sanitizer none)");
  const absl::Status s = CheckExperiment(e, kBuild, Dims());
  CHECK(absl::IsFailedPrecondition(s));
  CHECK_THAT(std::string(s.message()), Catch::Contains("ubsrl 0.2.0") && Catch::Contains(kBuild));
}

TEST_CASE("CheckExperiment names every shape that differs, on one line", "[actors][handshake]") {
  struct Case {
    const char* field;
    void (*set)(v1::Experiment&);
  };
  const Case cases[] = {
      {"robots 4 vs 3", [](v1::Experiment& e) { e.set_robots(4); }},
      {"obs_dim 41 vs 40", [](v1::Experiment& e) { e.set_obs_dim(41); }},
      {"state_dim 19 vs 20", [](v1::Experiment& e) { e.set_state_dim(19); }},
      {"action_dim 3 vs 2", [](v1::Experiment& e) { e.set_action_dim(3); }},
      {"transition_width 300 vs 301", [](v1::Experiment& e) { e.set_transition_width(300); }},
  };
  for (const Case& c : cases) {
    v1::Experiment e = Matching();
    c.set(e);
    const absl::Status s = CheckExperiment(e, kBuild, Dims());
    INFO(c.field);
    CHECK(absl::IsFailedPrecondition(s));
    CHECK_THAT(std::string(s.message()), Catch::Contains(c.field));
    CHECK_THAT(std::string(s.message()), Catch::Contains("formation_circle"));
  }
  v1::Experiment both = Matching();
  both.set_obs_dim(41);
  both.set_action_dim(3);
  const std::string m(CheckExperiment(both, kBuild, Dims()).message());
  CHECK_THAT(m, Catch::Contains("obs_dim 41 vs 40, action_dim 3 vs 2"));
  CHECK(m.find('\n') == std::string::npos);
}

TEST_CASE("LocalDimsOf gives the transition layout's width", "[actors][handshake]") {
  sim::ScenarioSpec spec;
  spec.num_robots = 3;
  spec.obs_dim = 40;
  spec.state_dim = 20;
  spec.action_dim = 2;
  const LocalDims d = LocalDimsOf(spec);
  CHECK(d.robots == 3);
  CHECK(d.obs_dim == 40);
  CHECK(d.state_dim == 20);
  CHECK(d.action_dim == 2);
  CHECK(d.transition_width ==
        algo::TransitionLayout({.robots = 3, .obs = 40, .state = 20, .action = 2}).width);
  CHECK(d.transition_width == 2 * 20 + 2 * 3 * 40 + 3 * 2 + 4 * 3 + 1 + 3);
}

TEST_CASE("CheckSnapshot refuses a policy for other shapes", "[actors][handshake]") {
  proto::PolicySnapshot s;
  s.set_version(4);
  s.set_robots(3);
  s.set_obs_dim(40);
  s.set_action_dim(2);
  CHECK(CheckSnapshot(s, Dims()).ok());
  s.set_obs_dim(39);
  const absl::Status bad = CheckSnapshot(s, Dims());
  CHECK(absl::IsFailedPrecondition(bad));
  CHECK_THAT(std::string(bad.message()), Catch::Contains("obs_dim 39 vs 40"));
}

TEST_CASE("CheckSameExperiment refuses a learner that changed experiments", "[actors][handshake]") {
  v1::Experiment now = Matching();
  CHECK(CheckSameExperiment(Matching(), now).ok());
  now.set_experiment_id("exp-2");
  const absl::Status s = CheckSameExperiment(Matching(), now);
  CHECK(absl::IsFailedPrecondition(s));
  CHECK_THAT(std::string(s.message()), Catch::Contains("exp-2") && Catch::Contains("exp-1"));
}

}  // namespace
}  // namespace ubsrl::actor
