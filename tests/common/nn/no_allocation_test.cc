// Proves that a warmed-up training step of the nn layer allocates nothing, by counting
// every heap allocation of this binary: global operator new is replaced, and so are glibc's
// malloc family (forwarding to __libc_*), because Eigen allocates with malloc, not new.
// Sanitizer builds keep their own malloc, so there only operator new is counted.
#include <atomic>
#include <catch2/catch.hpp>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

#include "common/nn/adam.h"
#include "common/nn/grad_clip.h"
#include "common/nn/init.h"
#include "common/nn/loss.h"
#include "common/nn/mlp.h"
#include "common/nn/parameter_set.h"
#include "common/nn/sum_of_squares.h"
#include "common/nn/target_update.h"
#include "tests/common/nn/gradient_check.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define UBSRL_NN_TEST_COUNTS_MALLOC 0
#else
#define UBSRL_NN_TEST_COUNTS_MALLOC 1
#endif

namespace {

std::atomic<long> g_news{0};
std::atomic<long> g_mallocs{0};

}  // namespace

#if UBSRL_NN_TEST_COUNTS_MALLOC
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* p);

void* malloc(size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* p, size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) noexcept {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) noexcept { __libc_free(p); }
}  // extern "C"
#endif

// Every replaceable form of operator new / delete, so no pairing crosses to another
// implementation (a sanitizer runtime provides all of them).
namespace {

void* CountedNew(std::size_t size, std::size_t alignment) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (size == 0) size = 1;
  void* p = nullptr;
  if (alignment <= alignof(std::max_align_t)) {
    p = std::malloc(size);
  } else if (posix_memalign(&p, alignment, size) != 0) {
    p = nullptr;
  }
  return p;
}
void* CountedNewOrThrow(std::size_t size, std::size_t alignment) {
  if (void* p = CountedNew(size, alignment)) return p;
  throw std::bad_alloc();
}
constexpr std::size_t kDefault = alignof(std::max_align_t);

}  // namespace

