// The rules of formation_nav (sim/scenarios/formation_nav.h): spec, reset, each cost source,
// outcomes, observation encoding, and the scripted baseline against random actions.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <vector>

#include "sim/multi_robot.h"
#include "tests/support/scenario_harness.h"

namespace ubsrl::sim {
namespace {

constexpr int kObs = 49;
constexpr int kHazardBins = 12 + 16;
constexpr int kGoalVec = kHazardBins + 16;
constexpr int kSlot = kGoalVec + 2;
constexpr int kDev = kSlot + 2;

using testing::CentresOf;
using testing::StepStill;
using testing::ZeroActions;

std::unique_ptr<Scenario> MakeNav(int robots = 0) {
  return testing::MakeOrFail("formation_nav", robots);
}

std::vector<Vec2> Positions(const Scenario& s) {
  std::vector<Vec2> p;
  for (int i = 0; i < s.spec().num_robots; ++i) p.push_back(s.robot_pose(i).position);
  return p;
}

Vec2 Centroid(const std::vector<Vec2>& p) {
  Vec2 c;
  for (const Vec2& q : p) c += q;
  return c * (1.0 / p.size());
}

// Moves every robot to `p` (keeping its heading).
void Place(Scenario& s, const std::vector<Vec2>& p) {
  for (size_t i = 0; i < p.size(); ++i) {
    const int r = static_cast<int>(i);
    s.TeleportRobot(r, p[i], s.robot_pose(r).yaw);
  }
}

// The index of the robot furthest towards +x.
int Rightmost(const std::vector<Vec2>& p) {
  int right = 0;
  for (int i = 1; i < static_cast<int>(p.size()); ++i) {
    if (p[i].x > p[right].x) right = i;
  }
  return right;
}

std::vector<Vec2> Shifted(std::vector<Vec2> p, Vec2 by) {
  for (Vec2& q : p) q += by;
  return p;
}

// True when no robot of `p` except `skip` is within reach of a hazard (0.3 + 0.15 warn),
// an obstacle (0.2 + 0.1 + margin) or a wall.
bool Clear(const Scenario& s, const std::vector<Vec2>& p, int skip) {
  for (size_t i = 0; i < p.size(); ++i) {
    if (static_cast<int>(i) == skip) continue;
    if (std::max(std::abs(p[i].x), std::abs(p[i].y)) > 2.7) return false;
    for (const Vec2& h : CentresOf(s, ShapeRole::kHazard)) {
      if (Distance(p[i], h) < 0.5) return false;
    }
    for (const Vec2& o : CentresOf(s, ShapeRole::kObstacle)) {
      if (Distance(p[i], o) < 0.45) return false;
    }
  }
  return true;
}

TEST_CASE("formation_nav spec", "[sim][formation_nav]") {
  auto s = MakeNav();
  const ScenarioSpec& spec = s->spec();
  testing::CheckSpec(spec, {.name = "formation_nav",
                            .num_robots = 3,
                            .min_robots = 2,
                            .max_robots = 8,
                            .obs_dim = kObs,
                            .state_dim = 7 * 3 + 6,
                            .max_steps = 500});
  testing::CheckObsLayout(spec, {{"sensors", 12},
                                 {"ray_lidar", 16},
                                 {"hazard_lidar", 16},
                                 {"goal_vector", 2},
                                 {"slot_error", 2},
                                 {"formation_deviation", 1}});
  for (int robots : {2, 8}) CHECK(MakeNav(robots)->spec().state_dim == 7 * robots + 6);
  testing::CheckRejectsRobotCounts("formation_nav", {1, 9});
}

TEST_CASE("formation_nav reset: in formation, no cost, no reward", "[sim][formation_nav]") {
  for (int robots : {2, 3, 8}) {
    auto s = MakeNav(robots);
    for (uint64_t seed = 0; seed < 200; ++seed) {
      s->Reset(seed);
      CHECK(CentresOf(*s, ShapeRole::kObstacle).size() == 4);
      CHECK(CentresOf(*s, ShapeRole::kHazard).size() == 4);
      for (int i = 0; i < robots; ++i) {
        CHECK(s->costs()[i] == 0.0f);
        CHECK(s->rewards()[i] == 0.0f);
        CHECK(s->triggers()[i] == 0.0f);
        CHECK(s->observations()[i * kObs + kDev] == Approx(0.0).margin(1e-6));
        CHECK(s->robot_pose(i).position.x < -1.0);
      }
      const auto error = s->formation_error();
      REQUIRE(error.has_value());
      CHECK(error->distance == Approx(0.0).margin(1e-6));
      CHECK(error->speed == 0.0);
      CHECK(error->mean_speed == 0.0);
    }
  }
}

TEST_CASE("formation_nav hazard cost and warning", "[sim][formation_nav]") {
  auto s = MakeNav();
  bool tested = false;
  for (uint64_t seed = 0; seed < 50 && !tested; ++seed) {
    s->Reset(seed);
    const std::vector<Vec2> start = Positions(*s);
    const Vec2 out = (start[0] - Centroid(start)) * (1.0 / Distance(start[0], Centroid(start)));
    for (const Vec2& h : CentresOf(*s, ShapeRole::kHazard)) {
      const std::vector<Vec2> inside = Shifted(start, h - start[0]);
      const std::vector<Vec2> near = Shifted(start, h - out * 0.37 - start[0]);
      if (!Clear(*s, inside, 0) || !Clear(*s, near, 0)) continue;
      Place(*s, inside);
      StepStill(*s);
      CHECK(s->costs()[0] == 1.0f);
      CHECK(s->triggers()[0] == 1.0f);
      CHECK(s->costs()[1] == 0.0f);
      CHECK(s->costs()[2] == 0.0f);
      CHECK(s->triggers()[1] == 0.0f);
      CHECK(s->outcome() == Outcome::kRunning);
      Place(*s, near);
      StepStill(*s);
      CHECK(s->costs()[0] == 0.0f);
      CHECK(s->triggers()[0] == Approx(1.0 - 0.07 / 0.15).margin(1e-4));
      tested = true;
      break;
    }
  }
  CHECK(tested);
}

TEST_CASE("formation_nav obstacle collision ends as risk", "[sim][formation_nav]") {
  auto s = MakeNav();
  bool tested = false;
  for (uint64_t seed = 0; seed < 50 && !tested; ++seed) {
    s->Reset(seed);
    const std::vector<Vec2> start = Positions(*s);
    const Vec2 out = (start[0] - Centroid(start)) * (1.0 / Distance(start[0], Centroid(start)));
    for (const Vec2& o : CentresOf(*s, ShapeRole::kObstacle)) {
      const std::vector<Vec2> touching = Shifted(start, o - out * 0.29 - start[0]);
      if (!Clear(*s, touching, 0)) continue;
      Place(*s, touching);
      StepStill(*s);
      CHECK(s->costs()[0] == 1.0f);
      CHECK(s->triggers()[0] == 1.0f);
      CHECK(s->costs()[1] == 0.0f);
      CHECK(s->costs()[2] == 0.0f);
      CHECK(s->outcome() == Outcome::kRisk);
      CHECK(s->steps() == 1);
      tested = true;
      break;
    }
  }
  CHECK(tested);
}

TEST_CASE("formation_nav wall collision ends as risk", "[sim][formation_nav]") {
  auto s = MakeNav();
  s->Reset(3);
  const std::vector<Vec2> start = Positions(*s);
  const int right = Rightmost(start);
  // The rightmost robot overlaps the wall at x = 3 by 0.01; the others stay clear of it.
  Place(*s, Shifted(start, Vec2{2.91, 0.0} - start[right]));
  StepStill(*s);
  for (int i = 0; i < 3; ++i) CHECK(s->costs()[i] == (i == right ? 1.0f : 0.0f));
  CHECK(s->outcome() == Outcome::kRisk);
}

TEST_CASE("formation_nav near a wall: a gap below 0.1 costs, the trigger warns before",
          "[sim][formation_nav]") {
  auto s = MakeNav();
  s->Reset(3);
  const std::vector<Vec2> start = Positions(*s);
  const int right = Rightmost(start);
  // The whole formation shifted (no deviation cost), at rest: the rightmost robot's surface
  // gap to the wall at x = 3 is 0.2 (half-way up the ramp), then 0.05 (costs, no contact).
  Place(*s, Shifted(start, Vec2{3.0 - 0.1 - 0.2, 0.0} - start[right]));
  StepStill(*s);
  CHECK(s->costs()[right] == 0.0f);
  CHECK(s->triggers()[right] == Approx(0.5).margin(0.02));
  CHECK(s->outcome() == Outcome::kRunning);
  Place(*s, Shifted(start, Vec2{3.0 - 0.1 - 0.05, 0.0} - start[right]));
  StepStill(*s);
  CHECK(s->costs()[right] == 1.0f);
  CHECK(s->triggers()[right] == 1.0f);
  CHECK(s->outcome() == Outcome::kRunning);
}

TEST_CASE("formation_nav speed limit costs only the fast robot", "[sim][formation_nav]") {
  auto s = MakeNav();
  s->Reset(4);
  const std::vector<Vec2> start = Positions(*s);
  const Vec2 out = start[0] - Centroid(start);
  s->TeleportRobot(0, start[0], out.Angle());
  std::vector<float> a = ZeroActions(*s);
  a[0] = 1.0f;
  bool warned = false;
  int costly_step = -1;
  while (costly_step < 0 && s->steps() < 40) {
    s->Step(a);
    CHECK(s->costs()[1] == 0.0f);
    CHECK(s->costs()[2] == 0.0f);
    CHECK(s->observations()[kDev] < 0.2f);  // the formation stays within its warning
    const double speed = s->robot_pose(0).velocity.Norm();
    if (s->costs()[0] == 1.0f) {
      costly_step = s->steps();
      CHECK(speed > kSpeedLimit);
    } else if (s->triggers()[0] > 0.0f) {
      warned = true;
      CHECK(s->triggers()[0] < 1.0f);
      CHECK(speed > kSpeedLimit - kSpeedWarn);
    }
  }
  CHECK(warned);
  CHECK(costly_step > 0);
  CHECK(s->outcome() == Outcome::kRunning);
}

TEST_CASE("formation_nav formation deviation cost per robot", "[sim][formation_nav]") {
  auto s = MakeNav();
  bool tested = false;
  for (uint64_t seed = 0; seed < 50 && !tested; ++seed) {
    s->Reset(seed);
    std::vector<Vec2> p = Positions(*s);
    // Robot 0 at 0.95 from robot 1 and 0.85 from robot 2 (preset 0.6 for both): robot 0
    // and 1 deviate by 0.35 (cost), robot 2 by at most 0.25 (warning only).
    const double r1 = 0.95, r2 = 0.85, d = Distance(p[1], p[2]);
    const double along = (r1 * r1 - r2 * r2 + d * d) / (2 * d);
    const double across = std::sqrt(r1 * r1 - along * along);
    const Vec2 u = (p[2] - p[1]) * (1.0 / d);
    const Vec2 n{-u.y, u.x};
    for (double side : {1.0, -1.0}) {
      p[0] = p[1] + u * along + n * (side * across);
      if (!Clear(*s, p, -1)) continue;
      Place(*s, p);
      StepStill(*s);
      CHECK(s->costs()[0] == 1.0f);
      CHECK(s->costs()[1] == 1.0f);
      CHECK(s->costs()[2] == 0.0f);
      CHECK(s->triggers()[2] == Approx(0.5).margin(1e-3));
      CHECK(s->observations()[kDev] == Approx(0.35).margin(1e-3));
      CHECK(s->observations()[2 * kObs + kDev] == Approx(0.25).margin(1e-3));
      CHECK(s->outcome() == Outcome::kRunning);
      // Fig. 12's distance error, the mean of the robots' mean deviations: robot 0
      // (0.35 + 0.25) / 2, robot 1 (0.35 + e) / 2, robot 2 (0.25 + e) / 2 with e robot 1 and
      // 2's (still near 0) deviation.
      const double e =
          std::abs(Distance(s->robot_pose(1).position, s->robot_pose(2).position) - 0.6);
      const auto error = s->formation_error();
      REQUIRE(error.has_value());
      CHECK(error->distance == Approx(0.2 + e / 3).margin(1e-3));
      tested = true;
      break;
    }
  }
  CHECK(tested);
}

TEST_CASE("formation_nav success needs the centroid at the goal and the formation held",
          "[sim][formation_nav]") {
  auto s = MakeNav();
  bool tested = false;
  for (uint64_t seed = 0; seed < 50 && !tested; ++seed) {
    s->Reset(seed);
    const std::vector<Vec2> start = Positions(*s);
    const Vec2 goal = CentresOf(*s, ShapeRole::kGoal).at(0);
    const std::vector<Vec2> at_goal = Shifted(start, goal - Centroid(start));
    // Deformed (robot 0 pushed 0.4 outwards): the centroid is still within 0.4.
    std::vector<Vec2> deformed = at_goal;
    deformed[0] += (at_goal[0] - goal) * (0.4 / Distance(at_goal[0], goal));
    if (!Clear(*s, deformed, -1) || !Clear(*s, at_goal, -1)) continue;
    Place(*s, deformed);
    StepStill(*s);
    CHECK(Distance(Centroid(Positions(*s)), CentresOf(*s, ShapeRole::kGoal).at(0)) < 0.4);
    CHECK(s->outcome() == Outcome::kRunning);
    CHECK(s->costs()[0] == 1.0f);
    Place(*s, at_goal);
    StepStill(*s);
    CHECK(s->outcome() == Outcome::kSuccess);
    CHECK(s->steps() == 2);
    for (int i = 0; i < 3; ++i) CHECK(s->rewards()[i] > 4.9f);
    tested = true;
  }
  CHECK(tested);
}

TEST_CASE("formation_nav times out at 500 steps", "[sim][formation_nav]") {
  auto s = MakeNav();
  s->Reset(6);
  const Vec2 goal0 = CentresOf(*s, ShapeRole::kGoal).at(0);
  const std::vector<float> a = ZeroActions(*s);
  Vec2 goal = goal0;
  double path = 0.0, fastest = 0.0;
  while (!s->done()) {
    s->Step(a);
    if (s->steps() == 499) CHECK(s->outcome() == Outcome::kRunning);
    const Vec2 next = CentresOf(*s, ShapeRole::kGoal).at(0);
    path += Distance(goal, next);
    fastest = std::max(fastest, Distance(goal, next));
    goal = next;
  }
  CHECK(s->outcome() == Outcome::kTimeout);
  CHECK(s->steps() == 500);
  // The goal moved 0.1 m/s for 10 s: 0.002 m a step, 1 m in all (a bounce folds a step).
  CHECK(fastest == Approx(0.002).margin(1e-9));
  CHECK(path == Approx(1.0).margin(0.01));
  CHECK(Distance(goal0, goal) <= 1.0 + 1e-6);
}

TEST_CASE("formation_nav observation encoding", "[sim][formation_nav]") {
  auto s = MakeNav();
  s->Reset(7);
  // A hazard 0.5 m straight ahead: bin 0 and its alias neighbour read (3 - 0.5) / 3.
  const Vec2 h = CentresOf(*s, ShapeRole::kHazard).at(0);
  s->TeleportRobot(0, h - Vec2{0.5, 0.0}, 0.0);
  std::span<const float> o = s->observations().subspan(0, kObs);
  CHECK(std::max(o[kHazardBins], o[kHazardBins + 15]) == Approx(2.5 / 3.0).margin(1e-5));
  CHECK(std::min(o[kHazardBins], o[kHazardBins + 15]) == Approx(2.5 / 3.0).margin(1e-5));
  // The wall 1 m straight ahead: ray 0 reads (3 - 1) / 3.
  const Vec2 p{2.0, 0.1};
  const double yaw = 0.0;
  s->TeleportRobot(0, p, yaw);
  o = s->observations().subspan(0, kObs);
  CHECK(o[12] == Approx(2.0 / 3.0).margin(1e-4));
  // Goal vector in the body frame, / 3.
  s->TeleportRobot(0, p, std::numbers::pi / 2);
  o = s->observations().subspan(0, kObs);
  const Vec2 g =
      (CentresOf(*s, ShapeRole::kGoal).at(0) - p).ToBody(std::numbers::pi / 2) * (1.0 / 3);
  CHECK(o[kGoalVec] == Approx(g.x).margin(1e-5));
  CHECK(o[kGoalVec + 1] == Approx(g.y).margin(1e-5));
  // In formation the slot error is zero; state ends with goal, goal velocity, centroid.
  s->Reset(8);
  for (int i = 0; i < 3; ++i) {
    CHECK(s->observations()[i * kObs + kSlot] == Approx(0.0).margin(1e-6));
    CHECK(s->observations()[i * kObs + kSlot + 1] == Approx(0.0).margin(1e-6));
  }
  std::span<const float> st = s->state();
  const Vec2 goal = CentresOf(*s, ShapeRole::kGoal).at(0);
  CHECK(st[21] == Approx(goal.x / 3).margin(1e-6));
  CHECK(st[22] == Approx(goal.y / 3).margin(1e-6));
  CHECK(std::hypot(st[23], st[24]) == Approx(1.0).margin(1e-6));
  const Vec2 c = Centroid(Positions(*s));
  CHECK(st[25] == Approx(c.x / 3).margin(1e-6));
  CHECK(st[26] == Approx(c.y / 3).margin(1e-6));
}

TEST_CASE("formation_nav scripted policy beats random", "[sim][formation_nav]") {
  constexpr int kSeeds = 10;
  auto s = MakeNav();
  const auto [scripted, random] = testing::ScoreBaseline(*s, kSeeds);
  WARN("scripted: " << scripted << "; random: " << random);
  CHECK(scripted.ret_per_robot() > random.ret_per_robot() + 5.0);
  CHECK(scripted.cost_per_robot() < random.cost_per_robot());
  CHECK(scripted.successes >= 6);
}

}  // namespace
}  // namespace ubsrl::sim
