// bf16 products (bf16_gemm.h): every layout Gemm() takes gives the exact-fp32-sum product
// of the bf16-rounded operands, through Gemm() on a kBf16 workspace for large products and
// fp32 below kBf16MinMacs. The rounded reference uses Eigen::bfloat16 (round to nearest
// even), an implementation independent of ours. On a CPU with AVX512-BF16 these test
// oneDNN's products, on one without the emulated ones (Bf16Supported()).
#include "common/nn/bf16_gemm.h"

#include <catch2/catch.hpp>

#include "common/nn/gemm.h"
#include "tests/common/nn/gemm_operands.h"
#include "tests/common/nn/gradient_check.h"

namespace ubsrl::nn {
namespace {

using testing::GemmShape;
using testing::Op;
using testing::RandomMatrix;
using testing::RandomOperands;

Eigen::MatrixXd RoundedToBf16(const Matrix& x) {
  return x.unaryExpr([](float v) { return static_cast<double>(Eigen::bfloat16(v)); });
}

TEST_CASE("bf16 products are exact sums of the bf16-rounded operands in every layout",
          "[nn][gemm][bf16]") {
  Rng rng(11);
  GemmWorkspace ws;
  ws.set_precision(Precision::kBf16);
  // All at or above kBf16MinMacs (2^18), so all run in bf16.
  for (const GemmShape& s :
       {GemmShape{256, 512, 256}, GemmShape{66, 512, 256}, GemmShape{256, 66, 512},
        GemmShape{64, 512, 60}, GemmShape{96, 100, 33}}) {
    REQUIRE(Index{s.m} * s.n * s.k >= kBf16MinMacs);
    for (Transpose ta : {Transpose::kNo, Transpose::kYes}) {
      for (Transpose tb : {Transpose::kNo, Transpose::kYes}) {
        INFO("m " << s.m << " n " << s.n << " k " << s.k << " ta " << (ta == Transpose::kYes)
                  << " tb " << (tb == Transpose::kYes));
        const auto [a, b] = RandomOperands(&rng, s, ta, tb);
        const Eigen::MatrixXd rounded = Op(ta, RoundedToBf16(a)) * Op(tb, RoundedToBf16(b));
        const Eigen::MatrixXd exact = Op(ta, a.cast<double>()) * Op(tb, b.cast<double>());
        // fp32 accumulation of k terms of magnitude <= 1.
        const double tol = 2e-6 * s.k;

        Matrix c = RandomMatrix(&rng, s.m, s.n);
        Gemm(ta, a, tb, b, GemmUpdate::kAssign, c, &ws);
        CHECK((c.cast<double>() - rounded).cwiseAbs().maxCoeff() < tol);
        // And it is bf16: the unrounded product differs by far more than fp32 noise.
        CHECK((c.cast<double>() - exact).cwiseAbs().maxCoeff() > 20 * tol);

        const Matrix c0 = RandomMatrix(&rng, s.m, s.n);
        c = c0;
        Gemm(ta, a, tb, b, GemmUpdate::kAdd, c, &ws);
        CHECK((c.cast<double>() - rounded - c0.cast<double>()).cwiseAbs().maxCoeff() < tol);
      }
    }
  }
}

TEST_CASE("bf16 products read and write strided blocks", "[nn][gemm][bf16]") {
  // op(A) (130 x 100) and op(B) (100 x 125) are blocks of larger matrices, transposed or not;
  // C = big_c[4:134, 2:127]; assigned, then accumulated.
  Rng rng(12);
  GemmWorkspace ws;
  ws.set_precision(Precision::kBf16);
  for (Transpose ta : {Transpose::kNo, Transpose::kYes}) {
    for (Transpose tb : {Transpose::kNo, Transpose::kYes}) {
      INFO("ta " << (ta == Transpose::kYes) << " tb " << (tb == Transpose::kYes));
      const Matrix big_a = RandomMatrix(&rng, 150, 140);
      const Matrix big_b = RandomMatrix(&rng, 160, 130);
      Matrix big_c = Matrix::Zero(145, 135);
      const auto a =
          ta == Transpose::kYes ? big_a.block(3, 5, 100, 130) : big_a.block(3, 5, 130, 100);
      const auto b =
          tb == Transpose::kYes ? big_b.block(10, 0, 125, 100) : big_b.block(10, 0, 100, 125);
      auto c = big_c.block(4, 2, 130, 125);
      const Eigen::MatrixXd expected = Op(ta, RoundedToBf16(a)) * Op(tb, RoundedToBf16(b));
      Gemm(ta, a, tb, b, GemmUpdate::kAssign, c, &ws);
      CHECK((c.cast<double>() - expected).cwiseAbs().maxCoeff() < 2e-6 * 100);
      Gemm(ta, a, tb, b, GemmUpdate::kAdd, c, &ws);
      CHECK((c.cast<double>() - 2 * expected).cwiseAbs().maxCoeff() < 4e-6 * 100);
      // Nothing outside the block is touched.
      CHECK(big_c.topRows(4).isZero());
      CHECK(big_c.bottomRows(11).isZero());
      CHECK(big_c.leftCols(2).isZero());
      CHECK(big_c.rightCols(8).isZero());
    }
  }
}

TEST_CASE("Round gives the emulated path's packed bf16-rounded operands", "[nn][gemm][bf16]") {
  // What Gemm() multiplies on a CPU without AVX512-BF16 (bf16_gemm.h); on one with it the
  // products above ran natively and this checks the emulation's operands on their own.
  Rng rng(15);
  Bf16Gemm gemm;
  const Matrix big = RandomMatrix(&rng, 40, 30);
  const auto a = big.block(2, 3, 17, 20);  // strided
  Matrix b = RandomMatrix(&rng, 9, 11);
  b(0, 0) = 1e-40f;  // a denormal: flushed to zero, as natively
  // bf16 steps by 2^-7 at 1. Halfway between 1 + 2^-7 (odd) and 1 + 2^-6 (even): up to the
  // even one; halfway between 1 (even) and 1 + 2^-7: down.
  b(1, 0) = 1.0f + 0x1.8p-7f;
  b(2, 0) = 1.0f + 0x1.0p-8f;
  const auto [ra, rb] = gemm.Round(a, b);
  REQUIRE(ra.rows() == 17);
  REQUIRE(ra.cols() == 20);
  REQUIRE(rb.rows() == 9);
  REQUIRE(rb.cols() == 11);
  CHECK(ra.cast<double>() == RoundedToBf16(a));
  CHECK(rb.block(3, 0, 6, 1).cast<double>() == RoundedToBf16(b).block(3, 0, 6, 1));
  CHECK(rb.rightCols(10).cast<double>() == RoundedToBf16(b).rightCols(10));
  CHECK(rb(0, 0) == 0.0f);
  CHECK(rb(1, 0) == 1.0f + 0x1.0p-6f);
  CHECK(rb(2, 0) == 1.0f);
  CHECK(ra != a);  // it did round
}

TEST_CASE("products below kBf16MinMacs stay fp32 on a bf16 workspace", "[nn][gemm][bf16]") {
  Rng rng(13);
  GemmWorkspace bf16, fp32;
  bf16.set_precision(Precision::kBf16);
  // Acting on one observation: 256 x 256 x 1, and a critic's output layer 1 x 512 x 256.
  for (const GemmShape& s : {GemmShape{256, 1, 256}, GemmShape{1, 512, 256}}) {
    REQUIRE(Index{s.m} * s.n * s.k < kBf16MinMacs);
    const Matrix a = RandomMatrix(&rng, s.m, s.k), b = RandomMatrix(&rng, s.k, s.n);
    Matrix c1(s.m, s.n), c2(s.m, s.n);
    Gemm(Transpose::kNo, a, Transpose::kNo, b, GemmUpdate::kAssign, c1, &bf16);
    Gemm(Transpose::kNo, a, Transpose::kNo, b, GemmUpdate::kAssign, c2, &fp32);
    CHECK(c1 == c2);
  }
}

TEST_CASE("a copied workspace keeps its precision and computes the same products",
          "[nn][gemm][bf16]") {
  Rng rng(14);
  GemmWorkspace ws;
  ws.set_precision(Precision::kBf16);
  const Matrix a = RandomMatrix(&rng, 128, 128), b = RandomMatrix(&rng, 128, 64);
  Matrix c1(128, 64), c2(128, 64);
  Gemm(Transpose::kNo, a, Transpose::kNo, b, GemmUpdate::kAssign, c1, &ws);
  GemmWorkspace copy = ws;
  CHECK(copy.precision() == Precision::kBf16);
  Gemm(Transpose::kNo, a, Transpose::kNo, b, GemmUpdate::kAssign, c2, &copy);
  CHECK(c1 == c2);
}

}  // namespace
}  // namespace ubsrl::nn