void* operator new(std::size_t n) { return CountedNewOrThrow(n, kDefault); }
void* operator new[](std::size_t n) { return CountedNewOrThrow(n, kDefault); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return CountedNew(n, kDefault);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return CountedNew(n, kDefault);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return CountedNewOrThrow(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return CountedNewOrThrow(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return CountedNew(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return CountedNew(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace ubsrl::nn {
namespace {

using testing::RandomMatrix;

// Allocations (new, malloc) since construction.
class AllocationCounter {
 public:
  long news() const { return g_news.load() - news_; }
  long mallocs() const { return g_mallocs.load() - mallocs_; }

 private:
  long news_ = g_news.load();
  long mallocs_ = g_mallocs.load();
};

constexpr int kBatch = 512;
constexpr int kObs = 60;
constexpr int kAct = 6;

// The nets and buffers of one TD3-style update plus a Lyapunov critic update, at kBatch.
struct Learner {
  Mlp critic{{kObs + kAct, 256, 256, 1}, Activation::kRelu, Activation::kIdentity, kBatch};
  Mlp target_critic = critic;
  Mlp actor{{kObs, 256, 256, kAct}, Activation::kRelu, Activation::kTanh, kBatch};
  Mlp lyapunov{{kObs + kAct, 64, 64, 16}, Activation::kRelu, Activation::kRelu, kBatch};
  SumOfSquaresHead head{16, kBatch};
  Adam critic_opt{ParameterSet{&critic}};
  Adam actor_opt{ParameterSet{&actor}};
  Adam lyapunov_opt{ParameterSet{&lyapunov}};
  Matrix x;  // critic input: [obs; act] per column
  Matrix y = Matrix::Zero(1, kBatch);
  std::vector<float> weights = std::vector<float>(kBatch, 0.5f);
  Matrix grad = Matrix::Zero(1, kBatch);
  Matrix td = Matrix::Zero(1, kBatch);
  Matrix dq = Matrix::Constant(1, kBatch, -1.0f / kBatch);

  explicit Learner(Rng* rng) : x(RandomMatrix(rng, kObs + kAct, kBatch)) {
    InitUniformFanIn(rng, &critic);
    InitUniformFanIn(rng, &actor);
    InitUniformFanIn(rng, &lyapunov);
    HardUpdate(critic, &target_critic);
  }

  // Critic: weighted MSE on the batch; actor: ascend Q(s, mu(s)); Lyapunov: MSE on sum of
  // squares; then clipping, Adam and target updates.
  void Step(int batch) {
    const auto cols = x.leftCols(batch);
    y.leftCols(batch) = target_critic.Forward(cols);
    critic.ZeroGrad();
    const ConstMatrixMap q = critic.Forward(cols);
    WeightedMse({q.data(), static_cast<size_t>(batch)}, {y.data(), static_cast<size_t>(batch)},
                {weights.data(), static_cast<size_t>(batch)},
                {grad.data(), static_cast<size_t>(batch)}, {td.data(), static_cast<size_t>(batch)});
    critic.Backward(grad.leftCols(batch), Backprop::kParametersOnly);
    ClipGradNorm(critic_opt.parameters(), 10.0f);
    critic_opt.Step();

    actor.ZeroGrad();
    x.block(kObs, 0, kAct, batch) = actor.Forward(x.block(0, 0, kObs, batch));
    critic.Forward(cols);
    const ConstMatrixMap dx = critic.Backward(dq.leftCols(batch), Backprop::kInputOnly);
    actor.Backward(dx.middleRows(kObs, kAct), Backprop::kParametersOnly);
    actor_opt.Step();

    lyapunov.ZeroGrad();
    const ConstMatrixMap h = lyapunov.Forward(cols);
    const ConstMatrixMap l = head.Forward(h);
    WeightedMse({l.data(), static_cast<size_t>(batch)}, {y.data(), static_cast<size_t>(batch)}, {},
                {grad.data(), static_cast<size_t>(batch)}, {td.data(), static_cast<size_t>(batch)});
    lyapunov.Backward(head.Backward(h, grad.leftCols(batch)), Backprop::kParametersOnly);
    lyapunov_opt.Step();

    SoftUpdate(critic, 0.01f, &target_critic);
  }
};

TEST_CASE("The counter sees Eigen's own product allocations", "[nn][allocation]") {
  Rng rng(70);
  const Matrix a = RandomMatrix(&rng, 256, 256);
  const Matrix b = RandomMatrix(&rng, 256, 512);
  Matrix c(256, 512);
  const AllocationCounter counter;
  c.noalias() = a * b;
  if (UBSRL_NN_TEST_COUNTS_MALLOC) CHECK(counter.mallocs() > 0);
  CHECK(counter.news() == 0);
}

TEST_CASE("Training steps allocate nothing after construction at the max batch",
          "[nn][allocation]") {
  Rng rng(71);
  Learner learner(&rng);
  {
    // Construction with max_batch pre-sizes everything: even the first step is free.
    const AllocationCounter counter;
    learner.Step(kBatch);
    CHECK(counter.news() == 0);
    CHECK(counter.mallocs() == 0);
  }
  {
    const AllocationCounter counter;
    for (int i = 0; i < 5; ++i) learner.Step(kBatch);
    // Smaller batches reuse the same buffers.
    for (int batch : {1, 37, 256, kBatch - 1}) learner.Step(batch);
    CHECK(counter.news() == 0);
    CHECK(counter.mallocs() == 0);
  }
  CHECK(learner.critic.parameters().allFinite());
  CHECK(learner.actor.parameters().allFinite());
}

TEST_CASE("A network grown by a larger batch allocates only on that first call",
          "[nn][allocation]") {
  Rng rng(72);
  Mlp net({8, 32, 2}, Activation::kTanh, Activation::kIdentity);  // capacity 1
  InitUniformFanIn(&rng, &net);
  const Matrix x = RandomMatrix(&rng, 8, 100);
  const Matrix dy = RandomMatrix(&rng, 2, 100);
  {
    const AllocationCounter counter;
    net.Forward(x);
    if (UBSRL_NN_TEST_COUNTS_MALLOC) CHECK(counter.mallocs() > 0);
  }
  net.Backward(dy);
  const AllocationCounter counter;
  for (int i = 0; i < 3; ++i) {
    net.Forward(x);
    net.Backward(dy);
  }
  CHECK(counter.news() == 0);
  CHECK(counter.mallocs() == 0);
}

}  // namespace
}  // namespace ubsrl::nn
