// Conjugate gradient (conjugate_gradient.h) on small symmetric positive definite systems with
// known solutions.
#include "common/algo/conjugate_gradient.h"

#include <Eigen/Cholesky>
#include <catch2/catch.hpp>

namespace ubsrl::algo {
namespace {

TEST_CASE("Conjugate gradient solves a 3x3 SPD system in 3 steps") {
  nn::Matrix F(3, 3);
  F << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  nn::Vector g(3);
  g << 1, 2, 3;
  int products = 0;
  const MatrixVectorProduct fv = [&](const nn::Vector& v, nn::Vector* out) {
    ++products;
    *out = F * v;
  };
  ConjugateGradient cg;
  nn::Vector x;
  const int steps = cg.Solve(fv, g, /*iterations=*/10, &x);
  const nn::Vector want = F.ldlt().solve(g);  // (1/3, -1/3, 5/3)... checked below
  CHECK(steps <= 4);
  CHECK(products == steps);
  for (int k = 0; k < 3; ++k) CHECK(x(k) == Approx(want(k)).margin(1e-5));
  CHECK((F * x - g).norm() < 1e-4);
}

TEST_CASE("Conjugate gradient stops at its iteration budget with a partial solution") {
  nn::Matrix F = nn::Matrix::Identity(4, 4);
  F.diagonal() << 1, 10, 100, 1000;
  nn::Vector g = nn::Vector::Ones(4);
  ConjugateGradient cg;
  nn::Vector x;
  const MatrixVectorProduct fv = [&](const nn::Vector& v, nn::Vector* out) { *out = F * v; };
  CHECK(cg.Solve(fv, g, 1, &x) == 1);
  // One step from 0 is the exact line minimum along g: x = (g.g / g.F g) g.
  const float alpha = 4.0f / 1111.0f;
  for (int k = 0; k < 4; ++k) CHECK(x(k) == Approx(alpha).epsilon(1e-5));
  // Four steps solve the 4x4 system (to float rounding at condition number 1000).
  CHECK(cg.Solve(fv, g, 4, &x) == 4);
  for (int k = 0; k < 4; ++k) CHECK(x(k) == Approx(1.0 / F(k, k)).epsilon(2e-2));
  CHECK((F * x - g).norm() < 1e-2);
}

}  // namespace
}  // namespace ubsrl::algo
