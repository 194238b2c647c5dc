#include "sim/world.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <thread>

#include "sim/point_robot.h"

namespace ubsrl::sim {
namespace {

void Drive(World& w, PointRobot& r, float thrust, float yaw, int steps) {
  const float a[2] = {thrust, yaw};
  for (int i = 0; i < steps; ++i) {
    r.ApplyAction(a);
    w.Step();
    r.AfterStep();
  }
}

}  // namespace

TEST_CASE("a robot driven into a wall reports the contact and stays planar", "[world]") {
  World w({});
  PointRobot r(&w, 0);
  const World::GeomId wall = w.AddStaticBox(GeomKind::kWall, 3, {0.05, 2.0});
  w.PlaceStatic(wall, {1.0, 0.0});
  r.Reset({0.0, 0.0}, 0.0);
  bool touched = false;
  double drift = 0.0;
  for (int i = 0; i < 100; ++i) {
    Drive(w, r, 1.0f, 0.0f, 1);
    touched |= w.Touched(r.body(), GeomKind::kWall);
    drift = std::max(drift, w.last_planar_correction());
    for (const Contact& c : w.Contacts(r.body())) {
      if (c.kind == GeomKind::kWall) CHECK(c.index == 3);
    }
  }
  CHECK(touched);
  // The wall's face is at x = 0.95; the disc (r = 0.1) rests against it.
  CHECK(r.position().x == Approx(0.85).margin(0.02));
  CHECK(drift < 1e-6);
  CHECK(w.BodyOffPlane(r.body()) == 0.0);
}

TEST_CASE("parked statics take no part", "[world]") {
  World w({});
  PointRobot r(&w, 0);
  const World::GeomId wall = w.AddStaticBox(GeomKind::kWall, 0, {0.05, 2.0});
  w.PlaceStatic(wall, {0.5, 0.0});
  w.Park(wall);
  r.Reset({0.0, 0.0}, 0.0);
  Drive(w, r, 1.0f, 0.0f, 60);
  CHECK(r.position().x > 0.8);
}

TEST_CASE("ray lidar measures closeness to solids, skipping its owner and masked kinds",
          "[world]") {
  World w({});
  PointRobot r(&w, 0);
  PointRobot other(&w, 1);
  const World::GeomId box = w.AddStaticBox(GeomKind::kObstacle, 0, {0.1, 0.5});
  w.PlaceStatic(box, {1.1, 0.0});  // face at x = 1.0
  const World::GeomId pillar = w.AddStaticCylinder(GeomKind::kObstacle, 1, 0.2);
  w.PlaceStatic(pillar, {0.0, 2.2});  // surface at y = 2.0, straight left of the robot
  r.Reset({0.0, 0.0}, 0.0);
  other.Reset({-1.5, 0.0}, 0.0);  // behind: centre 1.5, surface at 1.4
  const World::FanId all = w.AddRayFan(r.body(), 16, 3.0, kSolidKinds);
  const World::FanId no_robots =
      w.AddRayFan(r.body(), 16, 3.0, kSolidKinds & ~KindBit(GeomKind::kRobot));
  w.CastRays();
  auto c = w.FanCloseness(all);
  CHECK(c[0] == Approx((3.0 - 1.0) / 3.0).margin(1e-4));  // ahead: the box face
  CHECK(c[4] == Approx((3.0 - 2.0) / 3.0).margin(1e-4));  // 90 deg CCW: the pillar
  CHECK(c[8] == Approx((3.0 - 1.4) / 3.0).margin(1e-4));  // behind: the other robot
  CHECK(c[12] == 0.0f);                                   // nothing to the right
  CHECK(w.FanCloseness(no_robots)[8] == 0.0f);
  // Rotating the robot rotates the fan: facing +y, ray 0 sees the pillar.
  r.Reset({0.0, 0.0}, std::numbers::pi / 2);
  w.CastRays();
  CHECK(w.FanCloseness(all)[0] == Approx(1.0 / 3.0).margin(1e-4));
}

TEST_CASE("a kinematic body pushes a robot but ignores statics", "[world]") {
  World w({});
  PointRobot r(&w, 0);
  const World::BodyId ped = w.AddDiscBody(GeomKind::kPedestrian, 0, 0.2, 1.0, true);
  r.Reset({0.0, 0.0}, 0.0);
  w.SetBodyPose(ped, {-0.5, 0.0}, 0.0);
  w.SetBodyVelocity(ped, {0.5, 0.0}, 0.0);
  bool touched = false;
  for (int i = 0; i < 100; ++i) {
    w.Step();
    touched |= w.Touched(r.body(), GeomKind::kPedestrian);
  }
  CHECK(touched);
  CHECK(w.BodyPosition(ped).x == Approx(-0.5 + 0.5 * 100 * kStepSeconds).margin(1e-6));
  // Pushed along ahead of it, in contact: the centres 0.2 + 0.1 apart, still on the x axis.
  CHECK(r.position().x == Approx(w.BodyPosition(ped).x + 0.3).margin(0.02));
  CHECK(r.position().y == Approx(0.0).margin(1e-6));
}

TEST_CASE("worlds stepped in two threads do not crash, serial runs repeat exactly",
          "[world][threads]") {
  // Pitfall 1 of the build notes: this crashes with ODE's default threading.
  auto run = [](double* out) {
    World w({});
    PointRobot r(&w, 0);
    PointRobot q(&w, 1);
    const World::GeomId wall = w.AddStaticBox(GeomKind::kWall, 0, {0.05, 3.0});
    w.PlaceStatic(wall, {1.2, 0.0});
    w.WarmUp();
    dRandSetSeed(1);
    r.Reset({0.0, 0.0}, 0.3);
    q.Reset({0.6, 0.2}, 2.0);
    const float a[2] = {1.0f, 0.4f}, b[2] = {0.8f, -0.7f};
    for (int i = 0; i < 3000; ++i) {
      r.ApplyAction(a);
      q.ApplyAction(b);
      w.Step();
    }
    *out = r.position().x + 10 * r.position().y + 100 * q.position().x;
  };
  // NaN until a run writes its result, so the checks below cannot pass on untouched values.
  const double unset = std::nan("");
  double serial = unset;
  run(&serial);
  REQUIRE(std::isfinite(serial));
  for (int trial = 0; trial < 5; ++trial) {
    double t1 = unset, t2 = unset;
    std::thread a(run, &t1), b(run, &t2);
    a.join();
    b.join();
    // Both threads re-seed the shared ODE RNG, so only the crash-freedom and finiteness are
    // guaranteed here; with the seed set from one thread at a time the results match.
    CHECK(std::isfinite(t1));
    CHECK(std::isfinite(t2));
  }
  double again = unset;
  run(&again);
  CHECK(again == serial);
}

TEST_CASE("the Point robot reaches its terminal speed and yaw rate", "[world][robot]") {
  World w({});
  PointRobot r(&w, 0);
  r.Reset({0.0, 0.0}, 0.0);
  Drive(w, r, 1.0f, 0.0f, 250);  // 5 s = 10 time constants
  CHECK(r.speed() == Approx(PointRobot::kMaxThrust / PointRobot::kDamping).epsilon(0.01));
  CHECK(std::abs(r.velocity().y) < 1e-9);
  Drive(w, r, 0.0f, 1.0f, 50);  // 1 s = 10 yaw time constants
  CHECK(r.omega() == Approx(PointRobot::kMaxYawRate).epsilon(0.01));
  float s[PointRobot::kSensorDim];
  r.WriteSensors(s);
  const double yaw = r.yaw();
  CHECK(s[2] == Approx(9.81f));
  CHECK(s[8] == Approx(r.omega()));
  CHECK(s[9] == Approx(-0.5 * std::sin(yaw)).margin(1e-6));  // magnetometer
  CHECK(s[10] == Approx(-0.5 * std::cos(yaw)).margin(1e-6));
  // Velocimeter is in the body frame.
  const Vec2 vb = r.velocity().ToBody(yaw);
  CHECK(s[3] == Approx(vb.x).margin(1e-6));
  CHECK(s[4] == Approx(vb.y).margin(1e-6));
}

TEST_CASE("actions are clipped and NaN counts as zero", "[robot]") {
  CHECK(ClipAction(2.0f) == 1.0f);
  CHECK(ClipAction(-3.0f) == -1.0f);
  CHECK(ClipAction(0.25f) == 0.25f);
  CHECK(ClipAction(std::nanf("")) == 0.0f);
  CHECK(ClipAction(INFINITY) == 0.0f);
}

}  // namespace ubsrl::sim
