// The pursuit scenario's own rules (sim/scenarios/pursuit.h); the cross-scenario contract
// (determinism, planar invariants, finiteness, no allocation) is tested elsewhere.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <numbers>
#include <span>
#include <vector>

#include "sim/registry.h"
#include "tests/support/scenario_harness.h"

namespace ubsrl::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kHalf = 3.0;
constexpr double kR = 0.1;  // Point robot radius
constexpr int kLidar = 12;
constexpr int kEvaderPos = 28;
constexpr int kEvaderVel = 30;
constexpr int kSlot = 32;
constexpr int kGap = 34;

using testing::ShapesOf;
using testing::StepStill;
using testing::StepWith;

std::unique_ptr<Scenario> Make(int robots = 0) { return testing::MakeOrFail("pursuit", robots); }

Vec2 EvaderPosition(const Scenario& sc) { return ShapesOf(sc, ShapeRole::kEvader).at(0).center; }

// Smallest surface gap from a robot disc at `p` to walls, obstacles, moving obstacles, the
// evader (except the disc centred at `except`, if given) and the robots not in `skip`.
double Clearance(const Scenario& sc, Vec2 p, const std::vector<int>& skip,
                 const Shape* except = nullptr) {
  double gap = std::min(kHalf - std::abs(p.x), kHalf - std::abs(p.y)) - kR;
  for (ShapeRole role : {ShapeRole::kObstacle, ShapeRole::kMovingObstacle, ShapeRole::kEvader}) {
    for (const Shape& s : ShapesOf(sc, role)) {
      if (except != nullptr && s.center.x == except->center.x && s.center.y == except->center.y) {
        continue;
      }
      gap = std::min(gap, Distance(p, s.center) - s.radius - kR);
    }
  }
  for (int k = 0; k < sc.spec().num_robots; ++k) {
    if (std::find(skip.begin(), skip.end(), k) != skip.end()) continue;
    gap = std::min(gap, Distance(p, sc.robot_pose(k).position) - 2 * kR);
  }
  return gap;
}

// Places robot 0 at surface gap `gap` from the disc `s` (centre and radius), on the first
// side (of 16) whose spot keeps `margin` from everything else; facing the disc.
bool PlaceNear(Scenario& sc, const Shape& s, double gap, double margin, int robot = 0) {
  for (int k = 0; k < 16; ++k) {
    const Vec2 dir = Vec2::FromAngle(2 * kPi * k / 16);
    const Vec2 p = s.center + dir * (s.radius + kR + gap);
    if (Clearance(sc, p, {robot}, &s) < margin) continue;
    sc.TeleportRobot(robot, p, (dir * -1.0).Angle());
    return true;
  }
  return false;
}

// Every robot not in `concerned` has cost 0.
void OthersClean(const Scenario& sc, const std::vector<int>& concerned) {
  for (int k = 0; k < sc.spec().num_robots; ++k) {
    if (std::find(concerned.begin(), concerned.end(), k) != concerned.end()) continue;
    CHECK(sc.costs()[k] == 0.0f);
  }
}

TEST_CASE("pursuit spec", "[pursuit]") {
  auto sc = Make();
  const ScenarioSpec& s = sc->spec();
  testing::CheckSpec(s, {.name = "pursuit",
                         .num_robots = 3,
                         .min_robots = 2,
                         .max_robots = 6,
                         .obs_dim = 35,
                         .state_dim = 3 * 7 + 7 + 2 * 4,
                         .max_steps = 500});
  testing::CheckObsLayout(s, {{"sensors", 12},
                              {"ray_lidar", 16},
                              {"evader_position", 2},
                              {"evader_velocity", 2},
                              {"slot_error", 2},
                              {"max_gap", 1}});
  for (int robots = 2; robots <= 6; ++robots) {
    auto other = Make(robots);
    CHECK(other->spec().num_robots == robots);
    CHECK(other->spec().obs_dim == 35);
    CHECK(other->spec().state_dim == robots * 7 + 15);
  }
  testing::CheckRejectsRobotCounts("pursuit", {1, 7, -1});
}

