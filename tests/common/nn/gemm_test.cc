#include "common/nn/gemm.h"

#include <catch2/catch.hpp>

#include "tests/common/nn/gemm_operands.h"
#include "tests/common/nn/gradient_check.h"

namespace ubsrl::nn {
namespace {

using testing::GemmShape;
using testing::Op;
using testing::RandomMatrix;
using testing::RandomOperands;

// Reference op(A) * op(B) in double.
Eigen::MatrixXd Expected(Transpose ta, const Matrix& a, Transpose tb, const Matrix& b) {
  return Op(ta, a.cast<double>()) * Op(tb, b.cast<double>());
}

double MaxError(const Matrix& c, const Eigen::MatrixXd& expected) {
  return (c.cast<double>() - expected).cwiseAbs().maxCoeff();
}

TEST_CASE("Gemm matches a double product for every transpose with assign and add", "[nn][gemm]") {
  Rng rng(1);
  GemmWorkspace ws;
  for (const GemmShape& s :
       {GemmShape{7, 5, 3}, GemmShape{1, 33, 17}, GemmShape{40, 1, 9}, GemmShape{256, 512, 66},
        GemmShape{256, 300, 256}, GemmShape{66, 512, 256}, GemmShape{256, 66, 512}}) {
    for (Transpose ta : {Transpose::kNo, Transpose::kYes}) {
      for (Transpose tb : {Transpose::kNo, Transpose::kYes}) {
        INFO("m " << s.m << " n " << s.n << " k " << s.k << " ta " << (ta == Transpose::kYes)
                  << " tb " << (tb == Transpose::kYes));
        const auto [a, b] = RandomOperands(&rng, s, ta, tb);
        const Eigen::MatrixXd product = Expected(ta, a, tb, b);
        const double tol = 1e-5 * s.k;

        Matrix c = RandomMatrix(&rng, s.m, s.n);
        Gemm(ta, a, tb, b, GemmUpdate::kAssign, c, &ws);
        CHECK(MaxError(c, product) < tol);

        const Matrix c0 = RandomMatrix(&rng, s.m, s.n);
        c = c0;
        Gemm(ta, a, tb, b, GemmUpdate::kAdd, c, &ws);
        CHECK(MaxError(c, product + c0.cast<double>()) < tol);
      }
    }
  }
}

TEST_CASE("Gemm reads and writes strided blocks", "[nn][gemm]") {
  Rng rng(2);
  GemmWorkspace ws;
  const Matrix big_a = RandomMatrix(&rng, 50, 40);
  const Matrix big_b = RandomMatrix(&rng, 60, 30);
  Matrix big_c = Matrix::Zero(45, 35);
  // op(A) = A[3:23, 5:35]^T (30 x 20), B = B[10:30, 0:25] (20 x 25), C = C[4:34, 2:27].
  const auto a = big_a.block(3, 5, 20, 30);
  const auto b = big_b.block(10, 0, 20, 25);
  auto c = big_c.block(4, 2, 30, 25);
  Gemm(Transpose::kYes, a, Transpose::kNo, b, GemmUpdate::kAssign, c, &ws);
  const Eigen::MatrixXd expected = a.cast<double>().transpose() * b.cast<double>();
  CHECK((c.cast<double>() - expected).cwiseAbs().maxCoeff() < 1e-4);
  // Nothing outside the block is touched.
  CHECK(big_c.topRows(4).isZero());
  CHECK(big_c.bottomRows(11).isZero());
  CHECK(big_c.leftCols(2).isZero());
  CHECK(big_c.rightCols(8).isZero());
}

TEST_CASE("Gemm with an empty inner dimension assigns zero and adds nothing", "[nn][gemm]") {
  GemmWorkspace ws;
  const Matrix a(3, 0);
  const Matrix b(0, 4);
  Matrix c = Matrix::Ones(3, 4);
  Gemm(Transpose::kNo, a, Transpose::kNo, b, GemmUpdate::kAdd, c, &ws);
  CHECK(c.isOnes());
  Gemm(Transpose::kNo, a, Transpose::kNo, b, GemmUpdate::kAssign, c, &ws);
  CHECK(c.isZero());
}

TEST_CASE("GemmWorkspace::Reserve covers the product it was reserved for", "[nn][gemm]") {
  GemmWorkspace ws;
  ws.Reserve(256, 512, 256);
  const Index reserved = ws.bytes();
  CHECK(reserved > 0);
  Rng rng(3);
  const Matrix a = RandomMatrix(&rng, 256, 256);
  const Matrix b = RandomMatrix(&rng, 256, 512);
  Matrix c(256, 512);
  Gemm(Transpose::kNo, a, Transpose::kNo, b, GemmUpdate::kAssign, c, &ws);
  CHECK(ws.bytes() == reserved);
}

TEST_CASE("GemmFlops counts 2 m n k per non-empty product in this thread", "[nn][gemm]") {
  GemmWorkspace ws;
  const Matrix a = Matrix::Ones(4, 3);
  const Matrix b = Matrix::Ones(3, 5);
  Matrix c(4, 5);
  Matrix ct(5, 4);
  const uint64_t before = GemmFlops();
  Gemm(Transpose::kNo, a, Transpose::kNo, b, GemmUpdate::kAssign, c, &ws);
  Gemm(Transpose::kYes, b, Transpose::kYes, a, GemmUpdate::kAssign, ct, &ws);
  CHECK(GemmFlops() - before == 2 * (2 * 4 * 5 * 3));
  const Matrix empty(4, 0);
  Gemm(Transpose::kNo, empty, Transpose::kNo, Matrix(0, 5), GemmUpdate::kAssign, c, &ws);
  CHECK(GemmFlops() - before == 2 * (2 * 4 * 5 * 3));
}

}  // namespace
}  // namespace ubsrl::nn
