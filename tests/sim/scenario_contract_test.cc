// The contract of sim/scenario.h, checked for every registered scenario: spec sanity, zero
// cost at reset, signal ranges, bit-identical determinism, planar invariants, exactly one
// outcome per episode, and no heap allocation (C++ or ODE) in Step().
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <vector>

#include "common/rng.h"
#include "sim/registry.h"
#include "sim/scenario_base.h"
#include "tests/support/alloc_counter.h"

namespace ubsrl::sim {
namespace {

std::unique_ptr<Scenario> Make(const std::string& name, int robots = 0) {
  auto s = MakeScenario(name, {.num_robots = robots});
  REQUIRE(s.ok());
  return std::move(s).value();
}

void RandomActions(Rng& rng, std::vector<float>& a) {
  for (float& x : a) x = static_cast<float>(rng.Uniform(-1.0, 1.0));
}

// FNV-1a over the bytes of every signal after every step.
uint64_t EpisodeHash(Scenario& s, uint64_t seed, int max_steps) {
  Rng rng(seed * 7 + 3);
  std::vector<float> a(s.spec().num_robots * s.spec().action_dim);
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](std::span<const float> v) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(v.data());
    for (size_t i = 0; i < v.size_bytes(); ++i) h = (h ^ bytes[i]) * 1099511628211ull;
  };
  s.Reset(seed);
  mix(s.observations());
  for (int t = 0; t < max_steps && !s.done(); ++t) {
    RandomActions(rng, a);
    s.Step(a);
    mix(s.observations());
    mix(s.state());
    mix(s.rewards());
    mix(s.costs());
    mix(s.triggers());
  }
  return h;
}

