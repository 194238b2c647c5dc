// ubsrl-bench-gemm: nn::Gemm (gemm.h) on the products of the learner's networks, batch 512
// (a batch is the columns: a 256-wide layer's forward product is 256x256 * 256x512), and
// on the one-observation product of acting. Each product that reaches kBf16MinMacs runs in
// fp32 and in bf16 (bf16_gemm.h; the label says whether this CPU runs it natively or
// emulates it). The FLOP/s counter is 2 m n k per call over CPU time; one thread, a warm
// workspace, fixed operands. Case names: Gemm/<precision>/<product>/<m>x<n>x<k>.
#include <benchmark/benchmark.h>

#include <string>

#include "absl/strings/str_format.h"
#include "common/nn/gemm.h"
#include "common/rng.h"

namespace ubsrl::nn {
namespace {

struct Shape {
  const char* product;
  Index m, n, k;  // C (m x n) = op(A) (m x k) * op(B) (k x n)
  Transpose ta, tb;
};

constexpr Transpose kN = Transpose::kNo;
constexpr Transpose kT = Transpose::kYes;

// dense.cc's three products (forward W x, weight gradient dz x^T, input gradient W^T dz)
// for the layers of 256-wide networks on 60-float observations, and a 64-wide hidden layer.
constexpr Shape kShapes[] = {
    // ubsrl-bench-learner's GEMM rate: 512x256 * 256x256.
    {"learner_reference", 512, 256, 256, kN, kN},    {"hidden_forward", 256, 512, 256, kN, kN},
    {"hidden_weight_grad", 256, 256, 512, kN, kT},   {"hidden_input_grad", 256, 512, 256, kT, kN},
    {"input_forward", 256, 512, 60, kN, kN},         {"input_weight_grad", 256, 60, 512, kN, kT},
    {"critic_out_forward", 1, 512, 256, kN, kN},     {"critic_out_input_grad", 256, 512, 1, kT, kN},
    {"width64_hidden_forward", 64, 512, 64, kN, kN}, {"act_one_obs", 256, 1, 256, kN, kN},
};

Matrix Normals(Index rows, Index cols, Rng& rng) {
  Matrix x(rows, cols);
  for (Index i = 0; i < x.size(); ++i) x.data()[i] = static_cast<float>(rng.Normal());
  return x;
}

void BM_Gemm(benchmark::State& state, const Shape& s, Precision precision) {
  Rng rng(9);
  const Matrix a = s.ta == kT ? Normals(s.k, s.m, rng) : Normals(s.m, s.k, rng);
  const Matrix b = s.tb == kT ? Normals(s.n, s.k, rng) : Normals(s.k, s.n, rng);
  Matrix c(s.m, s.n);
  GemmWorkspace workspace;
  workspace.set_precision(precision);
  workspace.Reserve(s.m, s.n, s.k);
  // Warm-up: the bf16 path makes its oneDNN primitive and operand copies on first use.
  Gemm(s.ta, a, s.tb, b, GemmUpdate::kAssign, c, &workspace);
  for (auto _ : state) {
    Gemm(s.ta, a, s.tb, b, GemmUpdate::kAssign, c, &workspace);
    benchmark::DoNotOptimize(c.data());
    benchmark::ClobberMemory();
  }
  state.counters["FLOP/s"] = benchmark::Counter(static_cast<double>(2 * s.m * s.n * s.k),
                                                benchmark::Counter::kIsIterationInvariantRate);
  state.SetItemsProcessed(state.iterations());  // products
  if (precision == Precision::kBf16) state.SetLabel(Bf16Supported() ? "native" : "emulated");
}

void Register(const Shape& s, Precision precision, const char* precision_name) {
  const std::string name =
      absl::StrFormat("Gemm/%s/%s/%dx%dx%d", precision_name, s.product, s.m, s.n, s.k);
  benchmark::RegisterBenchmark(
      name.c_str(), [&s, precision](benchmark::State& state) { BM_Gemm(state, s, precision); });
}

[[maybe_unused]] const bool kRegistered = [] {
  for (const Shape& s : kShapes) Register(s, Precision::kFp32, "fp32");
  for (const Shape& s : kShapes) {
    if (s.m * s.n * s.k >= kBf16MinMacs) Register(s, Precision::kBf16, "bf16");
  }
  return true;
}();

}  // namespace
}  // namespace ubsrl::nn
