// The multiplier of TD3-Lag and SAC-Lag (lagrangian.h): Adam's step against a hand computation,
// the episode window, the projection, and its checkpoint.
#include "common/algo/lagrangian.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "common/algo/networks.h"

namespace ubsrl::algo {
namespace {

proto::AlgorithmConfig MultiplierConfig(int window) {
  proto::AlgorithmConfig c;
  c.set_lagrange_lr(0.1);
  c.set_lagrange_init(0.5);
  c.set_lagrange_window(window);
  c.set_cost_limit(25.0);
  c.set_lambda_max(100.0);
  return c;
}

TEST_CASE("ScalarAdam takes PyTorch's Adam steps") {
  ScalarAdam adam;
  // Step 1: m^ = g, v^ = g^2, so the step is -lr g / |g|, whatever |g|.
  CHECK(adam.Step(300.0, 0.1) == Approx(-0.1));
  // Step 2 by hand: m = 0.9 * 30 + 0.1 * (-100) = 17, v = 0.999 * 90 + 0.001 * 1e4 = 99.91,
  // m^ = 17 / 0.19, v^ = 99.91 / 0.001999.
  const double m_hat = 17.0 / (1 - 0.81), v_hat = 99.91 / (1 - 0.999 * 0.999);
  CHECK(adam.Step(-100.0, 0.1) == Approx(-0.1 * m_hat / (std::sqrt(v_hat) + 1e-8)));
  CHECK(adam.t == 2.0);
}

TEST_CASE("the multiplier steps on the mean cost of the last window episodes") {
  LagrangeMultiplier lambda(MultiplierConfig(/*window=*/3));
  lambda.Step();
  CHECK(lambda.value() == 0.5);  // no episode yet: lagrange_init
  CHECK(lambda.window_cost() == 0.0);
  // The episode cost is the mean over the robots.
  lambda.RecordEpisode(std::vector<double>{30.0, 90.0});
  CHECK(lambda.window_cost() == 60.0);
  CHECK(lambda.value() == 0.5);  // recording moves nothing
  lambda.Step();
  CHECK(lambda.value() == Approx(0.6));  // above the limit: up by lr
  lambda.RecordEpisode(std::vector<double>{0.0, 0.0});
  lambda.RecordEpisode(std::vector<double>{3.0, 3.0});
  CHECK(lambda.window_cost() == Approx(21.0));  // (60 + 0 + 3) / 3
  lambda.RecordEpisode(std::vector<double>{12.0, 12.0});
  CHECK(lambda.window_cost() == Approx(5.0));  // the first episode left: (0 + 3 + 12) / 3
  for (int k = 0; k < 200; ++k) lambda.Step();
  CHECK(lambda.value() == 0.0);  // below the limit: down, and projected onto lambda >= 0
  for (int k = 0; k < 3; ++k) lambda.RecordEpisode(std::vector<double>{1e6, 1e6});
  for (int k = 0; k < 2000; ++k) lambda.Step();
  CHECK(lambda.value() == 100.0);  // ... and onto lambda <= lambda_max
}

TEST_CASE("a restored multiplier takes the same steps as the one saved") {
  LagrangeMultiplier a(MultiplierConfig(/*window=*/4));
  CheckpointParts parts_a;
  a.AddTo("x.lagrange", /*with_schedule=*/true, &parts_a);
  for (double c : {80.0, 10.0, 40.0, 5.0, 70.0}) {
    a.RecordEpisode(std::vector<double>{c});
    a.Step();
  }
  proto::AlgorithmState state;
  SaveParts(parts_a, &state);
  CHECK(state.scalars_size() == 1 + 4 + 4);  // lambda, m, v, t, episodes, 4 window slots

  LagrangeMultiplier b(MultiplierConfig(/*window=*/4));
  CheckpointParts parts_b;
  b.AddTo("x.lagrange", /*with_schedule=*/true, &parts_b);
  REQUIRE(LoadParts(state, parts_b).ok());
  CHECK(b.value() == a.value());
  CHECK(b.window_cost() == a.window_cost());
  for (double c : {0.0, 90.0, 30.0}) {
    a.RecordEpisode(std::vector<double>{c});
    b.RecordEpisode(std::vector<double>{c});
    a.Step();
    b.Step();
    CHECK(b.value() == a.value());
  }

  // A checkpoint of the lambda alone (a tier without a cost critic) does not restore one
  // with its schedule: the missing moment is named.
  proto::AlgorithmState bare;
  CheckpointParts parts_bare;
  a.AddTo("x.lagrange", /*with_schedule=*/false, &parts_bare);
  SaveParts(parts_bare, &bare);
  CHECK(bare.scalars_size() == 1);
  const absl::Status s = LoadParts(bare, parts_b);
  CHECK(absl::IsInvalidArgument(s));
  CHECK_THAT(std::string(s.message()), Catch::Contains("x.lagrange_m"));
}

}  // namespace
TEST_CASE("the cost critic's target bootstraps where s' goes on and is absorbing where it ends") {
  // y_c = c + gamma_c Q_c'(s', a') at a live s', c / (1 - gamma_c) at a terminal one
  // (common/algo/transition.h): checked column by column against Q_c' on the batch, with
  // both kinds of row and two costs in one batch.
  const EnvDims dims{.robots = 1, .obs = 3, .state = 4, .action = 2};
  const TransitionLayout layout(dims);
  constexpr int n = 8;
  constexpr float gamma_c = 0.9f;
  proto::NetworkConfig net;
  net.add_hidden(8);
  Rng rng(3);
  const int joint = dims.state + dims.action;
  nn::Mlp qc = MakeNet(joint, net, 1, nn::Activation::kIdentity, n, rng);
  nn::Mlp qc_target = MakeNet(joint, net, 1, nn::Activation::kIdentity, n, rng);
  nn::Matrix rows(layout.width, n);
  for (nn::Index k = 0; k < rows.size(); ++k) {
    rows.data()[k] = static_cast<float>(rng.Uniform(-1, 1));
  }
  for (int b = 0; b < n; ++b) {
    rows(layout.done, b) = b % 2 == 0 ? 1.0f : 0.0f;
    rows(layout.cost, b) = b % 4 < 2 ? 1.0f : 0.0f;
  }
  const nn::Vector weights = nn::Vector::Ones(n);
  const Batch batch{.layout = &layout,
                    .data = nn::ConstMatrixMap(rows.data(), layout.width, n),
                    .weights = nn::ConstVectorMap(weights.data(), n)};
  JointInput in(dims.state, dims.robots, dims.action, n),
      next_in(dims.state, dims.robots, dims.action, n);
  in.SetState(batch.state());
  in.SetActions(batch.actions());
  next_in.SetState(batch.next_state());
  nn::Matrix next_actions = nn::Matrix::Constant(dims.action, n, 0.25f);
  next_in.SetActions(next_actions);
  std::vector<float> target(n), grad(n), td(n);
  FitCostCritic(batch, 0, gamma_c, in, next_in, &qc, &qc_target, target, grad, td);
  auto bootstrap = qc_target.Forward(next_in.view());
  for (int b = 0; b < n; ++b) {
    const float c = rows(layout.cost, b);
    INFO("column " << b);
    if (b % 2 == 0) {
      CHECK(target[b] == Approx(c / (1.0f - gamma_c)));
    } else {
      CHECK(target[b] == Approx(c + gamma_c * bootstrap(0, b)));
    }
  }
}

}  // namespace ubsrl::algo
