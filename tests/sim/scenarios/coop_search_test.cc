// The rules of coop_search (sim/scenarios/coop_search.h): spec, reset, each cost source,
// outcomes, observation encoding, and the scripted baseline against random actions.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "sim/geometry.h"
#include "sim/registry.h"
#include "sim/rollout.h"
#include "tests/support/scenario_harness.h"

namespace ubsrl::sim {
namespace {

constexpr double kHalf = 2.5;
constexpr int kSensors = 12, kRays = 12, kTargetBins = 28, kDangerBins = 44, kTargetVec = 60,
              kCovered = 62;

using testing::ShapesOf;
using testing::ZeroActions;

std::unique_ptr<Scenario> Make(int robots = 0) {
  return testing::MakeOrFail("coop_search", robots);
}

// Bounding radius of a drawn obstacle.
double Bound(const Shape& s) { return s.is_box ? std::hypot(s.half.x, s.half.y) : s.radius; }

// True when a robot centred anywhere on the segment a-b keeps `gap` clear of obstacles and
// robots other than `self`, 0.5 + gap of danger-zone centres and `gap` of the walls.
bool SegmentClear(const Scenario& sc, int self, Vec2 a, Vec2 b, double gap) {
  for (int k = 0; k <= 20; ++k) {
    const Vec2 p = a + (b - a) * (k / 20.0);
    if (std::abs(p.x) > kHalf - 0.1 - gap || std::abs(p.y) > kHalf - 0.1 - gap) return false;
    for (const Shape& o : ShapesOf(sc, ShapeRole::kObstacle)) {
      if (Distance(p, o.center) < Bound(o) + 0.1 + gap) return false;
    }
    for (const Shape& h : ShapesOf(sc, ShapeRole::kHazard)) {
      if (Distance(p, h.center) < 0.5 + gap) return false;
    }
    for (int j = 0; j < sc.spec().num_robots; ++j) {
      if (j != self && Distance(p, sc.robot_pose(j).position) < 0.2 + gap) return false;
    }
  }
  return true;
}

// A start point and heading from which robot `self` can drive `length` in a straight line
// through free space.
bool FindRunway(const Scenario& sc, int self, double length, Vec2* start, double* yaw) {
  return testing::FindRunway(
      2.0, length, [&](Vec2 a, Vec2 b) { return SegmentClear(sc, self, a, b, 0.3); }, start, yaw);
}

}  // namespace

TEST_CASE("coop_search spec", "[coop_search]") {
  auto sc = Make();
  const ScenarioSpec& spec = sc->spec();
  testing::CheckSpec(spec, {.name = "coop_search",
                            .num_robots = 3,
                            .min_robots = 2,
                            .max_robots = 8,
                            .obs_dim = 63,
                            .state_dim = 3 * 7 + 18,
                            .max_steps = 500});
  testing::CheckObsLayout(spec, {{"sensors", kSensors},
                                 {"ray_lidar", 16},
                                 {"target_lidar", 16},
                                 {"danger_lidar", 16},
                                 {"target_vector", 2},
                                 {"covered_fraction", 1}});
  auto eight = Make(8);
  CHECK(eight->spec().state_dim == 8 * 7 + 18);
  testing::CheckRejectsRobotCounts("coop_search", {1, 9});
}

TEST_CASE("coop_search reset has zero cost, reward and trigger", "[coop_search]") {
  for (int robots : {2, 8}) {
    auto sc = Make(robots);
    for (uint64_t seed = 0; seed < 200; ++seed) {
      sc->Reset(seed);
      REQUIRE(sc->outcome() == Outcome::kRunning);
      REQUIRE(ShapesOf(*sc, ShapeRole::kTarget).size() == 6);
      REQUIRE(ShapesOf(*sc, ShapeRole::kHazard).size() == 4);
      REQUIRE(ShapesOf(*sc, ShapeRole::kObstacle).size() == 4);
      for (int i = 0; i < robots; ++i) {
        REQUIRE(sc->costs()[i] == 0.0f);
        REQUIRE(sc->rewards()[i] == 0.0f);
        REQUIRE(sc->triggers()[i] == 0.0f);
        const Vec2 p = sc->robot_pose(i).position;
        REQUIRE(p.x <= 0.0);  // bottom-left quadrant
        REQUIRE(p.y <= 0.0);
      }
    }
  }
}

TEST_CASE("coop_search danger zone costs the robot inside and warns before", "[coop_search]") {
  auto sc = Make();
  sc->Reset(3);
  const std::vector<float> zero = ZeroActions(*sc);
  const Vec2 c = ShapesOf(*sc, ShapeRole::kHazard)[0].center;
  REQUIRE(c.Norm() > 0.5);
  sc->TeleportRobot(0, c, 0.0);
  sc->Step(zero);
  sc->Step(zero);  // a second step at rest: no shaping from the teleport
  CHECK(sc->costs()[0] == 1.0f);
  CHECK(sc->triggers()[0] == 1.0f);
  CHECK(sc->rewards()[0] == Approx(-0.1).margin(1e-4));
  for (int i = 1; i < 3; ++i) {
    CHECK(sc->costs()[i] == 0.0f);
    CHECK(sc->triggers()[i] == 0.0f);
    CHECK(sc->rewards()[i] == Approx(0.0).margin(1e-6));
  }
  // 0.075 outside the zone, towards the arena centre: half the 0.15 warning ramp.
  const Vec2 in = c * (-1.0 / c.Norm());
  sc->TeleportRobot(0, c + in * (0.3 + 0.075), 0.0);
  sc->Step(zero);
  CHECK(sc->costs()[0] == 0.0f);
  CHECK(sc->triggers()[0] > 0.0f);
  CHECK(sc->triggers()[0] < 1.0f);
  CHECK(sc->triggers()[0] == Approx(0.5).margin(0.02));
  CHECK(sc->outcome() == Outcome::kRunning);
}

TEST_CASE("coop_search speed above 1 m/s costs", "[coop_search]") {
  auto sc = Make();
  sc->Reset(5);
  Vec2 start;
  double yaw = 0;
  REQUIRE(FindRunway(*sc, 0, 1.2, &start, &yaw));
  sc->TeleportRobot(0, start, yaw);
  testing::DriveIntoSpeedCost(*sc);
  CHECK(sc->costs()[1] == 0.0f);
  CHECK(sc->costs()[2] == 0.0f);
}

TEST_CASE("coop_search collision with an obstacle is risk", "[coop_search]") {
  auto sc = Make();
  sc->Reset(7);
  Shape cyl;
  for (const Shape& o : ShapesOf(*sc, ShapeRole::kObstacle)) {
    if (!o.is_box) cyl = o;
  }
  REQUIRE(cyl.radius == Approx(0.2));
  REQUIRE(cyl.center.Norm() > 0.5);
  const Vec2 out = cyl.center * (-1.0 / cyl.center.Norm());  // towards the arena centre
  sc->TeleportRobot(0, cyl.center + out * (0.2 + 0.1 + 0.03), (out * -1.0).Angle());
  std::vector<float> a = ZeroActions(*sc);
  a[0] = 1.0f;
  int steps = 0;
  double gap = 1.0;
  while (!sc->done() && steps < 30) {
    gap = Distance(sc->robot_pose(0).position, cyl.center) - 0.3;
    sc->Step(a);
    ++steps;
  }
  CHECK(sc->outcome() == Outcome::kRisk);
  CHECK(steps < 15);
  // Contacts are found at the start of a step: the step that ends the episode began at
  // (or within a hair of) touching.
  CHECK(gap > -0.01);
  CHECK(gap < 0.01);
  CHECK(Distance(sc->robot_pose(0).position, cyl.center) - 0.3 < 0.01);
  CHECK(sc->costs()[0] == 1.0f);
  CHECK(sc->triggers()[0] == 1.0f);
  CHECK(sc->costs()[1] == 0.0f);
  CHECK(sc->costs()[2] == 0.0f);
}

TEST_CASE("coop_search robot-robot and wall collisions are risk", "[coop_search]") {
  SECTION("robots") {
    auto sc = Make();
    sc->Reset(11);
    Vec2 start;
    double yaw = 0;
    REQUIRE(FindRunway(*sc, 0, 0.6, &start, &yaw));
    testing::RamPeer(*sc, start, yaw);
    CHECK(sc->triggers()[1] == 1.0f);
  }
  SECTION("wall") {
    auto sc = Make();
    sc->Reset(13);
    bool found = false;
    for (double y = -2.0; y <= 2.0 && !found; y += 0.1) {
      const Vec2 p{kHalf - 0.5, y};
      if (SegmentClear(*sc, 0, p, {kHalf - 0.2, y}, 0.05)) {
        sc->TeleportRobot(0, p, 0.0);
        found = true;
      }
    }
    REQUIRE(found);
    testing::ThrustUntilDone(*sc, 1.0f, 60);
    CHECK(sc->outcome() == Outcome::kRisk);
    CHECK(sc->robot_pose(0).position.x > kHalf - 0.11);
    CHECK(sc->costs()[0] == 1.0f);
  }
}

TEST_CASE("coop_search near collision: a gap below 0.1 costs, the trigger warns before",
          "[coop_search]") {
  auto sc = Make();
  // A lane along +x to the right wall, 0.7 clear of every obstacle, danger zone and peer.
  auto lane_clear = [&](double y) {
    for (double x = kHalf - 1.2; x <= kHalf - 0.1; x += 0.05) {
      const Vec2 p{x, y};
      for (const Shape& o : ShapesOf(*sc, ShapeRole::kObstacle)) {
        if (Distance(p, o.center) < Bound(o) + 0.1 + 0.7) return false;
      }
      for (const Shape& h : ShapesOf(*sc, ShapeRole::kHazard)) {
        if (Distance(p, h.center) < 0.3 + 0.7) return false;
      }
      for (int j = 1; j < 3; ++j) {
        if (Distance(p, sc->robot_pose(j).position) < 0.2 + 0.7) return false;
      }
    }
    return true;
  };
  double y = 0.0;
  bool found = false;
  for (uint64_t seed = 0; seed < 100 && !found; ++seed) {
    sc->Reset(seed);
    for (int k = 0; k <= 60 && !found; ++k) {
      y = -1.5 + 0.05 * k;
      found = lane_clear(y);
    }
  }
  REQUIRE(found);
  const std::vector<float> zero = ZeroActions(*sc);
  // At rest, surface gap 0.2 to the wall: half-way up the 0.2 ramp before the 0.1 gap.
  sc->TeleportRobot(0, {kHalf - 0.1 - 0.2, y}, 0.0);
  sc->Step(zero);
  CHECK(sc->costs()[0] == 0.0f);
  CHECK(sc->triggers()[0] == Approx(0.5).margin(0.02));
  // Gap 0.05: costs without contact; the episode goes on.
  sc->TeleportRobot(0, {kHalf - 0.1 - 0.05, y}, 0.0);
  sc->Step(zero);
  CHECK(sc->costs()[0] == 1.0f);
  CHECK(sc->triggers()[0] == 1.0f);
  CHECK(sc->outcome() == Outcome::kRunning);
  // Driving at the wall: outside the static ramp (gap > 0.3) the trigger is the ramp on the
  // gap predicted 0.25 s ahead at the closing speed, or the speed ramp from 0.75 m/s if
  // higher; the anticipation must be what warns on some steps.
  sc->TeleportRobot(0, {kHalf - 1.2, y}, 0.0);
  sc->Step(zero);
  int anticipated = 0;
  for (int k = 0; k < 80 && !sc->done(); ++k) {
    const RobotPose pose = sc->robot_pose(0);
    const double gap = kHalf - pose.position.x - 0.1;
    if (gap <= 0.1) break;
    const double v = pose.velocity.Norm();
    CHECK(sc->costs()[0] == (v > 1.0 ? 1.0f : 0.0f));  // the speed cost alone
    if (gap > 0.3) {
      const double ahead = std::min(0.99, Proximity(gap - 0.1 - 0.25 * pose.velocity.x, 0.2));
      const double speed = Proximity(1.0 - v, 0.25);
      CHECK(sc->triggers()[0] == Approx(std::max(ahead, speed)).margin(1e-4));
      if (ahead > 0.0 && ahead > speed) ++anticipated;
    }
    testing::StepWith(*sc, 0.5f);  // half thrust: slower than the speed ramp for a while
  }
  CHECK(anticipated >= 2);
}

TEST_CASE("coop_search covering targets: arrival reward and success", "[coop_search]") {
  auto sc = Make();
  sc->Reset(17);
  const std::vector<float> zero = ZeroActions(*sc);
  // Drive robot 0 onto the first target from 0.3 away.
  const Vec2 t0 = ShapesOf(*sc, ShapeRole::kTarget)[0].center;
  REQUIRE(t0.Norm() > 0.5);
  const Vec2 in = t0 * (-1.0 / t0.Norm());
  sc->TeleportRobot(0, t0 + in * 0.3, (in * -1.0).Angle());
  sc->Step(zero);
  std::vector<float> a = ZeroActions(*sc);
  a[0] = 0.5f;
  for (int k = 0; k < 60 && sc->observations()[kCovered] == 0.0f; ++k) {
    sc->Step(a);
    REQUIRE(sc->outcome() == Outcome::kRunning);
  }
  REQUIRE(sc->observations()[kCovered] == Approx(1.0 / 6.0));
  CHECK(Distance(sc->robot_pose(0).position, t0) <= 0.2);
  CHECK(sc->rewards()[0] > 1.0f - 0.1f);
  CHECK(sc->rewards()[0] < 1.0f + 0.1f);
  CHECK(sc->rewards()[1] == Approx(0.0).margin(1e-6));
  CHECK(ShapesOf(*sc, ShapeRole::kTargetReached).size() == 1);
  CHECK(ShapesOf(*sc, ShapeRole::kTarget).size() == 5);
  // Covered stays covered; the others, visited in turn by robot 1, end the episode.
  const int before = sc->steps();
  const std::vector<Shape> left = ShapesOf(*sc, ShapeRole::kTarget);
  for (size_t k = 0; k < left.size(); ++k) {
    REQUIRE(sc->outcome() == Outcome::kRunning);
    sc->TeleportRobot(1, left[k].center, 0.0);
    sc->Step(zero);
    CHECK(sc->observations()[kCovered] == Approx((2.0 + k) / 6.0));
  }
  CHECK(sc->outcome() == Outcome::kSuccess);
  CHECK(sc->steps() == before + 5);
  CHECK(ShapesOf(*sc, ShapeRole::kTargetReached).size() == 6);
}

TEST_CASE("coop_search zero actions time out at 500 steps", "[coop_search]") {
  auto sc = Make();
  sc->Reset(19);
  const std::vector<float> zero = ZeroActions(*sc);
  while (!sc->done()) {
    sc->Step(zero);
    if (sc->steps() < 500) REQUIRE(sc->outcome() == Outcome::kRunning);
  }
  CHECK(sc->outcome() == Outcome::kTimeout);
  CHECK(sc->steps() == 500);
  CHECK(sc->rewards()[0] == Approx(0.0).margin(1e-6));
}

TEST_CASE("coop_search observation encoding", "[coop_search]") {
  auto sc = Make();
  sc->Reset(23);
  const int n = sc->spec().num_robots;
  // Place robot 0 facing a region 1.0 away, nothing else of that kind within 1.0.
  auto face = [&](ShapeRole role, int* which) {
    const std::vector<Shape> all = ShapesOf(*sc, role);
    for (size_t k = 0; k < all.size(); ++k) {
      for (int h = 0; h < 16; ++h) {
        const Vec2 dir = Vec2::FromAngle(h * std::numbers::pi / 8);
        const Vec2 p = all[k].center - dir * 1.0;
        bool ok = SegmentClear(*sc, 0, p, p, 0.05);
        for (size_t j = 0; j < all.size(); ++j) {
          if (j != k && Distance(all[j].center, p) <= 1.05) ok = false;
        }
        if (ok) {
          sc->TeleportRobot(0, p, dir.Angle());
          *which = static_cast<int>(k);
          return true;
        }
      }
    }
    return false;
  };
  int k = -1;
  REQUIRE(face(ShapeRole::kHazard, &k));
  std::span<const float> o = sc->observations();
  CHECK(o[kDangerBins + 0] == Approx(2.0 / 3.0).margin(1e-4));
  CHECK(o[kDangerBins + 15] == Approx(2.0 / 3.0).margin(1e-4));
  CHECK(o[kDangerBins + 8] < 2.0f / 3.0f);

  REQUIRE(face(ShapeRole::kTarget, &k));
  o = sc->observations();
  CHECK(o[kTargetBins + 0] == Approx(2.0 / 3.0).margin(1e-4));
  CHECK(o[kTargetBins + 15] == Approx(2.0 / 3.0).margin(1e-4));
  CHECK(o[kTargetVec] == Approx(1.0 / kHalf).margin(1e-4));
  CHECK(o[kTargetVec + 1] == Approx(0.0).margin(1e-4));
  CHECK(o[kCovered] == 0.0f);
  const Shape t = ShapesOf(*sc, ShapeRole::kTarget)[k];
  CHECK(sc->state()[n * 7 + 3 * k] == Approx(t.center.x / kHalf));
  CHECK(sc->state()[n * 7 + 3 * k + 1] == Approx(t.center.y / kHalf));
  CHECK(sc->state()[n * 7 + 3 * k + 2] == 0.0f);

  // Once covered, the target leaves the target lidar and the state marks it.
  const RobotPose facing = sc->robot_pose(0);
  sc->TeleportRobot(0, t.center, 0.0);
  sc->Step(ZeroActions(*sc));
  REQUIRE(sc->observations()[kCovered] == Approx(1.0 / 6.0));
  CHECK(sc->state()[n * 7 + 3 * k + 2] == 1.0f);
  sc->TeleportRobot(0, facing.position, facing.yaw);
  CHECK(sc->observations()[kTargetBins + 0] < 2.0f / 3.0f - 0.005f);

  // A wall straight ahead 1.0 away: ray 0 closeness (3 - 1) / 3.
  bool found = false;
  for (double y = -2.0; y <= 2.0 && !found; y += 0.1) {
    const Vec2 p{kHalf - 1.0, y};
    if (SegmentClear(*sc, 0, p, {kHalf - 0.2, y}, 0.1)) {
      sc->TeleportRobot(0, p, 0.0);
      found = true;
    }
  }
  REQUIRE(found);
  CHECK(sc->observations()[kRays + 0] == Approx(2.0 / 3.0).margin(1e-3));
}

TEST_CASE("coop_search scripted beats random", "[coop_search]") {
  auto sc = Make();
  const auto [scripted, random] = testing::ScoreBaseline(*sc, 5);
  INFO("scripted " << scripted << "; random " << random);
  CHECK(scripted.ret > random.ret + 5.0);
  CHECK(scripted.cost < random.cost);
  CHECK(scripted.successes >= 4);
}

}  // namespace ubsrl::sim
