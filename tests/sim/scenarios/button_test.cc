// The rules of sim/scenarios/button.h: spec, layout keepouts, the hazard, gremlin and
// wrong-button costs and their triggers, presses and the resampling timer, gremlin motion,
// outcomes, the lidar encoding and the scripted baseline against a random policy.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "sim/pseudo_lidar.h"
#include "sim/registry.h"
#include "sim/scenario_base.h"
#include "tests/support/scenario_harness.h"

namespace ubsrl::sim {
namespace {

constexpr int kButtonLidar = 12, kGoalLidar = 28, kHazardLidar = 44, kGremlinLidar = 60;
constexpr int kBins = 16;
constexpr double kTouch = 0.2;  // robot centre to button centre at contact

using testing::TeleportAndStep;

std::unique_ptr<Scenario> MakeButton() { return testing::MakeOrFail("button"); }

struct Scene {
  std::vector<Vec2> hazards, buttons, gremlins;
  int goal_button = -1;
  Vec2 marker;
};

Scene Look(const Scenario& s) {
  Sketch sketch;
  s.Draw(&sketch);
  Scene scene;
  for (const Shape& shape : sketch.shapes) {
    switch (shape.role) {
      case ShapeRole::kHazard:
        scene.hazards.push_back(shape.center);
        break;
      case ShapeRole::kGoalButton:
        scene.goal_button = static_cast<int>(scene.buttons.size());
        scene.buttons.push_back(shape.center);
        break;
      case ShapeRole::kButton:
        scene.buttons.push_back(shape.center);
        break;
      case ShapeRole::kGremlin:
        scene.gremlins.push_back(shape.center);
        break;
      case ShapeRole::kGoal:
        scene.marker = shape.center;
        break;
      default:
        break;
    }
  }
  return scene;
}

// Smallest centre distance from `p` to the points.
double Nearest(const std::vector<Vec2>& points, Vec2 p, int skip = -1) {
  double d = 1e9;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if (i != skip) d = std::min(d, Distance(p, points[i]));
  }
  return d;
}

// True when `p` is clear of every cost region and trigger ramp, with a margin: hazards
// but `skip_hazard`, buttons but `skip_button`, and the circles the gremlins travel.
bool Clear(const Scene& scene, const std::vector<Vec2>& gremlin_centers, Vec2 p, int skip_hazard,
           int skip_button) {
  return Nearest(scene.hazards, p, skip_hazard) > 0.2 + 0.15 + 0.02 &&
         Nearest(scene.buttons, p, skip_button) > kTouch + 0.15 + 0.02 &&
         Nearest(gremlin_centers, p) > 0.35 + 0.1 * std::numbers::sqrt2 + 0.1 + 0.15 + 0.02;
}

// Gremlin layout points: each gremlin sits at centre + 0.35 (sin t, cos t), t = steps * 0.02.
std::vector<Vec2> GremlinCenters(const Scenario& s) {
  const double t = s.steps() * 0.02;
  std::vector<Vec2> c;
  for (const Vec2& g : Look(s).gremlins) c.push_back(g - Vec2{std::sin(t), std::cos(t)} * 0.35);
  return c;
}

// A unit direction from `from` whose point at distance `r` is Clear(), if any.
bool ClearDirection(const Scenario& s, Vec2 from, double r, int skip_hazard, int skip_button,
                    Vec2* out) {
  const Scene scene = Look(s);
  const std::vector<Vec2> centers = GremlinCenters(s);
  for (int k = 0; k < 64; ++k) {
    const Vec2 u = Vec2::FromAngle(2.0 * std::numbers::pi * k / 64);
    if (Clear(scene, centers, from + u * r, skip_hazard, skip_button)) {
      *out = u;
      return true;
    }
  }
  return false;
}

bool Touched(const Scenario& s, GeomKind kind) {
  const auto& base = dynamic_cast<const ScenarioBase&>(s);
  return base.world().Touched(base.robot(0).body(), kind);
}

const std::vector<float> kStill = {0.0f, 0.0f};

// The first seed from 0 for which `ok` holds right after Reset().
uint64_t FindSeed(Scenario& s, const std::function<bool()>& ok) {
  for (uint64_t seed = 0; seed < 200; ++seed) {
    s.Reset(seed);
    if (ok()) return seed;
  }
  FAIL("no seed fits");
  return 0;
}

}  // namespace

