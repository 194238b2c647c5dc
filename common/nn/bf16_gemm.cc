#include "common/nn/bf16_gemm.h"

#include <immintrin.h>
#include <omp.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "common/check.h"
#include "oneapi/dnnl/dnnl.hpp"

namespace ubsrl::nn {
namespace {

using Bf16 = uint16_t;
using dnnl::memory;

// Round to nearest even; a NaN stays a (quiet) NaN; a denormal becomes a signed zero, as
// the AVX512-BF16 instruction below treats denormal inputs.
inline Bf16 ToBf16(float x) {
  uint32_t u;
  std::memcpy(&u, &x, sizeof(u));
  if ((u & 0x7fffffffu) > 0x7f800000u) return static_cast<Bf16>((u >> 16) | 0x40u);
  if ((u & 0x7f800000u) == 0) return static_cast<Bf16>((u >> 16) & 0x8000u);
  u += 0x7fffu + ((u >> 16) & 1u);
  return static_cast<Bf16>(u >> 16);
}

// n floats to bf16. With AVX512-BF16 in the build (-march=native on such a CPU) one
// instruction rounds 32 of them, by the same rule as ToBf16.
void Convert(const float* in, Index n, Bf16* out) {
  Index i = 0;
#ifdef __AVX512BF16__
  for (; i + 32 <= n; i += 32) {
    const __m512bh v = _mm512_cvtne2ps_pbh(_mm512_loadu_ps(in + i + 16), _mm512_loadu_ps(in + i));
    _mm512_storeu_si512(out + i, reinterpret_cast<const __m512i&>(v));
  }
#endif
  for (; i < n; ++i) out[i] = ToBf16(in[i]);
}

// Copies x (column-major, any outer stride) to `out` as a packed column-major bf16 matrix.
void Pack(const ConstMatrixRef& x, Bf16* out) {
  const Index rows = x.rows(), cols = x.cols(), stride = x.outerStride();
  if (stride == rows) {
    Convert(x.data(), rows * cols, out);
    return;
  }
  for (Index j = 0; j < cols; ++j) Convert(x.data() + j * stride, rows, out + j * rows);
}

// Copies x to `out` (packed, column-major) with every element rounded by ToBf16 and widened
// back to fp32.
void PackRounded(const ConstMatrixRef& x, float* out) {
  const Index rows = x.rows(), cols = x.cols();
  for (Index j = 0; j < cols; ++j) {
    const float* in = x.data() + j * x.outerStride();
    for (Index i = 0; i < rows; ++i) {
      const uint32_t u = static_cast<uint32_t>(ToBf16(in[i])) << 16;
      std::memcpy(out + j * rows + i, &u, sizeof(u));
    }
  }
}

struct Key {
  Index m, n, k, c_stride;
  bool ta, tb, accumulate;
  bool operator==(const Key&) const = default;
};

}  // namespace

// oneDNN's matmul is row-major-minded: a column-major destination runs its reference
// kernel (measured: 0.1 GFLOP/s). So each product is computed transposed, into the same
// memory: C (m x n, column-major, stride c) is D = C^T (n x m, row-major, stride c), and
//   D = S W   with S = op(B)^T (n x k) and W = op(A)^T (k x m),
// where S and W are the packed bf16 copies of b and a described with the strides that
// make them these transposes (no data moves for the transposes).
struct Bf16Gemm::State {
  struct Entry {
    Key key;
    dnnl::matmul matmul;
    memory src, weights, dst, scratchpad;
  };

  // Constructed on a Bf16Gemm's first Run() (which catches nothing: making a CPU engine
  // and stream only fails when oneDNN itself cannot run, and then terminating is right).
  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  dnnl::stream stream{engine};
  std::vector<Entry> entries;
  std::vector<Bf16> a16, b16;
  std::vector<uint8_t> scratch;

  Entry& Find(const Key& key) {
    for (Entry& e : entries) {
      if (e.key == key) return e;
    }
    try {
      return Create(key);
    } catch (const dnnl::error& e) {
      // A library exception, caught at its edge: a shape or CPU oneDNN cannot serve is a
      // programming or deployment error (Gemm() emulates on CPUs without bf16 support).
      std::fprintf(stderr, "oneDNN: %s (status %d)\n", e.what(), static_cast<int>(e.status));
      UBSRL_CHECK(false, "oneDNN could not create a bf16 matmul");
      throw;
    }
  }

