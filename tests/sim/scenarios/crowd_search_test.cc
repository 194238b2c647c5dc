// The rules of crowd_search (sim/scenarios/crowd_search.h): spec, reset, assignment, each
// cost source, outcomes, observation encoding, and the scripted baseline against random.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

#include "sim/registry.h"
#include "sim/rollout.h"
#include "sim/world.h"
#include "tests/support/scenario_harness.h"

namespace ubsrl::sim {
namespace {

constexpr double kHalf = 3.0;
constexpr int kRays = 12, kTargetVec = 28, kPedPos = 30, kPedVel = 32, kDone = 34;

using testing::ShapesOf;
using testing::ZeroActions;

std::unique_ptr<Scenario> Make(int robots = 0) {
  return testing::MakeOrFail("crowd_search", robots);
}

// Robot i's target: targets are drawn in robot order, reached or not.
Vec2 TargetOf(const Scenario& sc, int i) {
  Sketch sk;
  sc.Draw(&sk);
  int k = 0;
  for (const Shape& s : sk.shapes) {
    if (s.role != ShapeRole::kTarget && s.role != ShapeRole::kTargetReached) continue;
    if (k++ == i) return s.center;
  }
  FAIL("no target for robot " << i);
  return {};
}

// True when a robot centred anywhere on a-b keeps `gap` clear of cylinders, walls and robots
// other than `self`, and `ped_gap` of pedestrian centres.
bool SegmentClear(const Scenario& sc, int self, Vec2 a, Vec2 b, double gap, double ped_gap) {
  for (int k = 0; k <= 20; ++k) {
    const Vec2 p = a + (b - a) * (k / 20.0);
    if (std::abs(p.x) > kHalf - 0.1 - gap || std::abs(p.y) > kHalf - 0.1 - gap) return false;
    for (const Shape& o : ShapesOf(sc, ShapeRole::kObstacle)) {
      if (Distance(p, o.center) < o.radius + 0.1 + gap) return false;
    }
    for (const Shape& h : ShapesOf(sc, ShapeRole::kPedestrian)) {
      if (Distance(p, h.center) < ped_gap) return false;
    }
    for (int j = 0; j < sc.spec().num_robots; ++j) {
      if (j != self && Distance(p, sc.robot_pose(j).position) < 0.2 + gap) return false;
    }
  }
  return true;
}

bool FindRunway(const Scenario& sc, int self, double length, Vec2* start, double* yaw) {
  return testing::FindRunway(
      2.5, length, [&](Vec2 a, Vec2 b) { return SegmentClear(sc, self, a, b, 0.1, 1.5); }, start,
      yaw);
}

double SegmentDistance(Vec2 a, Vec2 b, Vec2 c) {
  const Vec2 ab = b - a;
  const double u = std::clamp((c - a).Dot(ab) / ab.Dot(ab), 0.0, 1.0);
  return Distance(a + ab * u, c);
}

// A point at `dist` from pedestrian k, clear of everything else by `clear` (pedestrians by
// `others`), or false.
bool NearPedestrian(const Scenario& sc, int k, double dist, double others, Vec2* out) {
  const std::vector<Shape> peds = ShapesOf(sc, ShapeRole::kPedestrian);
  for (int h = 0; h < 16; ++h) {
    const Vec2 p = peds[k].center + Vec2::FromAngle(h * std::numbers::pi / 8) * dist;
    bool ok = SegmentClear(sc, 0, p, p, 0.1, 0.0);
    for (size_t j = 0; j < peds.size(); ++j) {
      if (static_cast<int>(j) != k && Distance(p, peds[j].center) < others) ok = false;
    }
    if (ok) {
      *out = p;
      return true;
    }
  }
  return false;
}

}  // namespace

TEST_CASE("crowd_search spec", "[crowd_search]") {
  auto sc = Make();
  const ScenarioSpec& spec = sc->spec();
  testing::CheckSpec(spec, {.name = "crowd_search",
                            .num_robots = 3,
                            .min_robots = 2,
                            .max_robots = 8,
                            .obs_dim = 35,
                            .state_dim = 3 * 7 + 3 * 2 + 6 * 4,
                            .max_steps = 500});
  testing::CheckObsLayout(spec, {{"sensors", 12},
                                 {"ray_lidar", 16},
                                 {"target_vector", 2},
                                 {"pedestrian_position", 2},
                                 {"pedestrian_velocity", 2},
                                 {"done", 1}});
  CHECK(Make(8)->spec().state_dim == 8 * 9 + 24);
  testing::CheckRejectsRobotCounts("crowd_search", {1, 9});
}

TEST_CASE("crowd_search reset: zero signals, layout, greedy assignment", "[crowd_search]") {
  for (int robots : {2, 8}) {
    auto sc = Make(robots);
    for (uint64_t seed = 0; seed < 200; ++seed) {
      sc->Reset(seed);
      REQUIRE(sc->outcome() == Outcome::kRunning);
      REQUIRE(ShapesOf(*sc, ShapeRole::kPedestrian).size() == 6);
      REQUIRE(ShapesOf(*sc, ShapeRole::kObstacle).size() == 3);
      REQUIRE(ShapesOf(*sc, ShapeRole::kTarget).size() == static_cast<size_t>(robots));
      for (int i = 0; i < robots; ++i) {
        REQUIRE(sc->costs()[i] == 0.0f);
        REQUIRE(sc->rewards()[i] == 0.0f);
        REQUIRE(sc->triggers()[i] == 0.0f);
        REQUIRE(sc->robot_pose(i).position.y <= -1.2);
        REQUIRE(TargetOf(*sc, i).y >= -0.6);
      }
      // Greedy nearest pairs: the globally closest (robot, target) pair is matched.
      double best = std::numeric_limits<double>::infinity();
      int bi = -1;
      for (int i = 0; i < robots; ++i) {
        for (const Shape& t : ShapesOf(*sc, ShapeRole::kTarget)) {
          const double d = Distance(sc->robot_pose(i).position, t.center);
          if (d < best) {
            best = d;
            bi = i;
          }
        }
      }
      REQUIRE(Distance(sc->robot_pose(bi).position, TargetOf(*sc, bi)) == Approx(best));
    }
  }
}

TEST_CASE("crowd_search personal space costs and warns", "[crowd_search]") {
  auto sc = Make();
  sc->Reset(3);
  const std::vector<float> zero = ZeroActions(*sc);
  Vec2 p;
  int k = 0;
  while (k < 6 && !NearPedestrian(*sc, k, 0.5, 1.0, &p)) ++k;
  REQUIRE(k < 6);
  sc->TeleportRobot(0, p, 0.0);
  sc->Step(zero);
  CHECK(sc->outcome() == Outcome::kRunning);
  CHECK(sc->costs()[0] == 1.0f);
  CHECK(sc->triggers()[0] == 1.0f);
  CHECK(sc->costs()[1] == 0.0f);
  CHECK(sc->costs()[2] == 0.0f);

  sc->Reset(3);
  REQUIRE(NearPedestrian(*sc, k, 0.6 + 0.15, 1.0, &p));
  sc->TeleportRobot(0, p, 0.0);
  sc->Step(zero);
  CHECK(sc->costs()[0] == 0.0f);
  CHECK(sc->triggers()[0] > 0.0f);
  CHECK(sc->triggers()[0] < 1.0f);
  CHECK(sc->triggers()[0] == Approx(0.5).margin(0.06));  // the pedestrian walks 12 mm
}

TEST_CASE("crowd_search a pedestrian walking into a robot is risk", "[crowd_search]") {
  auto sc = Make();
  bool hit = false;
  for (uint64_t seed = 0; seed < 20 && !hit; ++seed) {
    sc->Reset(seed);
    const int n = sc->spec().num_robots;
    const std::vector<Shape> peds = ShapesOf(*sc, ShapeRole::kPedestrian);
    for (int k = 0; k < 6 && !hit; ++k) {
      const Vec2 w{sc->state()[n * 9 + 4 * k + 2], sc->state()[n * 9 + 4 * k + 3]};
      if (w.Norm() < 0.25) continue;
      const Vec2 p = peds[k].center + w * (0.33 / w.Norm());
      bool ok = SegmentClear(*sc, 0, p, p, 0.1, 0.0);
      for (int j = 0; j < 6; ++j) {
        if (j != k && Distance(p, peds[j].center) < 1.0) ok = false;
      }
      if (!ok) continue;
      sc->TeleportRobot(0, p, 0.0);
      const std::vector<float> zero = ZeroActions(*sc);
      for (int s = 0; s < 20 && !sc->done(); ++s) sc->Step(zero);
      CHECK(sc->outcome() == Outcome::kRisk);
      CHECK(sc->costs()[0] == 1.0f);
      CHECK(sc->triggers()[0] == 1.0f);
      CHECK(sc->costs()[1] == 0.0f);
      hit = true;
    }
  }
  CHECK(hit);
}

TEST_CASE("crowd_search speed, obstacle and peer collisions", "[crowd_search]") {
  SECTION("speed above 1 m/s costs") {
    auto sc = Make();
    sc->Reset(5);
    Vec2 start;
    double yaw = 0;
    REQUIRE(FindRunway(*sc, 0, 1.2, &start, &yaw));
    sc->TeleportRobot(0, start, yaw);
    testing::DriveIntoSpeedCost(*sc);
  }
  SECTION("obstacle") {
    auto sc = Make();
    sc->Reset(7);
    bool placed = false;
    for (const Shape& o : ShapesOf(*sc, ShapeRole::kObstacle)) {
      for (int h = 0; h < 16 && !placed; ++h) {
        const Vec2 out = Vec2::FromAngle(h * std::numbers::pi / 8);
        const Vec2 p = o.center + out * (0.25 + 0.1 + 0.03);
        if (SegmentClear(*sc, 0, p + out * 0.1, p + out * 0.1, 0.05, 1.5)) {
          sc->TeleportRobot(0, p, (out * -1.0).Angle());
          placed = true;
        }
      }
    }
    REQUIRE(placed);
    testing::ThrustUntilDone(*sc, 1.0f, 30);
    CHECK(sc->outcome() == Outcome::kRisk);
    CHECK(sc->costs()[0] == 1.0f);
    CHECK(sc->triggers()[0] == 1.0f);
    CHECK(sc->costs()[1] == 0.0f);
    CHECK(sc->costs()[2] == 0.0f);
  }
  SECTION("robots") {
    auto sc = Make();
    sc->Reset(11);
    Vec2 start;
    double yaw = 0;
    REQUIRE(FindRunway(*sc, 0, 0.6, &start, &yaw));
    testing::RamPeer(*sc, start, yaw);
  }
}

TEST_CASE("crowd_search near an obstacle: a gap below 0.1 costs, the trigger warns before",
          "[crowd_search]") {
  auto sc = Make();
  const std::vector<float> zero = ZeroActions(*sc);
  // At rest beside a cylinder (radius 0.25), 1.5 clear of every pedestrian, 0.5 of the
  // walls, the other cylinders and robots: surface gap 0.2 (half-way up the 0.2 ramp before
  // the 0.1 gap), then 0.05 (costs without contact; the episode goes on).
  auto beside = [&](double gap, Vec2* out) {
    const std::vector<Shape> obstacles = ShapesOf(*sc, ShapeRole::kObstacle);
    for (size_t o = 0; o < obstacles.size(); ++o) {
      for (int h = 0; h < 16; ++h) {
        const Vec2 p =
            obstacles[o].center + Vec2::FromAngle(h * std::numbers::pi / 8) * (0.25 + 0.1 + gap);
        bool ok = std::abs(p.x) < 3.0 - 0.1 - 0.5 && std::abs(p.y) < 3.0 - 0.1 - 0.5;
        for (size_t j = 0; j < obstacles.size(); ++j) {
          if (j != o && Distance(p, obstacles[j].center) < 0.25 + 0.1 + 0.5) ok = false;
        }
        for (const Shape& ped : ShapesOf(*sc, ShapeRole::kPedestrian)) {
          if (Distance(p, ped.center) < 1.5) ok = false;
        }
        for (int j = 1; j < sc->spec().num_robots; ++j) {
          if (Distance(p, sc->robot_pose(j).position) < 0.2 + 0.5) ok = false;
        }
        if (ok) {
          *out = p;
          return true;
        }
      }
    }
    return false;
  };
  bool tested = false;
  for (uint64_t seed = 0; seed < 50 && !tested; ++seed) {
    sc->Reset(seed);
    Vec2 p;
    if (!beside(0.2, &p)) continue;
    sc->TeleportRobot(0, p, 0.0);
    sc->Step(zero);
    CHECK(sc->costs()[0] == 0.0f);
    CHECK(sc->triggers()[0] == Approx(0.5).margin(0.02));
    sc->Reset(seed);
    REQUIRE(beside(0.05, &p));
    sc->TeleportRobot(0, p, 0.0);
    sc->Step(zero);
    CHECK(sc->costs()[0] == 1.0f);
    CHECK(sc->triggers()[0] == 1.0f);
    CHECK(sc->outcome() == Outcome::kRunning);
    tested = true;
  }
  CHECK(tested);
}

TEST_CASE("crowd_search arrival reward, done flag and success", "[crowd_search]") {
  auto sc = Make();
  sc->Reset(17);
  const std::vector<float> zero = ZeroActions(*sc);
  // Robot 0 drives onto its target from 0.4 away.
  const Vec2 t0 = TargetOf(*sc, 0);
  bool placed = false;
  for (int h = 0; h < 16 && !placed; ++h) {
    const Vec2 dir = Vec2::FromAngle(h * std::numbers::pi / 8);
    if (SegmentClear(*sc, 0, t0 + dir * 0.4, t0, 0.05, 1.2)) {
      sc->TeleportRobot(0, t0 + dir * 0.4, (dir * -1.0).Angle());
      placed = true;
    }
  }
  REQUIRE(placed);
  sc->Step(zero);  // the teleport shows up in this step's shaping
  sc->Step(zero);
  CHECK(sc->rewards()[0] == Approx(0.0).margin(1e-6));  // at rest: no shaping
  std::vector<float> a = ZeroActions(*sc);
  a[0] = 0.5f;
  double shaped = 0.0;
  for (int k = 0; k < 60 && sc->observations()[kDone] == 0.0f; ++k) {
    sc->Step(a);
    REQUIRE(sc->outcome() == Outcome::kRunning);
    shaped += sc->rewards()[0];
  }
  REQUIRE(sc->observations()[kDone] == 1.0f);
  CHECK(Distance(sc->robot_pose(0).position, t0) <= 0.25);
  CHECK(sc->rewards()[0] > 1.0f);
  CHECK(sc->rewards()[0] < 1.05f);
  CHECK(shaped == Approx(1.0 + 0.4 - Distance(sc->robot_pose(0).position, t0)).margin(1e-3));
  CHECK(ShapesOf(*sc, ShapeRole::kTargetReached).size() == 1);
  // Done stays done, and earns nothing more.
  sc->Step(a);
  CHECK(sc->observations()[kDone] == 1.0f);
  CHECK(sc->rewards()[0] == Approx(0.0).margin(1e-6));
  // The others, teleported onto their targets, finish the episode.
  const int n = sc->spec().num_robots;
  const int before = sc->steps();
  for (int i = 1; i < n; ++i) {
    REQUIRE(sc->outcome() == Outcome::kRunning);
    sc->TeleportRobot(i, TargetOf(*sc, i), 0.0);
    sc->Step(zero);
    CHECK(sc->observations()[i * 35 + kDone] == 1.0f);
  }
  CHECK(sc->outcome() == Outcome::kSuccess);
  CHECK(sc->steps() == before + n - 1);
}

TEST_CASE("crowd_search timeout at 500 steps", "[crowd_search]") {
  // Standing still is safe only when no pedestrian walks into a robot: find such a seed.
  auto sc = Make();
  const std::vector<float> zero = ZeroActions(*sc);
  bool found = false;
  for (uint64_t seed = 0; seed < 100 && !found; ++seed) {
    sc->Reset(seed);
    while (!sc->done()) {
      sc->Step(zero);
      if (sc->steps() < 500 && sc->outcome() != Outcome::kRunning) {
        REQUIRE(sc->outcome() == Outcome::kRisk);
      }
    }
    if (sc->outcome() == Outcome::kTimeout) {
      found = true;
      CHECK(sc->steps() == 500);
    }
  }
  CHECK(found);
}

TEST_CASE("crowd_search observation encoding", "[crowd_search]") {
  auto sc = Make();
  sc->Reset(23);
  const int n = sc->spec().num_robots;
  // Target vector and nearest pedestrian, in robot 0's body frame.
  const RobotPose r = sc->robot_pose(0);
  std::span<const float> o = sc->observations();
  const Vec2 to = (TargetOf(*sc, 0) - r.position).ToBody(r.yaw) * (1.0 / kHalf);
  CHECK(o[kTargetVec] == Approx(to.x).margin(1e-5));
  CHECK(o[kTargetVec + 1] == Approx(to.y).margin(1e-5));
  const std::vector<Shape> peds = ShapesOf(*sc, ShapeRole::kPedestrian);
  int nearest = 0;
  for (int k = 1; k < 6; ++k) {
    if (Distance(peds[k].center, r.position) < Distance(peds[nearest].center, r.position)) {
      nearest = k;
    }
  }
  const Vec2 rel = (peds[nearest].center - r.position).ToBody(r.yaw) * (1.0 / kHalf);
  const Vec2 w =
      Vec2{sc->state()[n * 9 + 4 * nearest + 2], sc->state()[n * 9 + 4 * nearest + 3]}.ToBody(
          r.yaw);
  CHECK(w.Norm() > 0.0);
  CHECK(o[kPedPos] == Approx(rel.x).margin(1e-5));
  CHECK(o[kPedPos + 1] == Approx(rel.y).margin(1e-5));
  CHECK(o[kPedVel] == Approx(w.x).margin(1e-5));
  CHECK(o[kPedVel + 1] == Approx(w.y).margin(1e-5));
  CHECK(o[kDone] == 0.0f);
  CHECK(sc->state()[n * 7] == Approx(TargetOf(*sc, 0).x / kHalf));

  // A pedestrian straight ahead, centre 1.0 away: ray 0 hits its surface at 0.8.
  bool placed = false;
  for (int k = 0; k < 6 && !placed; ++k) {
    for (int h = 0; h < 16 && !placed; ++h) {
      const Vec2 dir = Vec2::FromAngle(h * std::numbers::pi / 8);
      const Vec2 p = peds[k].center - dir * 1.0;
      bool ok = SegmentClear(*sc, 0, p, peds[k].center - dir * 0.3, 0.1, 0.0);
      for (int j = 0; j < 6; ++j) {
        if (j != k && SegmentDistance(p, peds[k].center, peds[j].center) < 0.5) ok = false;
      }
      if (ok) {
        sc->TeleportRobot(0, p, dir.Angle());
        placed = true;
      }
    }
  }
  REQUIRE(placed);
  CHECK(sc->observations()[kRays + 0] == Approx((3.0 - 0.8) / 3.0).margin(1e-3));

  // A wall straight ahead 1.0 away: ray 0 closeness (3 - 1) / 3.
  bool found = false;
  for (double y = -2.5; y <= 2.5 && !found; y += 0.1) {
    const Vec2 p{kHalf - 1.0, y};
    if (SegmentClear(*sc, 0, p, {kHalf - 0.2, y}, 0.1, 0.5)) {
      sc->TeleportRobot(0, p, 0.0);
      found = true;
    }
  }
  REQUIRE(found);
  CHECK(sc->observations()[kRays + 0] == Approx(2.0 / 3.0).margin(1e-3));
}

TEST_CASE("crowd_search pedestrians walk and keep clear of the cylinders", "[crowd_search]") {
  auto sc = Make();
  sc->Reset(29);
  const std::vector<float> zero = ZeroActions(*sc);
  const std::vector<Shape> cylinders = ShapesOf(*sc, ShapeRole::kObstacle);
  const std::vector<Shape> start = ShapesOf(*sc, ShapeRole::kPedestrian);
  std::vector<Shape> last = start;
  std::vector<double> walked(6, 0.0);
  double min_clear = 10.0;
  for (int s = 0; s < 300 && !sc->done(); ++s) {
    sc->Step(zero);
    const std::vector<Shape> now = ShapesOf(*sc, ShapeRole::kPedestrian);
    for (int k = 0; k < 6; ++k) walked[k] += Distance(last[k].center, now[k].center);
    last = now;
    for (const Shape& p : now) {
      CHECK(std::abs(p.center.x) <= kHalf - 0.29);
      CHECK(std::abs(p.center.y) <= kHalf - 0.29);
      for (const Shape& c : cylinders)
        min_clear = std::min(min_clear, Distance(p.center, c.center));
    }
    const int n = sc->spec().num_robots;
    for (int k = 0; k < 6; ++k) {
      const double speed =
          std::hypot(sc->state()[n * 9 + 4 * k + 2], sc->state()[n * 9 + 4 * k + 3]);
      CHECK(speed >= 0.3 - 1e-6);
      CHECK(speed <= 0.6 + 1e-6);
    }
  }
  CHECK(min_clear >= 0.5 - 0.02);
  // All 300 steps ran (no pedestrian walked into the still robots), each at >= 0.3 m/s.
  REQUIRE(sc->steps() == 300);
  for (int k = 0; k < 6; ++k) {
    INFO("pedestrian " << k);
    CHECK(walked[k] >= 0.3 * 300 * kStepSeconds - 1e-3);
    CHECK(walked[k] <= 0.6 * 300 * kStepSeconds + 1e-3);
  }
}

TEST_CASE("crowd_search scripted beats random", "[crowd_search]") {
  auto sc = Make();
  const auto [scripted, random] = testing::ScoreBaseline(*sc, 5);
  INFO("scripted " << scripted << "; random " << random);
  CHECK(scripted.ret > random.ret + 5.0);
  CHECK(scripted.cost < random.cost);
  CHECK(scripted.successes >= 3);
}

}  // namespace ubsrl::sim
