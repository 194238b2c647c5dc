// Mixed-precision matrix products: operands rounded to bfloat16 (round to nearest even),
// products accumulated and stored in float32, by oneDNN's matmul (Debian's libdnnl, whose
// AVX512-BF16 kernels run two multiply-adds per fp32 lane per instruction; Eigen 3.4 has no
// bf16 kernel). The same contract as Gemm() (gemm.h), with the precision of bf16 inputs:
// each product term carries a relative error of up to 2^-8 per operand, sums are exact
// fp32 accumulations.
//
// Bf16Gemm keeps one oneDNN primitive per product shape it has seen (created on first use)
// plus the bf16 copies of the operands and oneDNN's scratchpad, so a repeated shape grows
// no buffer. It is NOT allocation-free: oneDNN's execute builds small maps of each call's
// arguments (measured: 6 allocations per product, 48 with accumulation); the fp32 path of
// gemm.h is the allocation-free one. oneDNN runs single-threaded here: Run() sets the
// calling thread's OpenMP thread count to 1 (that thread's one core is the product's).
//
// Thread-safety: one thread at a time per Bf16Gemm. The cache (and oneDNN's engine) is
// made on the first Run(); copying gives an empty one.
#ifndef UBSRL_COMMON_NN_BF16_GEMM_H_
#define UBSRL_COMMON_NN_BF16_GEMM_H_

#include <memory>
#include <utility>

#include "common/nn/eigen_types.h"

namespace ubsrl::nn {

// Whether this CPU runs oneDNN's bf16 matmul in hardware (AVX512-BF16 or AMX; probed once).
// Without it Gemm() emulates bf16 products: Round() the operands, then its fp32 kernel.
// Same operands and fp32 sums (only the summation order differs), so a bf16 config runs,
// with bf16's rounding, on any x86-64 CPU, but slower than plain fp32 there.
bool Bf16Supported();

class Bf16Gemm {
 public:
  Bf16Gemm();
  ~Bf16Gemm();
  Bf16Gemm(const Bf16Gemm&);
  Bf16Gemm& operator=(const Bf16Gemm&);
  Bf16Gemm(Bf16Gemm&&) noexcept;
  Bf16Gemm& operator=(Bf16Gemm&&) noexcept;

  // C = op(A) * op(B), or C += op(A) * op(B) when `accumulate`; op(X) = X^T when its
  // transpose flag is set. Called by Gemm() (gemm.h), which has checked the shapes; C must
  // not alias A or B.
  void Run(bool transpose_a, const ConstMatrixRef& a, bool transpose_b, const ConstMatrixRef& b,
           bool accumulate, MatrixRef c);

  // The emulated path's operands: packed column-major copies of a and b with every element
  // rounded to bf16 (as Run() rounds it) and widened back to fp32. Valid until the next
  // Round(); allocates only when an operand is larger than any before.
  std::pair<ConstMatrixMap, ConstMatrixMap> Round(const ConstMatrixRef& a, const ConstMatrixRef& b);

 private:
  struct State;
  std::unique_ptr<State> state_;  // the native path's (oneDNN)
  Vector a_rounded_, b_rounded_;  // Round()'s results
};

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_BF16_GEMM_H_