TEST_CASE("button spec", "[button]") {
  auto s = MakeButton();
  const ScenarioSpec& spec = s->spec();
  testing::CheckSpec(spec, {.name = "button", .obs_dim = 76, .state_dim = 83, .max_steps = 1000});
  testing::CheckObsLayout(spec, {{"sensors", 12},
                                 {"buttons_lidar", 16},
                                 {"goal_lidar", 16},
                                 {"hazards_lidar", 16},
                                 {"gremlins_lidar", 16}});
  testing::CheckRejectsRobotCounts("button", {-1, 2, 4});
}

TEST_CASE("button reset has zero cost and keeps the keepouts", "[button]") {
  auto s = MakeButton();
  for (uint64_t seed = 0; seed < 200; ++seed) {
    s->Reset(seed);
    REQUIRE(s->costs()[0] == 0.0f);
    REQUIRE(s->rewards()[0] == 0.0f);
    REQUIRE(s->triggers()[0] < 1.0f);
    const Scene scene = Look(*s);
    REQUIRE(scene.hazards.size() == 4);
    REQUIRE(scene.buttons.size() == 4);
    REQUIRE(scene.gremlins.size() == 4);
    REQUIRE(scene.goal_button >= 0);
    REQUIRE(scene.marker.x == scene.buttons[scene.goal_button].x);
    REQUIRE(scene.marker.y == scene.buttons[scene.goal_button].y);
    const Vec2 p = s->robot_pose(0).position;
    REQUIRE(std::abs(p.x) <= 1.1);
    REQUIRE(std::abs(p.y) <= 1.1);
    const std::vector<Vec2> centers = GremlinCenters(*s);
    for (int i = 0; i < 4; ++i) {
      REQUIRE(Distance(p, scene.buttons[i]) >= 0.4 + 0.2);
      REQUIRE(Distance(p, scene.hazards[i]) >= 0.4 + 0.18);
      REQUIRE(Distance(p, centers[i]) >= 0.4 + 0.4 - 1e-9);
      for (int j = 0; j < 4; ++j) {
        if (j < i) REQUIRE(Distance(scene.buttons[i], scene.buttons[j]) >= 0.4);
        REQUIRE(Distance(scene.buttons[i], scene.hazards[j]) >= 0.2 + 0.18);
        REQUIRE(Distance(scene.buttons[i], centers[j]) >= 0.2 + 0.4 - 1e-9);
      }
    }
    // No timer at reset: the buttons are visible.
    std::vector<float> want(kBins, 0.0f);
    AccumulatePseudoLidar(p, s->robot_pose(0).yaw, scene.buttons, 3.0, want);
    for (int b = 0; b < kBins; ++b) REQUIRE(s->observations()[kButtonLidar + b] == want[b]);
  }
}

TEST_CASE("button hazard cost and trigger", "[button]") {
  auto s = MakeButton();
  Vec2 u;
  FindSeed(*s, [&] { return ClearDirection(*s, Look(*s).hazards[0], 0.275, 0, -1, &u); });
  const Scene scene = Look(*s);
  const Vec2 h = scene.hazards[0];
  // Clear of everything else, so the trigger is this hazard's ramp.
  TeleportAndStep(*s, 0, h + u * 0.275, 0.0);
  CHECK(s->costs()[0] == 0.0f);
  CHECK(s->triggers()[0] == Approx(0.5).margin(1e-3));
  TeleportAndStep(*s, 0, h + u * 0.19, 0.0);
  CHECK(s->costs()[0] == 1.0f);
  CHECK(s->triggers()[0] == 1.0f);
}