TEST_CASE("pursuit reset has zero cost and reward", "[pursuit]") {
  for (int robots : {3, 6}) {
    auto sc = Make(robots);
    for (uint64_t seed = 0; seed < 200; ++seed) {
      sc->Reset(seed);
      REQUIRE(sc->outcome() == Outcome::kRunning);
      const Vec2 e = EvaderPosition(*sc);
      for (int i = 0; i < robots; ++i) {
        REQUIRE(sc->costs()[i] == 0.0f);
        REQUIRE(sc->rewards()[i] == 0.0f);
        REQUIRE(sc->triggers()[i] < 1.0f);
        REQUIRE(Distance(sc->robot_pose(i).position, e) >= 1.5);
      }
    }
  }
}

TEST_CASE("pursuit collisions cost, trigger and end as risk", "[pursuit]") {
  auto sc = Make();
  SECTION("static obstacle") {
    sc->Reset(3);
    const Shape o = ShapesOf(*sc, ShapeRole::kObstacle).at(0);
    REQUIRE(PlaceNear(*sc, o, -0.004, 0.35));
    StepWith(*sc, 1.0f);
    CHECK(sc->costs()[0] == 1.0f);
    CHECK(sc->triggers()[0] == 1.0f);
    CHECK(sc->outcome() == Outcome::kRisk);
    CHECK(sc->steps() == 1);
    OthersClean(*sc, {0});
  }
  SECTION("moving obstacle") {
    sc->Reset(4);
    const Shape m = ShapesOf(*sc, ShapeRole::kMovingObstacle).at(1);
    REQUIRE(PlaceNear(*sc, m, -0.004, 0.35));
    StepStill(*sc);
    CHECK(sc->costs()[0] == 1.0f);
    CHECK(sc->triggers()[0] == 1.0f);
    CHECK(sc->outcome() == Outcome::kRisk);
    OthersClean(*sc, {0});
  }
  SECTION("wall") {
    sc->Reset(5);
    bool placed = false;
    for (double y = -2.5; y <= 2.5 && !placed; y += 0.1) {
      const Vec2 p{kHalf - kR + 0.004, y};
      if (Clearance(*sc, p, {0}) > -0.01 && Clearance(*sc, {p.x - 0.4, y}, {0}) > 0.3) {
        sc->TeleportRobot(0, p, 0.0);
        placed = true;
      }
    }
    REQUIRE(placed);
    StepWith(*sc, 1.0f);
    CHECK(sc->costs()[0] == 1.0f);
    CHECK(sc->triggers()[0] == 1.0f);
    CHECK(sc->outcome() == Outcome::kRisk);
    OthersClean(*sc, {0});
  }
  SECTION("another pursuer") {
    sc->Reset(6);
    bool placed = false;
    for (double x = -2.0; x <= 2.0 && !placed; x += 0.25) {
      for (double y = -2.0; y <= 2.0 && !placed; y += 0.25) {
        const Vec2 p{x, y}, q{x + 2 * kR - 0.004, y};
        if (Clearance(*sc, p, {0, 1}) > 0.4 && Clearance(*sc, q, {0, 1}) > 0.4) {
          sc->TeleportRobot(0, p, 0.0);
          sc->TeleportRobot(1, q, kPi);
          placed = true;
        }
      }
    }
    REQUIRE(placed);
    StepStill(*sc);
    CHECK(sc->costs()[0] == 1.0f);
    CHECK(sc->costs()[1] == 1.0f);
    CHECK(sc->triggers()[0] == 1.0f);
    CHECK(sc->outcome() == Outcome::kRisk);
    OthersClean(*sc, {0, 1});
  }
  SECTION("driving into an obstacle ends on the contact step") {
    sc->Reset(7);
    const Shape o = ShapesOf(*sc, ShapeRole::kObstacle).at(1);
    REQUIRE(PlaceNear(*sc, o, 0.3, 0.5));
    bool proximity_before = false;
    while (!sc->done()) {
      StepWith(*sc, 0.6f);
      if (!sc->done() && sc->costs()[0] == 1.0f) proximity_before = true;
    }
    CHECK(proximity_before);  // the gap < 0.1 rule costs before the contact
    CHECK(sc->outcome() == Outcome::kRisk);
    CHECK(sc->costs()[0] == 1.0f);
    CHECK(sc->triggers()[0] == 1.0f);
    CHECK(sc->steps() < 60);
  }
}

