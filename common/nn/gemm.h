// Matrix products without per-call heap allocation.
//
// Eigen 3.4's `C.noalias() = A * B` mallocs its packing buffers on every call once they
// exceed EIGEN_STACK_ALLOCATION_LIMIT (128 KiB): measured here, 256x256 * 256x512 takes two
// mallocs of 512 KiB per product. Gemm() runs the same Eigen kernel (blocking, packing and
// micro-kernel are Eigen's) with the packing buffers taken from a caller-owned
// GemmWorkspace, so a warmed-up training step allocates nothing.
//
// Thread-safety: a GemmWorkspace is used by one thread at a time; Gemm() is otherwise
// reentrant. Complexity: O(m n k) time.
#ifndef UBSRL_COMMON_NN_GEMM_H_
#define UBSRL_COMMON_NN_GEMM_H_

#include <cstdint>

#include "common/nn/bf16_gemm.h"
#include "common/nn/eigen_types.h"

namespace ubsrl::nn {

enum class Transpose { kNo, kYes };
enum class GemmUpdate { kAssign, kAdd };

// The arithmetic of a workspace's products. kBf16 (bf16_gemm.h: bf16 operands, fp32 sums)
// applies to products of at least kBf16MinMacs multiply-adds; smaller ones (acting on one
// observation, 256 x 256 x 1) stay fp32, where oneDNN's per-call cost would dominate.
// Native kBf16 products allocate a few small blocks per call inside oneDNN; emulated ones
// (a CPU without AVX512-BF16) allocate nothing once warm (bf16_gemm.h).
enum class Precision { kFp32, kBf16 };
inline constexpr Index kBf16MinMacs = Index{1} << 18;

// Packing buffers for Gemm(). Grows on demand; never shrinks.
class GemmWorkspace {
 public:
  // Makes room for every product C (m' x n') = op(A) (m' x k') * op(B) (k' x n') with
  // m' <= m, n' <= n, k' <= k, so that such calls allocate nothing. Holds m k + k n floats
  // (Eigen's blocking picks panels of at most those sizes, and not monotonically in the
  // dimensions, so the whole-matrix bound is what makes "any smaller batch" safe).
  void Reserve(Index m, Index n, Index k);

  // Bytes held by the two buffers.
  Index bytes() const { return (lhs_.size() + rhs_.size()) * Index{sizeof(float)}; }

  Precision precision() const { return precision_; }
  void set_precision(Precision precision) { precision_ = precision; }

 private:
  friend void Gemm(Transpose, const ConstMatrixRef&, Transpose, const ConstMatrixRef&, GemmUpdate,
                   MatrixRef, GemmWorkspace*);

  Vector lhs_;  // Eigen's "blockA" (aligned to EIGEN_MAX_ALIGN_BYTES by Eigen's allocator)
  Vector rhs_;  // Eigen's "blockB"
  Precision precision_ = Precision::kFp32;
  Bf16Gemm bf16_;
};

// Floating-point operations (2 m n k per product) done by Gemm() in this thread so far:
// what benchmarks count as a network's work. One thread-local add per call.
uint64_t GemmFlops();

// C = op(A) * op(B) (kAssign) or C += op(A) * op(B) (kAdd), op(X) = X or X^T. Shapes must
// agree (CHECKed). C must not alias A or B. Allocates only when `workspace` has to grow.
void Gemm(Transpose transpose_a, const ConstMatrixRef& a, Transpose transpose_b,
          const ConstMatrixRef& b, GemmUpdate update, MatrixRef c, GemmWorkspace* workspace);

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_GEMM_H_
