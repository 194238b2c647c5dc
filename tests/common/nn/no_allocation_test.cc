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
#include "tests/support/alloc_counter.h"

namespace ubsrl::nn {
namespace {

using testing::RandomMatrix;

// Allocations (new, malloc) since construction.
class AllocationCounter {
 public:
  long news() const { return static_cast<long>(ubsrl::testing::NewCount()) - news_; }
  long mallocs() const { return static_cast<long>(ubsrl::testing::MallocCount()) - mallocs_; }

 private:
  long news_ = static_cast<long>(ubsrl::testing::NewCount());
  long mallocs_ = static_cast<long>(ubsrl::testing::MallocCount());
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

  explicit Learner(Rng* rng, Precision precision = Precision::kFp32)
      : x(RandomMatrix(rng, kObs + kAct, kBatch)) {
    InitUniformFanIn(rng, &critic);
    InitUniformFanIn(rng, &actor);
    InitUniformFanIn(rng, &lyapunov);
    HardUpdate(critic, &target_critic);
    for (Mlp* net : {&critic, &target_critic, &actor, &lyapunov}) net->set_precision(precision);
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
  if (ubsrl::testing::CountsMalloc()) CHECK(counter.mallocs() > 0);
  CHECK(counter.news() == 0);
}

TEST_CASE("Training steps allocate nothing after construction at the max batch",
          "[nn][allocation]") {
  Rng rng(71);
  Learner learner(&rng);
  const Vector actor0 = learner.actor.parameters(), lyapunov0 = learner.lyapunov.parameters();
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
  // The steps did train (the critic sits at its fixed point: its target is its own copy).
  CHECK(learner.actor.parameters() != actor0);
  CHECK(learner.lyapunov.parameters() != lyapunov0);
  CHECK(learner.actor.parameters().allFinite());
  CHECK(learner.lyapunov.parameters().allFinite());
}

TEST_CASE("bf16 training steps allocate no buffers once each product shape has run",
          "[nn][allocation][bf16]") {
  // bf16_gemm.h, native: the first product of each shape builds its oneDNN primitive and grows the
  // operand buffers. After that only oneDNN's execute allocates: the small maps it builds
  // of each call's arguments (measured: 6 per product, 48 with accumulation). The count
  // per step is therefore the same every step (nothing grows) and bounded.
  Rng rng(73);
  Learner learner(&rng, Precision::kBf16);
  const Vector actor0 = learner.actor.parameters(), lyapunov0 = learner.lyapunov.parameters();
  learner.Step(kBatch);
  std::vector<long> per_step;
  per_step.reserve(5);
  for (int i = 0; i < 5; ++i) {
    const AllocationCounter counter;
    learner.Step(kBatch);
    per_step.push_back(counter.news() + counter.mallocs());
  }
  for (long n : per_step) CHECK(n == per_step[0]);
  CHECK(per_step[0] < 2000);
  // Without AVX512-BF16 the products are emulated in the fp32 kernel: nothing at all.
  if (!Bf16Supported() && ubsrl::testing::CountsMalloc()) CHECK(per_step[0] == 0);
  CHECK(learner.actor.parameters() != actor0);
  CHECK(learner.lyapunov.parameters() != lyapunov0);
  CHECK(learner.actor.parameters().allFinite());
  CHECK(learner.lyapunov.parameters().allFinite());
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
    if (ubsrl::testing::CountsMalloc()) CHECK(counter.mallocs() > 0);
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