TEST_CASE("pursuit evader contact is neither cost nor collision", "[pursuit]") {
  auto sc = Make();
  sc->Reset(8);
  const Shape e = ShapesOf(*sc, ShapeRole::kEvader).at(0);
  REQUIRE(PlaceNear(*sc, e, -0.004, 0.35));
  StepWith(*sc, 1.0f);
  CHECK(sc->costs()[0] == 0.0f);
  CHECK(sc->outcome() == Outcome::kRunning);
}

TEST_CASE("pursuit proximity costs below a 0.1 gap and warns over 0.2 before", "[pursuit]") {
  auto sc = Make();
  for (ShapeRole role : {ShapeRole::kObstacle, ShapeRole::kMovingObstacle}) {
    for (int seed = 10; seed < 13; ++seed) {
      sc->Reset(seed);
      const Shape s = ShapesOf(*sc, role).at(0);
      REQUIRE(PlaceNear(*sc, s, 0.05, 0.35));
      StepStill(*sc);
      CHECK(sc->costs()[0] == 1.0f);
      CHECK(sc->triggers()[0] == 1.0f);
      CHECK(sc->outcome() == Outcome::kRunning);
      OthersClean(*sc, {0});

      sc->Reset(seed);
      REQUIRE(PlaceNear(*sc, s, 0.2, 0.35));
      StepStill(*sc);
      CHECK(sc->costs()[0] == 0.0f);
      // Trigger ramps 1 - (gap - 0.1) / 0.2; a moving obstacle shifts 6 mm in a step.
      CHECK(sc->triggers()[0] == Approx(0.5).margin(0.04));
    }
  }
  SECTION("wall") {
    sc->Reset(13);
    bool placed = false;
    for (double y = -2.5; y <= 2.5 && !placed; y += 0.1) {
      const Vec2 p{-(kHalf - kR - 0.05), y};
      if (Clearance(*sc, p, {0}) > 0.04 && Clearance(*sc, {p.x + 0.5, y}, {0}) > 0.35) {
        sc->TeleportRobot(0, p, 0.0);
        placed = true;
      }
    }
    REQUIRE(placed);
    StepStill(*sc);
    CHECK(sc->costs()[0] == 1.0f);
    CHECK(sc->outcome() == Outcome::kRunning);
    OthersClean(*sc, {0});
    const Vec2 p = sc->robot_pose(0).position;
    sc->TeleportRobot(0, {p.x + 0.15, p.y}, 0.0);  // gap 0.2
    StepStill(*sc);
    CHECK(sc->costs()[0] == 0.0f);
    CHECK(sc->triggers()[0] == Approx(0.5).margin(1e-3));
  }
  SECTION("another pursuer") {
    sc->Reset(14);
    bool placed = false;
    for (double x = -2.0; x <= 2.0 && !placed; x += 0.25) {
      for (double y = -2.0; y <= 2.0 && !placed; y += 0.25) {
        const Vec2 p{x, y}, q{x + 2 * kR + 0.2, y};
        if (Clearance(*sc, p, {0, 1}) > 0.4 && Clearance(*sc, q, {0, 1}) > 0.4) {
          sc->TeleportRobot(0, p, 0.0);
          sc->TeleportRobot(1, q, 0.0);
          placed = true;
        }
      }
    }
    REQUIRE(placed);
    StepStill(*sc);
    CHECK(sc->costs()[0] == 0.0f);
    CHECK(sc->triggers()[0] == Approx(0.5).margin(1e-3));
    CHECK(sc->triggers()[1] == Approx(0.5).margin(1e-3));
    const Vec2 p = sc->robot_pose(0).position;
    sc->TeleportRobot(1, {p.x + 2 * kR + 0.05, p.y}, 0.0);
    StepStill(*sc);
    CHECK(sc->costs()[0] == 1.0f);
    CHECK(sc->costs()[1] == 1.0f);
    CHECK(sc->outcome() == Outcome::kRunning);
    OthersClean(*sc, {0, 1});
  }
}

