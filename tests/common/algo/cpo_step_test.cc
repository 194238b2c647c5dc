// CPO's step (cpo_step.h) with F = I, where x = g and y = b and the trust-region problem
//   max g.d  s.t.  |d|^2 / 2 <= delta,  c + b.d <= 0
// has closed-form answers to compare with.
#include "common/algo/cpo_step.h"

#include <catch2/catch.hpp>
#include <cmath>

namespace ubsrl::algo {
namespace {

struct Vec2 {
  double a, b;
};

// The step d = x_coef x + y_coef y for F = I.
Vec2 StepFor(Vec2 g, Vec2 b, double c, double delta) {
  const CpoStep s = SolveCpoStep({.q = g.a * g.a + g.b * g.b,
                                  .r = g.a * b.a + g.b * b.b,
                                  .s = b.a * b.a + b.b * b.b,
                                  .c = c,
                                  .delta = delta,
                                  .cost_gradient_vanishes = b.a * b.a + b.b * b.b <= 1e-8});
  return {s.x_coef * g.a + s.y_coef * b.a, s.x_coef * g.b + s.y_coef * b.b};
}

int CaseOf(Vec2 g, Vec2 b, double c, double delta) {
  return SolveCpoStep({.q = g.a * g.a + g.b * g.b,
                       .r = g.a * b.a + g.b * b.b,
                       .s = b.a * b.a + b.b * b.b,
                       .c = c,
                       .delta = delta,
                       .cost_gradient_vanishes = b.a * b.a + b.b * b.b <= 1e-8})
      .optim_case;
}

TEST_CASE("CPO: an infeasible start with a feasible part of the trust region (case 1)") {
  // max d1 s.t. |d|^2 <= 2, d2 <= -0.5  ->  d = (sqrt(1.75), -0.5).
  CHECK(CaseOf({1, 0}, {0, 1}, 0.5, 1.0) == 1);
  const Vec2 d = StepFor({1, 0}, {0, 1}, 0.5, 1.0);
  CHECK(d.a == Approx(std::sqrt(1.75)).epsilon(1e-6));
  CHECK(d.b == Approx(-0.5).epsilon(1e-6));
}

TEST_CASE("CPO: reward and cost gradients aligned, the constraint binding (case 1, r > 0)") {
  // max d1 + d2 s.t. |d|^2 <= 1, 0.2 + d1 <= 0  ->  d = (-0.2, sqrt(0.96)).
  CHECK(CaseOf({1, 1}, {1, 0}, 0.2, 0.5) == 1);
  const Vec2 d = StepFor({1, 1}, {1, 0}, 0.2, 0.5);
  CHECK(d.a == Approx(-0.2).epsilon(1e-6));
  CHECK(d.b == Approx(std::sqrt(0.96)).epsilon(1e-6));
}

TEST_CASE("CPO: a feasible start whose trust-region step would cross the limit (case 2)") {
  // max d1 + d2 s.t. |d|^2 <= 1, -0.3 + d1 <= 0  ->  d = (0.3, sqrt(0.91)).
  CHECK(CaseOf({1, 1}, {1, 0}, -0.3, 0.5) == 2);
  const Vec2 d = StepFor({1, 1}, {1, 0}, -0.3, 0.5);
  CHECK(d.a == Approx(0.3).epsilon(1e-6));
  CHECK(d.b == Approx(std::sqrt(0.91)).epsilon(1e-6));
}

TEST_CASE("CPO: the whole trust region feasible is a TRPO step (cases 3 and 4)") {
  // max d1 s.t. |d|^2 <= 2, -2 + d2 <= 0: the constraint cannot bind -> d = (sqrt(2), 0).
  CHECK(CaseOf({1, 0}, {0, 1}, -2.0, 1.0) == 3);
  Vec2 d = StepFor({1, 0}, {0, 1}, -2.0, 1.0);
  CHECK(d.a == Approx(std::sqrt(2.0)).epsilon(1e-6));
  CHECK(d.b == Approx(0.0).margin(1e-9));
  // No cost gradient and under the limit: the same step.
  CHECK(CaseOf({1, 0}, {0, 0}, -1.0, 1.0) == 4);
  d = StepFor({1, 0}, {0, 0}, -1.0, 1.0);
  CHECK(d.a == Approx(std::sqrt(2.0)).epsilon(1e-6));
}

TEST_CASE("CPO: no feasible point in the trust region takes the recovery step (case 0)") {
  // c = 2 and |d| <= sqrt(2) along b = (0, 1) cannot reach c + d2 <= 0: purely lower the cost,
  // d = -sqrt(2 delta / s) y, whatever the reward gradient says.
  CHECK(CaseOf({1, 0}, {0, 1}, 2.0, 1.0) == 0);
  const Vec2 d = StepFor({1, 0}, {0, 1}, 2.0, 1.0);
  CHECK(d.a == Approx(0.0).margin(1e-12));
  CHECK(d.b == Approx(-std::sqrt(2.0)).epsilon(1e-6));
  // The same with the reward pointing the other way along the cost gradient.
  const Vec2 e = StepFor({0, 3}, {0, 1}, 2.0, 1.0);
  CHECK(e.b == Approx(-std::sqrt(2.0)).epsilon(1e-6));
}

}  // namespace
}  // namespace ubsrl::algo