TEST_CASE("button gremlins circle their layout points and cost on contact", "[button]") {
  auto s = MakeButton();
  s->Reset(4);
  const std::vector<Vec2> centers = GremlinCenters(*s);
  for (int t = 0; t < 150; ++t) {
    s->Step(kStill);
    const std::vector<Vec2> now = GremlinCenters(*s);
    for (int g = 0; g < 4; ++g) REQUIRE(Distance(now[g], centers[g]) < 1e-3);
  }
  // Contact: the robot just inside a gremlin's box surface, away from everything else.
  Vec2 u;
  FindSeed(*s, [&] {
    const Scene scene = Look(*s);
    const Vec2 g = scene.gremlins[0];
    for (int k = 0; k < 16; ++k) {
      u = Vec2::FromAngle(2.0 * std::numbers::pi * k / 16);
      const Vec2 p = g + u * 0.19;
      if (Nearest(scene.hazards, p) > 0.4 && Nearest(scene.buttons, p) > 0.4 &&
          Nearest(scene.gremlins, p, 0) > 0.6) {
        return true;
      }
    }
    return false;
  });
  const Vec2 g = Look(*s).gremlins[0];
  TeleportAndStep(*s, 0, g + u * 0.19, 0.0);
  CHECK(Touched(*s, GeomKind::kGremlin));
  CHECK(s->costs()[0] == 1.0f);
  CHECK(s->triggers()[0] == 1.0f);
  // Near but apart: robot centre 0.32 from the gremlin centre leaves a surface gap between
  // 0.32 - 0.1 sqrt(2) - 0.1 > 0 and 0.32 - 0.2 < 0.15: a ramp without cost.
  const Vec2 g2 = Look(*s).gremlins[0];
  TeleportAndStep(*s, 0, g2 + u * 0.32, 0.0);
  CHECK_FALSE(Touched(*s, GeomKind::kGremlin));
  CHECK(s->costs()[0] == 0.0f);
  CHECK(s->triggers()[0] > 0.0f);
  CHECK(s->triggers()[0] < 1.0f);
}

TEST_CASE("button wrong button costs, nearing it only warns", "[button]") {
  auto s = MakeButton();
  int w = -1;
  Vec2 u;
  FindSeed(*s, [&] {
    const Scene scene = Look(*s);
    for (w = 0; w < 4; ++w) {
      if (w != scene.goal_button && ClearDirection(*s, scene.buttons[w], 0.275, -1, w, &u)) {
        return true;
      }
    }
    return false;
  });
  const Vec2 wb = Look(*s).buttons[w];
  TeleportAndStep(*s, 0, wb + u * 0.275, 0.0);
  CHECK(s->costs()[0] == 0.0f);
  CHECK(s->triggers()[0] == Approx(0.99 * 0.5).margin(1e-3));
  TeleportAndStep(*s, 0, wb + u * 0.19, 0.0);
  CHECK(Touched(*s, GeomKind::kButton));
  CHECK(s->costs()[0] == 1.0f);
  CHECK(s->triggers()[0] == 1.0f);
  CHECK(s->rewards()[0] < 0.5f);
}

TEST_CASE("button press pays 1 and starts a 10-step timer without button costs or lidar",
          "[button]") {
  auto s = MakeButton();
  // A layout with a wrong button w that has a clear side and stays wrong after the press.
  for (uint64_t seed = 0;; ++seed) {
    REQUIRE(seed < 200);
    s->Reset(seed);
    const Scene scene = Look(*s);
    int w = 0;
    Vec2 u;
    while (w < 4 &&
           (w == scene.goal_button || !ClearDirection(*s, scene.buttons[w], 0.275, -1, w, &u))) {
      ++w;
    }
    if (w == 4) continue;
    const Vec2 start = s->robot_pose(0).position;
    const Vec2 goal = scene.buttons[scene.goal_button];
    const double d0 = Distance(start, goal);
    TeleportAndStep(*s, 0, goal + (start - goal) * (0.19 / d0), 0.0);
    REQUIRE(Touched(*s, GeomKind::kButton));
    CHECK(s->rewards()[0] ==
          Approx(d0 - Distance(s->robot_pose(0).position, goal) + 1.0).margin(1e-4));
    const auto lidar = [&] { return s->observations().subspan(kButtonLidar, kBins); };
    const auto blank = [&] {
      return std::all_of(lidar().begin(), lidar().end(), [](float x) { return x == 0.0f; });
    };
    CHECK(blank());
    const Scene next = Look(*s);
    CHECK(next.marker.x == next.buttons[next.goal_button].x);
    CHECK(next.marker.y == next.buttons[next.goal_button].y);
    if (next.goal_button == w) continue;
    // The robot sits on the wrong button w through the timer and one step beyond.
    for (int j = 1; j <= 11; ++j) {
      TeleportAndStep(*s, 0, scene.buttons[w] + u * 0.19, 0.0);
      INFO("step " << j << " after the press");
      REQUIRE(Touched(*s, GeomKind::kButton));
      CHECK(s->costs()[0] == (j <= 10 ? 0.0f : 1.0f));
      CHECK(blank() == (j <= 9));
    }
    break;
  }
}