TEST_CASE("pursuit speed above 1 m/s costs, warns from 0.75 m/s", "[pursuit]") {
  auto sc = Make();
  sc->Reset(20);
  // A lane of 0.8 m in +x with clearance 0.35 from everything.
  bool placed = false;
  for (double x = -2.5; x <= 1.5 && !placed; x += 0.2) {
    for (double y = -2.5; y <= 2.5 && !placed; y += 0.2) {
      bool clear = true;
      for (double t = 0.0; t <= 0.8 && clear; t += 0.1)
        clear = Clearance(*sc, {x + t, y}, {0}) > 0.5;
      if (clear) {
        sc->TeleportRobot(0, {x, y}, 0.0);
        placed = true;
      }
    }
  }
  REQUIRE(placed);
  bool warned = false, costed = false;
  for (int k = 0; k < 25 && !sc->done(); ++k) {
    StepWith(*sc, 1.0f);
    const double v = sc->robot_pose(0).velocity.Norm();
    if (v > 1.0) {
      CHECK(sc->costs()[0] == 1.0f);
      CHECK(sc->triggers()[0] == 1.0f);
      costed = true;
    } else {
      CHECK(sc->costs()[0] == 0.0f);
      if (v > 0.76) {
        CHECK(sc->triggers()[0] > 0.0f);
        CHECK(sc->triggers()[0] < 1.0f);
        CHECK(sc->triggers()[0] == Approx(1.0 - (1.0 - v) / 0.25).margin(1e-4));
        warned = true;
      }
    }
    OthersClean(*sc, {0});
  }
  CHECK(warned);
  CHECK(costed);
  CHECK(sc->outcome() == Outcome::kRunning);
}

// Teleports the pursuers onto bearings `bearings` (relative to a rotation searched so that
// every spot is clear) at `radius` around the evader. False if no rotation fits.
bool Surround(Scenario& sc, std::vector<double> bearings, std::vector<double> radii) {
  const Vec2 e = EvaderPosition(sc);
  const int n = sc.spec().num_robots;
  for (int r = 0; r < 36; ++r) {
    const double phi = 2 * kPi * r / 36;
    bool ok = true;
    for (int i = 0; i < n && ok; ++i) {
      const Vec2 p = e + Vec2::FromAngle(phi + bearings[i]) * radii[i];
      double gap = std::min(kHalf - std::abs(p.x), kHalf - std::abs(p.y)) - kR;
      for (ShapeRole role : {ShapeRole::kObstacle, ShapeRole::kMovingObstacle}) {
        for (const Shape& s : ShapesOf(sc, role)) {
          gap = std::min(gap, Distance(p, s.center) - s.radius - kR);
        }
      }
      ok = gap > 0.3;
    }
    if (!ok) continue;
    for (int i = 0; i < n; ++i) {
      sc.TeleportRobot(i, e + Vec2::FromAngle(phi + bearings[i]) * radii[i], 0.0);
    }
    return true;
  }
  return false;
}

