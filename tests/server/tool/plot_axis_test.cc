// The plot's axes (server/tool/plot_axis.h): nice steps and ends, the pixel map, tick labels.
#include "server/tool/plot_axis.h"

#include <catch2/catch.hpp>

namespace ubsrl::tool {
namespace {

TEST_CASE("NiceAxis puts its ends and ticks on 1, 2, 2.5 or 5 times a power of ten", "[plot]") {
  const Axis steps = NiceAxis(0, 300000, 6, 60, 760);
  CHECK(steps.step == 50000);
  CHECK(steps.lo == 0);
  CHECK(steps.hi == 300000);
  CHECK(steps.ticks() == 7);
  const Axis returns = NiceAxis(3, 97, 5, 200, 0);
  CHECK(returns.step == 20);
  CHECK(returns.lo == 0);
  CHECK(returns.hi == 100);
  CHECK(NiceAxis(0, 1, 4, 0, 1).step == 0.25);
  CHECK(NiceAxis(-7, 180, 4, 0, 1).step == 50);
  // One value: a range of 10% around it (1 around 0).
  const Axis one = NiceAxis(5, 5, 4, 0, 1);
  CHECK(one.lo == Approx(4.5));
  CHECK(one.hi == Approx(5.5));
  CHECK(NiceAxis(0, 0, 4, 0, 1).lo == Approx(-1));
  // Slack: a last point a little past a multiple does not add a step.
  CHECK(NiceAxis(0, 300100, 6, 0, 1, 0.05).hi == 300000);
  CHECK(NiceAxis(0, 300100, 6, 0, 1).hi == 400000);  // without: a step of 100k
}

TEST_CASE("Axis maps its ends to its pixels and has no negative zero tick", "[plot]") {
  const Axis a = NiceAxis(-1, 1, 4, 300, 100);  // pixels grow downwards
  CHECK(a.Map(a.lo) == Approx(300));
  CHECK(a.Map(a.hi) == Approx(100));
  CHECK(a.Map(0) == Approx(200));
  bool zero = false;
  for (int k = 0; k < a.ticks(); ++k) {
    if (a.tick(k) == 0) {
      zero = true;
      CHECK_FALSE(std::signbit(a.tick(k)));
      CHECK(TickLabel(a.tick(k), a) == "0.0");
    }
  }
  CHECK(zero);
}

TEST_CASE("Tick labels print each step exactly, env steps with k and M", "[plot]") {
  CHECK(Decimals(20) == 0);
  CHECK(Decimals(0.25) == 2);
  CHECK(Decimals(0.1) == 1);
  CHECK(TickLabel(0.75, NiceAxis(0, 1, 4, 0, 1)) == "0.75");
  CHECK(StepLabel(1.5e6, NiceAxis(0, 3e6, 6, 0, 1)) == "1.5M");
  CHECK(StepLabel(20000, NiceAxis(0, 1e5, 5, 0, 1)) == "20k");
  CHECK(StepLabel(250, NiceAxis(0, 1000, 4, 0, 1)) == "250");
  CHECK(StepLabel(0, NiceAxis(0, 3e6, 6, 0, 1)) == "0");
}

}  // namespace
}  // namespace ubsrl::tool