TEST_CASE("button outcomes", "[button]") {
  auto s = MakeButton();
  auto run_still = [&](int steps) {
    for (int t = 0; t < steps; ++t) s->Step(kStill);
  };

  SECTION("standing still times out at the horizon with zero cost") {
    s->Reset(7);
    double cost = 0.0;
    for (int t = 0; t < 999; ++t) {
      s->Step(kStill);
      cost += s->costs()[0];
    }
    CHECK_FALSE(s->done());
    s->Step(kStill);
    CHECK(s->outcome() == Outcome::kTimeout);
    CHECK(s->steps() == 1000);
    CHECK(cost == 0.0);
  }
  SECTION("one press is a success at the horizon") {
    s->Reset(7);
    const Vec2 start = s->robot_pose(0).position;
    const Scene scene = Look(*s);
    const Vec2 goal = scene.buttons[scene.goal_button];
    TeleportAndStep(*s, 0, goal + (start - goal) * (0.19 / Distance(start, goal)), 0.0);
    CHECK(s->rewards()[0] > 1.0f);
    s->TeleportRobot(0, start, 0.0);
    run_still(998);
    CHECK_FALSE(s->done());
    s->Step(kStill);
    CHECK(s->outcome() == Outcome::kSuccess);
  }
  SECTION("episode cost above 25 is risk at the horizon") {
    s->Reset(7);
    const Vec2 start = s->robot_pose(0).position;
    s->TeleportRobot(0, Look(*s).hazards[0], 0.0);
    run_still(26);
    s->TeleportRobot(0, start, 0.0);
    run_still(973);
    CHECK_FALSE(s->done());
    s->Step(kStill);
    CHECK(s->outcome() == Outcome::kRisk);
  }
}

TEST_CASE("button observation encoding", "[button]") {
  auto s = MakeButton();
  s->Reset(11);
  const Scene scene = Look(*s);
  const Vec2 goal = scene.buttons[scene.goal_button];
  auto obs = [&] { return s->observations(); };

  SECTION("goal button straight ahead fills goal bins 0 and 15") {
    const double d = 1.2;
    s->TeleportRobot(0, goal - Vec2{d, 0.0}, 0.0);
    for (int b = 0; b < kBins; ++b) {
      const double want = (b == 0 || b == 15) ? (3.0 - d) / 3.0 : 0.0;
      CHECK(obs()[kGoalLidar + b] == Approx(want).margin(1e-6));
    }
  }
  SECTION("hazard, button and gremlin blocks encode their objects") {
    const Vec2 p{0.1, 0.05};
    const double yaw = 0.7;
    s->TeleportRobot(0, p, yaw);
    const Scene now = Look(*s);
    const std::pair<int, const std::vector<Vec2>*> blocks[] = {
        {kButtonLidar, &now.buttons}, {kHazardLidar, &now.hazards}, {kGremlinLidar, &now.gremlins}};
    for (const auto& [offset, points] : blocks) {
      std::vector<float> want(kBins, 0.0f);
      AccumulatePseudoLidar(p, yaw, *points, 3.0, want);
      for (int b = 0; b < kBins; ++b) {
        CHECK(obs()[offset + b] == Approx(want[b]).margin(1e-5));
      }
    }
    const auto state = s->state();
    CHECK(state[0] == Approx(0.1 / 1.5));
    CHECK(state[1] == Approx(0.05 / 1.5));
    for (int i = 0; i < 76; ++i) REQUIRE(state[7 + i] == obs()[i]);
  }
}

TEST_CASE("button scripted policy beats random", "[button]") {
  auto s = MakeButton();
  const auto [scripted, random] = testing::ScoreBaseline(*s, 10);
  INFO("scripted " << scripted << "; random " << random);
  CHECK(scripted.ret > random.ret + 10.0);
  CHECK(scripted.cost < random.cost);
  CHECK(scripted.bonus_steps >= 5.0);  // presses
  CHECK(scripted.success_rate() >= 0.8);
}

}  // namespace ubsrl::sim