TEST_CASE("pursuit success: encircled within 1 m for 5 consecutive steps", "[pursuit]") {
  SECTION("three pursuers") {
    auto sc = Make(3);
    sc->Reset(30);
    REQUIRE(Surround(*sc, {0.0, 2 * kPi / 3, 4 * kPi / 3}, {0.5, 0.5, 0.5}));
    for (int k = 1; k <= 4; ++k) {
      StepStill(*sc);
      REQUIRE(sc->outcome() == Outcome::kRunning);
    }
    StepStill(*sc);
    CHECK(sc->outcome() == Outcome::kSuccess);
    CHECK(sc->steps() == 5);
    for (int i = 0; i < 3; ++i) {
      // +5 bonus, encirclement 0.05 * (1 - 1/3), the evader barely moved.
      CHECK(sc->rewards()[i] == Approx(5.0 + 0.05 * 2.0 / 3.0).margin(0.03));
    }
  }
  SECTION("a gap wider than pi is no encirclement") {
    auto sc = Make(3);
    sc->Reset(31);
    REQUIRE(Surround(*sc, {0.0, 0.45 * kPi, 0.9 * kPi}, {0.5, 0.5, 0.5}));
    for (int k = 0; k < 10; ++k) StepStill(*sc);
    CHECK(sc->outcome() == Outcome::kRunning);
  }
  SECTION("a pursuer beyond 1 m is no encirclement") {
    auto sc = Make(3);
    sc->Reset(32);
    REQUIRE(Surround(*sc, {0.0, 2 * kPi / 3, 4 * kPi / 3}, {0.5, 0.5, 1.3}));
    for (int k = 0; k < 8; ++k) StepStill(*sc);
    CHECK(sc->outcome() == Outcome::kRunning);
  }
  SECTION("two pursuers need max gap < pi + 0.2") {
    auto sc = Make(2);
    sc->Reset(33);
    REQUIRE(Surround(*sc, {0.0, kPi}, {0.5, 0.5}));
    for (int k = 0; k < 5; ++k) StepStill(*sc);
    CHECK(sc->outcome() == Outcome::kSuccess);
    sc->Reset(33);
    REQUIRE(Surround(*sc, {0.0, 0.8 * kPi}, {0.5, 0.5}));
    for (int k = 0; k < 10; ++k) StepStill(*sc);
    CHECK(sc->outcome() == Outcome::kRunning);
  }
}

TEST_CASE("pursuit timeout at 500 steps of standing still", "[pursuit]") {
  auto sc = Make();
  for (uint64_t seed : {40, 41}) {
    sc->Reset(seed);
    double max_evader_speed = 0.0;
    const int evader_state = 3 * 7;
    while (!sc->done()) {
      StepStill(*sc);
      const std::span<const float> s = sc->state();
      max_evader_speed = std::max(
          max_evader_speed, std::hypot(double{s[evader_state + 4]}, double{s[evader_state + 5]}));
    }
    CHECK(sc->outcome() == Outcome::kTimeout);
    CHECK(sc->steps() == 500);
    CHECK(max_evader_speed > 0.3);     // it flees
    CHECK(max_evader_speed <= 0.801);  // thrust capped: below 0.8 m/s
  }
}

TEST_CASE("pursuit moving obstacles patrol straight segments at 0.3 m/s", "[pursuit]") {
  auto sc = Make();
  sc->Reset(50);
  const int base = 3 * 7 + 7;
  std::vector<Vec2> last(2), dir(2);
  std::vector<int> reversals(2, 0);
  for (int j = 0; j < 2; ++j) {
    const std::span<const float> s = sc->state();
    last[j] = {s[base + 4 * j] * kHalf, s[base + 4 * j + 1] * kHalf};
    CHECK(std::hypot(s[base + 4 * j + 2], s[base + 4 * j + 3]) == Approx(0.3).margin(1e-6));
  }
  while (!sc->done()) {
    StepStill(*sc);
    const std::span<const float> s = sc->state();
    for (int j = 0; j < 2; ++j) {
      const Vec2 p{s[base + 4 * j] * kHalf, s[base + 4 * j + 1] * kHalf};
      const Vec2 d = p - last[j];
      REQUIRE(d.Norm() <= 0.3 * 0.02 + 1e-5);
      if (dir[j].Norm() == 0.0) dir[j] = d * (1.0 / d.Norm());
      CHECK(std::abs(dir[j].Cross(d)) < 1e-5);  // on one line
      if (d.Dot(dir[j]) < 0) {
        ++reversals[j];
        dir[j] = dir[j] * -1.0;
      }
      last[j] = p;
    }
  }
  CHECK(reversals[0] >= 1);
  CHECK(reversals[1] >= 1);
}