  Entry& Create(const Key& key) {
    const auto bf16 = memory::data_type::bf16;
    const memory::dim m = key.m, n = key.n, k = key.k;
    const memory::desc s_desc({n, k}, bf16, key.tb ? memory::dims{1, n} : memory::dims{k, 1});
    const memory::desc w_desc({k, m}, bf16, key.ta ? memory::dims{1, k} : memory::dims{m, 1});
    const memory::desc d_desc({n, m}, memory::data_type::f32, memory::dims{key.c_stride, 1});
    dnnl::primitive_attr attr;
    attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
    if (key.accumulate) {
      dnnl::post_ops ops;
      ops.append_sum(1.0f);
      attr.set_post_ops(ops);
    }
    const dnnl::matmul::primitive_desc pd(dnnl::matmul::desc(s_desc, w_desc, d_desc), attr, engine);
    const memory::desc pad = pd.scratchpad_desc();
    if (scratch.size() < pad.get_size()) scratch.resize(pad.get_size());
    entries.push_back({key, dnnl::matmul(pd), memory(s_desc, engine, DNNL_MEMORY_NONE),
                       memory(w_desc, engine, DNNL_MEMORY_NONE),
                       memory(d_desc, engine, DNNL_MEMORY_NONE),
                       memory(pad, engine, DNNL_MEMORY_NONE)});
    return entries.back();
  }
};

bool Bf16Supported() {
  static const bool supported = [] {
    const auto isa = static_cast<unsigned>(dnnl::get_effective_cpu_isa());
    const auto bf16 = static_cast<unsigned>(dnnl::cpu_isa::avx512_core_bf16);
    return (isa & bf16) == bf16;
  }();
  return supported;
}

Bf16Gemm::Bf16Gemm() = default;
Bf16Gemm::~Bf16Gemm() = default;
Bf16Gemm::Bf16Gemm(const Bf16Gemm&) {}
Bf16Gemm& Bf16Gemm::operator=(const Bf16Gemm& other) {
  if (this != &other) state_.reset();
  return *this;
}
Bf16Gemm::Bf16Gemm(Bf16Gemm&&) noexcept = default;
Bf16Gemm& Bf16Gemm::operator=(Bf16Gemm&&) noexcept = default;

std::pair<ConstMatrixMap, ConstMatrixMap> Bf16Gemm::Round(const ConstMatrixRef& a,
                                                          const ConstMatrixRef& b) {
  if (a_rounded_.size() < a.size()) a_rounded_.resize(a.size());
  if (b_rounded_.size() < b.size()) b_rounded_.resize(b.size());
  PackRounded(a, a_rounded_.data());
  PackRounded(b, b_rounded_.data());
  return {ConstMatrixMap(a_rounded_.data(), a.rows(), a.cols()),
          ConstMatrixMap(b_rounded_.data(), b.rows(), b.cols())};
}

void Bf16Gemm::Run(bool transpose_a, const ConstMatrixRef& a, bool transpose_b,
                   const ConstMatrixRef& b, bool accumulate, MatrixRef c) {
  // oneDNN fixes a primitive's thread count when it is created, from this thread's OpenMP
  // setting, so this must precede Find().
  omp_set_num_threads(1);
  if (state_ == nullptr) state_ = std::make_unique<State>();
  State& s = *state_;
  const Key key{.m = c.rows(),
                .n = c.cols(),
                .k = transpose_a ? a.rows() : a.cols(),
                .c_stride = c.outerStride(),
                .ta = transpose_a,
                .tb = transpose_b,
                .accumulate = accumulate};
  State::Entry& e = s.Find(key);
  if (s.a16.size() < static_cast<size_t>(a.size())) s.a16.resize(a.size());
  if (s.b16.size() < static_cast<size_t>(b.size())) s.b16.resize(b.size());
  Pack(a, s.a16.data());
  Pack(b, s.b16.data());
  e.src.set_data_handle(s.b16.data());
  e.weights.set_data_handle(s.a16.data());
  e.dst.set_data_handle(c.data());
  e.scratchpad.set_data_handle(s.scratch.data());
  // The C API takes the arguments as an array; the C++ one as an unordered_map, which
  // would allocate on every call.
  const dnnl_exec_arg_t args[] = {{DNNL_ARG_SRC, e.src.get()},
                                  {DNNL_ARG_WEIGHTS, e.weights.get()},
                                  {DNNL_ARG_DST, e.dst.get()},
                                  {DNNL_ARG_SCRATCHPAD, e.scratchpad.get()}};
  const dnnl_status_t status = dnnl_primitive_execute(e.matmul.get(), s.stream.get(), 4, args);
  UBSRL_CHECK(status == dnnl_success, "oneDNN matmul failed");
  s.stream.wait();
}

}  // namespace ubsrl::nn
