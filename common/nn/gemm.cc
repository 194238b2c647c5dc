#include "common/nn/gemm.h"

#include "common/check.h"

namespace ubsrl::nn {
namespace {

// Eigen's blocking sizes for one product, with the packing buffers supplied by us. Eigen's
// own gemm_blocking_space would aligned_new them; level3_blocking is its plain base.
class Blocking : public Eigen::internal::level3_blocking<float, float> {
 public:
  Blocking(Index m, Index n, Index k) {
    m_mc = m;
    m_nc = n;
    m_kc = k;
    Eigen::internal::computeProductBlockingSizes<float, float, /*KcFactor=*/1, Index>(
        m_kc, m_mc, m_nc, /*num_threads=*/Index{1});
  }
  Index lhs_size() const { return m_mc * m_kc; }
  Index rhs_size() const { return m_kc * m_nc; }
  void SetBuffers(float* lhs, float* rhs) {
    m_blockA = lhs;
    m_blockB = rhs;
  }
};

// C (column-major, unit inner stride) += A * B with A, B in the given storage orders.
template <int kLhsOrder, int kRhsOrder>
void Run(Index m, Index n, Index k, const float* a, Index a_stride, const float* b, Index b_stride,
         float* c, Index c_stride, Blocking* blocking) {
  using Product = Eigen::internal::general_matrix_matrix_product<
      Index, float, kLhsOrder, /*ConjugateLhs=*/false, float, kRhsOrder, /*ConjugateRhs=*/false,
      Eigen::ColMajor, /*ResInnerStride=*/1>;
  Product::run(m, n, k, a, a_stride, b, b_stride, c, /*resIncr=*/1, c_stride, /*alpha=*/1.0f,
               *blocking, /*info=*/nullptr);
}

void Grow(Vector* buffer, Index size) {
  if (buffer->size() < size) buffer->resize(size);
}

}  // namespace

void GemmWorkspace::Reserve(Index m, Index n, Index k) {
  Grow(&lhs_, m * k);
  Grow(&rhs_, k * n);
}

namespace {
thread_local uint64_t gemm_flops = 0;
}  // namespace

uint64_t GemmFlops() { return gemm_flops; }

void Gemm(Transpose transpose_a, const ConstMatrixRef& a, Transpose transpose_b,
          const ConstMatrixRef& b, GemmUpdate update, MatrixRef c, GemmWorkspace* workspace) {
  const bool ta = transpose_a == Transpose::kYes;
  const bool tb = transpose_b == Transpose::kYes;
  const Index m = ta ? a.cols() : a.rows();
  const Index k = ta ? a.rows() : a.cols();
  const Index n = tb ? b.rows() : b.cols();
  UBSRL_CHECK((tb ? b.cols() : b.rows()) == k, "Gemm: inner dimensions differ");
  UBSRL_CHECK(c.rows() == m && c.cols() == n, "Gemm: output has the wrong shape");
  if (m == 0 || n == 0 || k == 0) {
    if (update == GemmUpdate::kAssign) c.setZero();
    return;
  }
  gemm_flops += static_cast<uint64_t>(2 * m * n * k);
  // A column-major X^T is the same memory read row-major, with the same stride.
  const float* pa = a.data();
  const float* pb = b.data();
  Index sa = a.outerStride();
  Index sb = b.outerStride();
  if (workspace->precision_ == Precision::kBf16 && m * n * k >= kBf16MinMacs) {
    if (Bf16Supported()) {
      workspace->bf16_.Run(ta, a, tb, b, update == GemmUpdate::kAdd, c);
      return;
    }
    const auto [ra, rb] = workspace->bf16_.Round(a, b);  // emulated (bf16_gemm.h)
    pa = ra.data();
    pb = rb.data();
    sa = ra.outerStride();
    sb = rb.outerStride();
  }

  if (update == GemmUpdate::kAssign) c.setZero();
  Blocking blocking(m, n, k);
  Grow(&workspace->lhs_, blocking.lhs_size());
  Grow(&workspace->rhs_, blocking.rhs_size());
  blocking.SetBuffers(workspace->lhs_.data(), workspace->rhs_.data());

  float* pc = c.data();
  const Index sc = c.outerStride();
  constexpr int kCol = Eigen::ColMajor;
  constexpr int kRow = Eigen::RowMajor;
  if (!ta && !tb) {
    Run<kCol, kCol>(m, n, k, pa, sa, pb, sb, pc, sc, &blocking);
  } else if (ta && !tb) {
    Run<kRow, kCol>(m, n, k, pa, sa, pb, sb, pc, sc, &blocking);
  } else if (!ta && tb) {
    Run<kCol, kRow>(m, n, k, pa, sa, pb, sb, pc, sc, &blocking);
  } else {
    Run<kRow, kRow>(m, n, k, pa, sa, pb, sb, pc, sc, &blocking);
  }
}

}  // namespace ubsrl::nn