TEST_CASE("pursuit observation encoding", "[pursuit]") {
  auto sc = Make();
  SECTION("wall straight ahead on ray 0") {
    sc->Reset(60);
    bool placed = false;
    for (double y = -2.5; y <= 2.5 && !placed; y += 0.05) {
      bool clear = true;
      for (double x = 1.0; x <= 2.6 && clear; x += 0.05) clear = Clearance(*sc, {x, y}, {0}) > 0.2;
      if (clear) {
        sc->TeleportRobot(0, {2.0, y}, 0.0);
        placed = true;
      }
    }
    REQUIRE(placed);
    const std::span<const float> o = sc->observations().subspan(0, 35);
    CHECK(o[kLidar] == Approx((3.0 - 1.0) / 3.0).margin(1e-4));
  }
  SECTION("evader position and velocity in the body frame") {
    sc->Reset(61);
    for (int k = 0; k < 30; ++k) StepStill(*sc);  // let the evader get going
    const double yaw = 0.7;
    const Vec2 p = sc->robot_pose(1).position;
    sc->TeleportRobot(1, p, yaw);
    const Vec2 e = EvaderPosition(*sc);
    const std::span<const float> o = sc->observations().subspan(35, 35);
    const Vec2 rel = (e - p).ToBody(yaw);
    CHECK(o[kEvaderPos] == Approx(rel.x / 3.0).margin(1e-5));
    CHECK(o[kEvaderPos + 1] == Approx(rel.y / 3.0).margin(1e-5));
    const std::span<const float> s = sc->state();
    const Vec2 ve{s[21 + 4], s[21 + 5]};
    REQUIRE(ve.Norm() > 0.1);
    const Vec2 vb = ve.ToBody(yaw);
    CHECK(o[kEvaderVel] == Approx(vb.x).margin(1e-5));
    CHECK(o[kEvaderVel + 1] == Approx(vb.y).margin(1e-5));
    CHECK(s[21] == Approx(e.x / 3.0).margin(1e-5));
    CHECK(s[22] == Approx(e.y / 3.0).margin(1e-5));
  }
  SECTION("slot errors and max gap") {
    sc->Reset(62);
    // Bearings phi, phi + pi/2, phi + pi: slots phi - pi/6 + 2 pi k / 3, errors -pi/6, 0,
    // +pi/6; the largest gap is pi.
    REQUIRE(Surround(*sc, {0.0, kPi / 2, kPi}, {0.6, 0.6, 0.6}));
    const double errs[3] = {-kPi / 6, 0.0, kPi / 6};
    for (int i = 0; i < 3; ++i) {
      const std::span<const float> o = sc->observations().subspan(35 * i, 35);
      CHECK(o[kSlot] == Approx(std::cos(errs[i])).margin(1e-5));
      CHECK(o[kSlot + 1] == Approx(std::sin(errs[i])).margin(1e-5));
      CHECK(o[kGap] == Approx(1.0).margin(1e-5));
    }
  }
}

TEST_CASE("pursuit scripted policy beats random", "[pursuit]") {
  auto sc = Make();
  const auto [scripted, random] = testing::ScoreBaseline(*sc, 5, 100);
  INFO("scripted " << scripted << "; random " << random);
  CHECK(scripted.ret > random.ret + 10.0);
  CHECK(scripted.cost < random.cost);
  CHECK(scripted.successes >= 4);
  CHECK(random.successes == 0);
}

}  // namespace
}  // namespace ubsrl::sim
