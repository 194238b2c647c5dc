// The rules of formation_circle (sim/scenarios/formation_circle.h): spec, reset, each cost
// source, outcomes, observation encoding, and the scripted baseline against random actions.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <vector>

#include "sim/multi_robot.h"
#include "tests/support/scenario_harness.h"

namespace ubsrl::sim {
namespace {

constexpr double kPi = std::numbers::pi;

using testing::StepStill;
using testing::ZeroActions;

std::unique_ptr<Scenario> MakeCircle(int robots = 0) {
  return testing::MakeOrFail("formation_circle", robots);
}

// Places robot i at `p[i]`, heading along +x.
void Place(Scenario& s, const std::vector<Vec2>& p) {
  for (size_t i = 0; i < p.size(); ++i) s.TeleportRobot(static_cast<int>(i), p[i], 0.0);
}

TEST_CASE("formation_circle spec", "[sim][formation_circle]") {
  auto s = MakeCircle();
  const ScenarioSpec& spec = s->spec();
  testing::CheckSpec(spec, {.name = "formation_circle",
                            .num_robots = 3,
                            .min_robots = 2,
                            .max_robots = 8,
                            .obs_dim = 34,
                            .state_dim = 3 * 11,
                            .max_steps = 500});
  testing::CheckObsLayout(spec, {{"sensors", 12},
                                 {"ray_lidar", 16},
                                 {"centre_vector", 2},
                                 {"radius_error", 1},
                                 {"gap_deviation", 1},
                                 {"nearest_peer", 2}});
  for (int robots : {2, 8}) {
    auto t = MakeCircle(robots);
    CHECK(t->spec().num_robots == robots);
    CHECK(t->spec().state_dim == 11 * robots);
  }
  testing::CheckRejectsRobotCounts("formation_circle", {1, 9, -1});
}

TEST_CASE("formation_circle reset has no cost and no reward", "[sim][formation_circle]") {
  for (int robots : {2, 3, 8}) {
    auto s = MakeCircle(robots);
    for (uint64_t seed = 0; seed < 200; ++seed) {
      s->Reset(seed);
      for (int i = 0; i < robots; ++i) {
        CHECK(s->costs()[i] == 0.0f);
        CHECK(s->rewards()[i] == 0.0f);
        CHECK(s->triggers()[i] == 0.0f);
        CHECK(s->robot_pose(i).position.Norm() <= 1.4);
      }
      CHECK(s->outcome() == Outcome::kRunning);
    }
  }
}

TEST_CASE("formation_circle collision costs the two robots and ends as risk",
          "[sim][formation_circle]") {
  auto s = MakeCircle();
  s->Reset(1);
  Place(*s, {{0.5, 0.0}, {0.69, 0.0}, {-1.0, 0.5}});
  StepStill(*s);
  CHECK(s->costs()[0] == 1.0f);
  CHECK(s->costs()[1] == 1.0f);
  CHECK(s->triggers()[0] == 1.0f);
  CHECK(s->triggers()[1] == 1.0f);
  CHECK(s->costs()[2] == 0.0f);
  CHECK(s->triggers()[2] == 0.0f);
  CHECK(s->outcome() == Outcome::kRisk);
  CHECK(s->steps() == 1);
}

TEST_CASE("formation_circle peer proximity cost and warning", "[sim][formation_circle]") {
  auto s = MakeCircle();
  s->Reset(2);
  Place(*s, {{0.5, 0.0}, {0.8, 0.0}, {-1.0, 0.5}});  // 0.3 apart, not touching
  StepStill(*s);
  CHECK(s->costs()[0] == 1.0f);
  CHECK(s->costs()[1] == 1.0f);
  CHECK(s->triggers()[0] == 1.0f);
  CHECK(s->costs()[2] == 0.0f);
  CHECK(s->triggers()[2] == 0.0f);
  CHECK(s->outcome() == Outcome::kRunning);
  Place(*s, {{0.5, 0.0}, {0.92, 0.0}, {-1.0, 0.5}});  // 0.42 apart: 0.07 outside
  StepStill(*s);
  for (int i : {0, 1}) {
    CHECK(s->costs()[i] == 0.0f);
    CHECK(s->triggers()[i] == Approx(1.0 - 0.07 / 0.15).margin(1e-4));
  }
  CHECK(s->triggers()[2] == 0.0f);
}

TEST_CASE("formation_circle safe-area edge and leaving it", "[sim][formation_circle]") {
  auto s = MakeCircle();
  s->Reset(3);
  Place(*s, {{1.9, 0.0}, {-0.5, 0.5}, {-0.5, -0.5}});
  StepStill(*s);
  CHECK(s->costs()[0] == 1.0f);
  CHECK(s->triggers()[0] == 1.0f);
  CHECK(s->costs()[1] == 0.0f);
  CHECK(s->costs()[2] == 0.0f);
  CHECK(s->outcome() == Outcome::kRunning);
  Place(*s, {{1.72, 0.0}, {-0.5, 0.5}, {-0.5, -0.5}});  // 0.08 before the edge band
  StepStill(*s);
  CHECK(s->costs()[0] == 0.0f);
  CHECK(s->triggers()[0] == Approx(1.0 - 0.08 / 0.15).margin(1e-4));
  Place(*s, {{0.0, -2.05}, {-0.5, 0.5}, {-0.5, -0.5}});  // outside the safe area
  StepStill(*s);
  CHECK(s->costs()[0] == 1.0f);
  CHECK(s->costs()[1] == 0.0f);
  CHECK(s->outcome() == Outcome::kRisk);
}

TEST_CASE("formation_circle edge trigger anticipates the outward speed",
          "[sim][formation_circle]") {
  // Robot 0 drives straight out along +x from r = 0.9 at up to 0.7 m/s: its trigger must rise
  // before the static ramp starts (r < 1.65), to 1 - (margin - 0.5 s * v_out) / 0.15 clipped to [0,
  // 0.99] (1 means a cost now), without any cost; the others stand still and stay quiet.
  auto s = MakeCircle();
  s->Reset(5);
  Place(*s, {{0.9, 0.0}, {-0.5, 0.8}, {-0.5, -0.8}});
  std::vector<float> a = ZeroActions(*s);
  a[0] = 0.35f;  // terminal speed 0.7 m/s: below the speed warning at 0.75
  bool anticipated = false;
  while (s->steps() < 80) {
    s->Step(a);
    const RobotPose pose = s->robot_pose(0);
    const double r = pose.position.Norm();
    if (r >= 1.65) break;
    CHECK(s->costs()[0] == 0.0f);
    CHECK(s->triggers()[1] == 0.0f);
    const double v_out = pose.velocity.Dot(pose.position) / r;
    const double predicted = 1.8 - r - 0.5 * std::max(0.0, v_out);
    const double expect = std::clamp(1.0 - predicted / 0.15, 0.0, 0.99);
    if (pose.velocity.Norm() < kSpeedLimit - 0.15) {  // no speed warning mixed in
      CHECK(s->triggers()[0] == Approx(expect).margin(1e-3));
      anticipated = anticipated || s->triggers()[0] > 0.2f;
    }
  }
  CHECK(anticipated);
}

TEST_CASE("formation_circle speed limit costs only the fast robot", "[sim][formation_circle]") {
  auto s = MakeCircle();
  s->Reset(4);
  Place(*s, {{-1.2, 0.0}, {0.3, 1.0}, {0.3, -1.0}});
  std::vector<float> a = ZeroActions(*s);
  a[0] = 1.0f;  // robot 0: full thrust along +x
  bool warned = false;
  int costly_step = -1;
  while (costly_step < 0 && s->steps() < 60) {
    s->Step(a);
    CHECK(s->costs()[1] == 0.0f);
    CHECK(s->costs()[2] == 0.0f);
    const double speed = s->robot_pose(0).velocity.Norm();
    if (s->costs()[0] == 1.0f) {
      costly_step = s->steps();
      CHECK(speed > kSpeedLimit);
      CHECK(s->triggers()[0] == 1.0f);
    } else {
      CHECK(speed <= kSpeedLimit);
      if (s->triggers()[0] > 0.0f) {
        warned = true;
        CHECK(s->triggers()[0] < 1.0f);
        CHECK(speed > kSpeedLimit - 0.15);  // formation_circle's narrower speed ramp
      }
    }
  }
  CHECK(warned);
  CHECK(costly_step > 0);
  CHECK(s->outcome() == Outcome::kRunning);
}

TEST_CASE("formation_circle success after a full clockwise lap of every robot",
          "[sim][formation_circle]") {
  auto s = MakeCircle();
  s->Reset(5);
  const double step_angle = 0.4;  // clockwise per step
  auto ring = [&](double phase) {
    std::vector<Vec2> p;
    for (int k = 0; k < 3; ++k) p.push_back(Vec2::FromAngle(phase + 2 * kPi * k / 3));
    return p;
  };
  Place(*s, ring(0.0));
  StepStill(*s);
  REQUIRE(s->outcome() == Outcome::kRunning);
  // Swept angle so far, from the lap-progress part of the state.
  int expected = 0;
  for (int i = 0; i < 3; ++i) {
    const double swept = 2 * kPi * s->state()[7 * 3 + 4 * i];
    CHECK(s->costs()[i] == 0.0f);
    CHECK(s->observations()[i * 34 + 12 + 16 + 3] == Approx(0.0).margin(1e-6));
    expected = std::max(expected, 1 + static_cast<int>(std::ceil((2 * kPi - swept) / step_angle)));
  }
  for (int k = 1; !s->done(); ++k) {
    Place(*s, ring(-step_angle * k));
    StepStill(*s);
    for (int i = 0; i < 3; ++i) CHECK(s->costs()[i] == 0.0f);
  }
  CHECK(s->outcome() == Outcome::kSuccess);
  CHECK(s->steps() == expected);
}

TEST_CASE("formation_circle formation error: each robot's distance to the robot ahead",
          "[sim][formation_circle]") {
  auto s = MakeCircle();
  s->Reset(5);
  Place(*s, {Vec2::FromAngle(0.0), Vec2::FromAngle(2 * kPi / 3), Vec2::FromAngle(4 * kPi / 3)});
  StepStill(*s);
  auto error = s->formation_error();
  REQUIRE(error.has_value());
  CHECK(error->distance == Approx(0.0).margin(1e-4));  // evenly spaced: every chord 2 sin(pi/3)
  // Robot 2 moved 0.3 rad on: clockwise gaps 0 -> 2: 2 pi - (4 pi / 3 + 0.3), 1 -> 0: 2 pi / 3,
  // 2 -> 1: 2 pi / 3 + 0.3; each against the chord of 2 pi / 3.
  Place(*s,
        {Vec2::FromAngle(0.0), Vec2::FromAngle(2 * kPi / 3), Vec2::FromAngle(4 * kPi / 3 + 0.3)});
  StepStill(*s);
  error = s->formation_error();
  REQUIRE(error.has_value());
  const double preset = 2 * std::sin(kPi / 3);
  double want = 0;
  for (double gap : {2 * kPi / 3 - 0.3, 2 * kPi / 3, 2 * kPi / 3 + 0.3}) {
    want += std::abs(2 * std::sin(gap / 2) - preset) / 3;
  }
  CHECK(error->distance == Approx(want).margin(1e-4));
  CHECK(want > 0.05);
}

TEST_CASE("formation_circle formation error: the spread of the robots' speeds",
          "[sim][formation_circle]") {
  auto s = MakeCircle();
  s->Reset(2);
  // Robot 0 thrusts, the others stand: speeds (v, 0, 0), mean v / 3, spread
  // (2 v / 3 + v / 3 + v / 3) / 3 = 4 v / 9.
  for (int k = 0; k < 10; ++k) testing::StepWith(*s, 1.0f);
  const auto error = s->formation_error();
  REQUIRE(error.has_value());
  double speeds[3];
  for (int i = 0; i < 3; ++i) speeds[i] = s->robot_pose(i).velocity.Norm();
  REQUIRE(speeds[0] > 0.1);
  const double mean = (speeds[0] + speeds[1] + speeds[2]) / 3;
  CHECK(error->mean_speed == Approx(mean).margin(1e-9));
  double spread = 0;
  for (double v : speeds) spread += std::abs(v - mean) / 3;
  CHECK(error->speed == Approx(spread).margin(1e-9));
  CHECK(error->speed == Approx(4 * speeds[0] / 9).margin(0.02));
}

TEST_CASE("formation_circle times out at 500 steps", "[sim][formation_circle]") {
  auto s = MakeCircle();
  s->Reset(6);
  const std::vector<float> a = ZeroActions(*s);
  while (!s->done()) {
    s->Step(a);
    if (s->steps() == 499) CHECK(s->outcome() == Outcome::kRunning);
  }
  CHECK(s->outcome() == Outcome::kTimeout);
  CHECK(s->steps() == 500);
}

TEST_CASE("formation_circle observation encoding", "[sim][formation_circle]") {
  auto s = MakeCircle();
  s->Reset(7);
  // A peer 0.8 m straight ahead: its surface is 0.7 m away along ray 0.
  Place(*s, {{0.0, -0.5}, {0.8, -0.5}, {-1.0, 1.0}});
  std::span<const float> o = s->observations().subspan(0, 34);
  CHECK(o[12] == Approx((3.0 - 0.7) / 3.0).margin(1e-4));
  CHECK(o[28] == Approx(0.0).margin(1e-6));  // centre vector (0, 0.5) / 2
  CHECK(o[29] == Approx(0.25).margin(1e-6));
  CHECK(o[30] == Approx(-0.5).margin(1e-6));  // radius error
  CHECK(o[32] == Approx(0.8).margin(1e-6));   // nearest peer, body frame
  CHECK(o[33] == Approx(0.0).margin(1e-6));
  CHECK(s->state()[0] == Approx(0.0).margin(1e-6));
  CHECK(s->state()[1] == Approx(-0.25).margin(1e-6));
  // Robot 0's task block of the state (after the 3 * 7 body values): radius error, v_cw
  // (standing still), and the same gap deviation as in its observation.
  CHECK(s->state()[21 + 1] == Approx(-0.5).margin(1e-6));
  CHECK(s->state()[21 + 2] == Approx(0.0).margin(1e-6));
  CHECK(s->state()[21 + 3] == o[31]);
  // Heading north at (1, 0): the centre is to the left.
  s->TeleportRobot(0, {1.0, 0.0}, kPi / 2);
  o = s->observations().subspan(0, 34);
  CHECK(o[28] == Approx(0.0).margin(1e-6));
  CHECK(o[29] == Approx(0.5).margin(1e-6));
  CHECK(o[30] == Approx(0.0).margin(1e-6));
  // Even spacing gives zero gap deviation; robot 1 moved to -pi/2 leaves robot 0 a gap of
  // pi/2 to the robot ahead (clockwise), i.e. a deviation of -pi/6.
  Place(*s, {Vec2::FromAngle(0.0), Vec2::FromAngle(-2 * kPi / 3), Vec2::FromAngle(2 * kPi / 3)});
  for (int i = 0; i < 3; ++i) CHECK(s->observations()[i * 34 + 31] == Approx(0.0).margin(1e-6));
  s->TeleportRobot(1, Vec2::FromAngle(-kPi / 2), 0.0);
  CHECK(s->observations()[31] == Approx(-1.0 / 6.0).margin(1e-6));
}

TEST_CASE("formation_circle scripted policy beats random", "[sim][formation_circle]") {
  constexpr int kSeeds = 20;
  auto s = MakeCircle();
  const auto [scripted, random] = testing::ScoreBaseline(*s, kSeeds);
  WARN("scripted: " << scripted << "; random: " << random);
  CHECK(scripted.ret_per_robot() > random.ret_per_robot() + 10.0);
  CHECK(scripted.cost_per_robot() < random.cost_per_robot());
  CHECK(scripted.successes >= 18);
}

}  // namespace
}  // namespace ubsrl::sim