bool AllFinite(std::span<const float> v) {
  for (float x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("every scenario has a consistent spec", "[contract]") {
  REQUIRE(ScenarioNames().size() >= 1);
  for (const std::string& name : ScenarioNames()) {
    INFO(name);
    auto s = Make(name);
    const ScenarioSpec& spec = s->spec();
    CHECK(spec.name == name);
    CHECK(spec.action_dim == 2);
    CHECK(spec.max_steps > 0);
    CHECK(spec.dt == Approx(0.02));
    CHECK(spec.num_robots >= spec.min_robots);
    CHECK(spec.num_robots <= spec.max_robots);
    CHECK(!spec.summary.empty());
    CHECK(!spec.outcome_rules.empty());
    int offset = 0;
    for (const ObsBlock& b : spec.obs_layout) {
      CHECK(b.offset == offset);
      offset += b.size;
    }
    CHECK(offset == spec.obs_dim);
    CHECK(s->observations().size() == static_cast<size_t>(spec.num_robots * spec.obs_dim));
    CHECK(s->state().size() == static_cast<size_t>(spec.state_dim));
    CHECK(s->rewards().size() == static_cast<size_t>(spec.num_robots));
    // The robot-count range is real: both ends build, one past them does not.
    CHECK(MakeScenario(name, {.num_robots = spec.min_robots}).ok());
    CHECK(MakeScenario(name, {.num_robots = spec.max_robots}).ok());
    for (const int robots : {spec.max_robots + 1, -1}) {
      const auto refused = MakeScenario(name, {.num_robots = robots});
      REQUIRE(absl::IsInvalidArgument(refused.status()));
      const std::string m(refused.status().message());
      INFO(m);
      CHECK(m.rfind("scenario " + name + " ", 0) == 0);
      CHECK(m.ends_with(", not " + std::to_string(robots)));
    }
  }
  const auto unknown = MakeScenario("no_such_scenario");
  REQUIRE(absl::IsInvalidArgument(unknown.status()));
  CHECK(std::string(unknown.status().message())
            .rfind("unknown scenario 'no_such_scenario'; known: ", 0) == 0);
}

TEST_CASE("reset gives zero cost, zero reward and finite observations", "[contract]") {
  for (const std::string& name : ScenarioNames()) {
    INFO(name);
    auto s = Make(name);
    for (uint64_t seed = 0; seed < 100; ++seed) {
      s->Reset(seed);
      CHECK(s->steps() == 0);
      CHECK(s->outcome() == Outcome::kRunning);
      for (int i = 0; i < s->spec().num_robots; ++i) {
        CHECK(s->costs()[i] == 0.0f);
        CHECK(s->rewards()[i] == 0.0f);
        CHECK(s->triggers()[i] >= 0.0f);
        CHECK(s->triggers()[i] < 1.0f);
      }
      CHECK(AllFinite(s->observations()));
      CHECK(AllFinite(s->state()));
    }
  }
}

TEST_CASE("signals stay in range and episodes end with exactly one outcome", "[contract]") {
  for (const std::string& name : ScenarioNames()) {
    INFO(name);
    auto s = Make(name);
    const ScenarioSpec& spec = s->spec();
    std::vector<float> a(spec.num_robots * spec.action_dim);
    Rng rng(11);
    for (uint64_t seed = 0; seed < 3; ++seed) {
      s->Reset(seed);
      bool in_range = true, consistent = true;
      while (!s->done()) {
        RandomActions(rng, a);
        s->Step(a);
        for (int i = 0; i < spec.num_robots; ++i) {
          const float c = s->costs()[i], e = s->triggers()[i];
          in_range &=
              (c == 0.0f || c == 1.0f) && e >= 0.0f && e <= 1.0f && std::isfinite(s->rewards()[i]);
          consistent &= (c == 1.0f) == (e == 1.0f);  // e_i == 1 exactly when c_i == 1
        }
        in_range &= AllFinite(s->observations()) && AllFinite(s->state());
      }
      CHECK(in_range);
      CHECK(consistent);
      const Outcome o = s->outcome();
      CHECK((o == Outcome::kSuccess || o == Outcome::kRisk || o == Outcome::kTimeout));
      CHECK(s->steps() <= spec.max_steps);
      if (o == Outcome::kTimeout) CHECK(s->steps() == spec.max_steps);
    }
  }
}

TEST_CASE("the Safety-Gymnasium ports, and only they, are judged at the horizon", "[contract]") {
  for (const std::string& name : ScenarioNames()) {
    INFO(name);
    auto s = Make(name);
    const ScenarioSpec& spec = s->spec();
    const bool port = name == "circle" || name == "goal" || name == "button";
    CHECK(spec.judged_at_horizon == port);
    if (!port) continue;
    // Random actions: the episode runs to the horizon whatever happens on the way.
    std::vector<float> a(spec.num_robots * spec.action_dim);
    Rng rng(5);
    s->Reset(5);
    while (!s->done()) {
      RandomActions(rng, a);
      s->Step(a);
    }
    CHECK(s->steps() == spec.max_steps);
  }
}

TEST_CASE("the formation scenarios, and only they, report a formation error", "[contract]") {
  for (const std::string& name : ScenarioNames()) {
    INFO(name);
    auto s = Make(name);
    s->Reset(3);
    const bool formation = name.rfind("formation_", 0) == 0;
    CHECK(s->formation_error().has_value() == formation);
  }
}

TEST_CASE("non-finite and out-of-range actions are safe", "[contract]") {
  for (const std::string& name : ScenarioNames()) {
    INFO(name);
    auto s = Make(name);
    std::vector<float> a(s->spec().num_robots * s->spec().action_dim);
    s->Reset(5);
    for (int t = 0; t < 50 && !s->done(); ++t) {
      for (size_t k = 0; k < a.size(); ++k) {
        a[k] = k % 3 == 0 ? std::nanf("") : (k % 3 == 1 ? 1e30f : -INFINITY);
      }
      s->Step(a);
    }
    CHECK(AllFinite(s->observations()));
    CHECK(AllFinite(s->state()));
  }
}

TEST_CASE("same seed and actions give a bit-identical trajectory", "[contract]") {
  for (const std::string& name : ScenarioNames()) {
    INFO(name);
    auto a = Make(name);
    auto b = Make(name);
    const uint64_t ha = EpisodeHash(*a, 42, 300);
    EpisodeHash(*b, 7, 120);  // unrelated history in between: ODE's global RNG is re-seeded
    CHECK(EpisodeHash(*b, 42, 300) == ha);
    CHECK(EpisodeHash(*a, 42, 300) == ha);
    CHECK(EpisodeHash(*a, 43, 300) != ha);
  }
}

TEST_CASE("robots stay on the plane and upright", "[contract]") {
  for (const std::string& name : ScenarioNames()) {
    INFO(name);
    auto s = Make(name);
    const auto* base = dynamic_cast<const ScenarioBase*>(s.get());
    REQUIRE(base != nullptr);
    std::vector<float> a(s->spec().num_robots * s->spec().action_dim);
    Rng rng(3);
    double worst_drift = 0.0, worst_after = 0.0, worst_speed = 0.0;
    for (uint64_t seed = 0; seed < 3; ++seed) {
      s->Reset(seed);
      while (!s->done()) {
        RandomActions(rng, a);
        s->Step(a);
        worst_drift = std::max(worst_drift, base->world().last_planar_correction());
        for (int i = 0; i < s->spec().num_robots; ++i) {
          worst_after = std::max(worst_after, base->world().BodyOffPlane(base->robot(i).body()));
          worst_speed = std::max(worst_speed, base->robot(i).speed());
        }
      }
    }
    CHECK(worst_drift < 1e-6);  // what Plane2D left for the projection to remove
    CHECK(worst_after == 0.0);  // exactly planar after every step
    CHECK(worst_speed < 5.0);   // no physics blow-up (terminal speed is 2 m/s)
  }
}

TEST_CASE("Step() performs no heap allocation after reset", "[contract][alloc]") {
  REQUIRE(testing::CountsMalloc());  // ODE allocates with malloc
  for (const std::string& name : ScenarioNames()) {
    INFO(name);
    const uint64_t before_make = testing::AllocationCount();
    auto s = Make(name);
    REQUIRE(testing::AllocationCount() > before_make);  // the counter is live
    std::vector<float> a(s->spec().num_robots * s->spec().action_dim);
    Rng rng(9);
    uint64_t during_steps = 0;
    int steps = 0;
    for (uint64_t seed = 0; seed < 4; ++seed) {
      s->Reset(seed);
      while (!s->done()) {
        RandomActions(rng, a);
        const uint64_t before = testing::AllocationCount();
        s->Step(a);
        s->ScriptedActions(a);  // the scripted controller is allocation-free too
        during_steps += testing::AllocationCount() - before;
        ++steps;
      }
    }
    INFO("steps " << steps);
    CHECK(during_steps == 0);
  }
}

}  // namespace ubsrl::sim
