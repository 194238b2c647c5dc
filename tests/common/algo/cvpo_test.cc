// CVPO (cvpo_dual.h, cvpo_tier.h): the E-step dual's gradient against central differences, its
// solution's KL budget and cost bound, the multiplier's direction, the M-step loss against
// central differences, and an update on a batch whose reward and cost depend on the action.
#include <catch2/catch.hpp>
#include <cmath>
#include <utility>
#include <vector>

#include "common/algo/cvpo_dual.h"
#include "common/algo/cvpo_tier.h"
#include "common/algo/transition.h"
#include "common/rng.h"

namespace ubsrl::algo {
namespace {

// K = 8 samples at each of B = 16 states: Q rises with sample index, Q_C too (the better
// actions cost more), with some noise.
struct DualProblem {
  DualProblem(double epsilon, double epsilon_cost) {
    Rng rng(1);
    for (int b = 0; b < 16; ++b) {
      for (int k = 0; k < 8; ++k) {
        q.push_back(static_cast<float>(k + rng.Uniform(-0.3, 0.3)));
        q_cost.push_back(static_cast<float>(0.5 * k + rng.Uniform(-0.1, 0.1)));
      }
    }
    in = {.q = q, .q_cost = q_cost, .samples = 8, .epsilon = epsilon, .epsilon_cost = epsilon_cost};
  }
  // Mean over states of KL(w || uniform) and E_w[Q_C].
  void Stats(const CvpoDual& x, double* kl, double* cost) const {
    std::vector<float> w(q.size());
    CvpoWeights(in, x, w);
    *kl = *cost = 0;
    for (size_t c = 0; c < w.size(); ++c) {
      if (w[c] > 0) *kl += w[c] * std::log(w[c] * 8.0) / 16.0;
      *cost += w[c] * q_cost[c] / 16.0;
    }
  }
  std::vector<float> q, q_cost;
  CvpoDualInput in;
};

TEST_CASE("CVPO's dual gradient matches central differences") {
  const DualProblem p(0.1, 1.0);
  for (const CvpoDual x :
       {CvpoDual{.eta = 0.7, .lambda = 0.3}, CvpoDual{.eta = 2.5, .lambda = 1.7}}) {
    double ge = 0, gl = 0;
    CvpoDualValue(p.in, x, &ge, &gl);
    const double h = 1e-5;
    const double ne = (CvpoDualValue(p.in, {x.eta + h, x.lambda}, nullptr, nullptr) -
                       CvpoDualValue(p.in, {x.eta - h, x.lambda}, nullptr, nullptr)) /
                      (2 * h);
    const double nl = (CvpoDualValue(p.in, {x.eta, x.lambda + h}, nullptr, nullptr) -
                       CvpoDualValue(p.in, {x.eta, x.lambda - h}, nullptr, nullptr)) /
                      (2 * h);
    CHECK(ge == Approx(ne).epsilon(1e-4).margin(1e-6));
    CHECK(gl == Approx(nl).epsilon(1e-4).margin(1e-6));
  }
}

TEST_CASE("CVPO's E-step spends its KL budget and holds the cost bound") {
  // A loose cost bound: lambda goes to 0 and the weights' KL from pi is epsilon.
  const DualProblem loose(0.1, 100.0);
  const CvpoDual a = SolveCvpoDual(loose.in, {.eta = 1.0, .lambda = 1.0}, 200);
  double kl, cost;
  loose.Stats(a, &kl, &cost);
  CHECK(a.lambda == Approx(0.0).margin(1e-6));
  CHECK(kl == Approx(0.1).epsilon(0.05));
  // A binding bound (E_pi[Q_C] = 1.75, the unconstrained q's is higher): lambda > 0 and
  // E_q[Q_C] at the bound.
  const DualProblem tight(0.1, 1.5);
  const CvpoDual b = SolveCvpoDual(tight.in, {.eta = 1.0, .lambda = 0.0}, 500);
  tight.Stats(b, &kl, &cost);
  CHECK(b.lambda > 0.1);
  CHECK(cost == Approx(1.5).epsilon(0.02));
  CHECK(kl <= 0.1 * 1.05);
}

TEST_CASE("CVPO's multiplier rises when the expected cost is over its bound, falls under it") {
  // E_q[Q_C] lies in [0, 3.6] whatever the weights.
  const DualProblem over(0.1, 1.0), under(0.1, 10.0);
  const CvpoDual start{.eta = 1.0, .lambda = 0.5};
  CHECK(SolveCvpoDual(over.in, start, 1).lambda > 0.5);
  CHECK(SolveCvpoDual(under.in, start, 1).lambda < 0.5);
}

const EnvDims kDims{.robots = 2, .obs = 4, .state = 6, .action = 2};

proto::AlgorithmConfig Config() {
  proto::AlgorithmConfig c;
  c.set_algo("cvpo");
  c.set_batch_size(64);
  c.set_cvpo_samples(8);
  for (auto* n : {c.mutable_actor(), c.mutable_critic()}) {
    n->add_hidden(16);
    n->set_activation("tanh");  // smooth, for the central differences
  }
  c.set_episode_steps(100);
  c.set_cost_limit(5);
  return c;
}

// kRows one-step episodes (done = 1) of uniform random rows drawn from `rng`; robot i's reward
// and cost are reward_cost(a_i0), a {reward, cost} pair of its first action component.
struct OneStepRows {
  static constexpr int kRows = 64;
  template <typename RewardCost>
  OneStepRows(Rng& rng, RewardCost reward_cost)
      : layout(kDims), rows(layout.width, kRows), weights(nn::Vector::Ones(kRows)) {
    for (nn::Index k = 0; k < rows.size(); ++k) {
      rows.data()[k] = static_cast<float>(rng.Uniform(-1, 1));
    }
    for (int b = 0; b < kRows; ++b) {
      for (int i = 0; i < kDims.robots; ++i) {
        const auto [reward, cost] = reward_cost(rows(layout.action + i * kDims.action, b));
        rows(layout.reward + i, b) = reward;
        rows(layout.cost + i, b) = cost;
      }
      rows(layout.done, b) = 1;
    }
  }
  Batch batch() const {
    return {.layout = &layout,
            .data = nn::ConstMatrixMap(rows.data(), layout.width, kRows),
            .weights = nn::ConstVectorMap(weights.data(), kRows)};
  }
  TransitionLayout layout;
  nn::Matrix rows;
  nn::Vector weights;
};

TEST_CASE("CVPO's M-step loss matches central differences") {
  Rng init(2);
  CvpoTier tier(kDims, Config(), init);
  const int n = 12, K = 8;
  Rng rng(3);
  nn::Matrix obs = nn::Matrix::Random(kDims.obs, n), u(kDims.action, n * K);
  for (nn::Index k = 0; k < u.size(); ++k) u.data()[k] = static_cast<float>(rng.Normal());
  std::vector<float> w(n * K);
  for (int b = 0; b < n; ++b) {
    double sum = 0;
    for (int k = 0; k < K; ++k) sum += (w[b * K + k] = static_cast<float>(rng.Uniform(0.1, 1)));
    for (int k = 0; k < K; ++k) w[b * K + k] = static_cast<float>(w[b * K + k] / sum);
  }
  // Old heads away from the current ones, so both KL terms and their multipliers act.
  auto out = tier.actor(0).Forward(obs);
  const nn::Matrix mean_old = out.topRows(kDims.action).array() + 0.2f;
  const nn::Matrix raw_old = out.bottomRows(kDims.action).array() - 0.3f;
  // Non-zero multipliers: one update moves them off 0 (checked below); set through Load.
  proto::AlgorithmState state;
  tier.Save(&state);
  for (auto& s : *state.mutable_scalars()) {
    if (s.name() == "cvpo.0.alpha_mean") s.set_value(0.05);
    if (s.name() == "cvpo.0.alpha_std") s.set_value(3.0);
  }
  REQUIRE(tier.Load(state).ok());
  REQUIRE(tier.alpha_std(0) == 3.0);
  nn::Mlp& actor = tier.actor(0);
  double klm, kls;
  actor.ZeroGrad();
  tier.MStepLoss(0, obs, u, w, mean_old, raw_old, true, &klm, &kls);
  CHECK(klm > 0);
  CHECK(kls > 0);
  const nn::Vector analytic = actor.gradients();
  const float h = 1e-2f;
  for (nn::Index k = 0; k < actor.parameter_count(); ++k) {
    const float keep = actor.parameters()(k);
    actor.parameters()(k) = keep + h;
    const double up = tier.MStepLoss(0, obs, u, w, mean_old, raw_old, false, &klm, &kls);
    actor.parameters()(k) = keep - h;
    const double down = tier.MStepLoss(0, obs, u, w, mean_old, raw_old, false, &klm, &kls);
    actor.parameters()(k) = keep;
    const double numerical = (up - down) / (2 * h);
    INFO("parameter " << k);
    CHECK(std::abs(analytic(k) - numerical) <= 2e-3 + 0.02 * std::abs(numerical));
  }
}

TEST_CASE("A CVPO update raises the action the reward pays for when cost is cheap") {
  proto::AlgorithmConfig c = Config();
  c.set_cost_limit(1e6);  // never binding
  Rng init(4);
  CvpoTier tier(kDims, c, init);
  Rng rng(5);
  // Reward for a large first action, no cost; one-step episodes: Q = r.
  const OneStepRows rows(rng, [](float a0) { return std::pair{a0, 0.0f}; });
  const Batch batch = rows.batch();
  const int n = OneStepRows::kRows;
  auto mean_first = [&] {
    double sum = 0;
    std::vector<float> a(kDims.action);
    Rng unused(0);
    for (int b = 0; b < n; ++b) {
      tier.Policy(0, std::span(batch.obs(0).col(b).data(), kDims.obs), false, unused, a);
      sum += a[0];
    }
    return sum / n;
  };
  const double before = mean_first();
  std::vector<float> priorities(n);
  for (int round = 0; round < 300; ++round) tier.Update(batch, priorities, rng);
  CHECK(mean_first() > before + 0.2);
  CHECK(tier.eta(0) > 0);
  CHECK(tier.lambda(0) == Approx(0.0).margin(1e-6));
  CHECK(tier.cost_bound() == Approx(1e6 * (1 - std::pow(0.99, 100)) / (0.01 * 100)));
}

TEST_CASE("A terminal s' is absorbing for CVPO's cost critic") {
  // gamma_cost_lag = 0.9 and one-step episodes costing 1 at their terminal step: Q^C = 10
  // (the cost repeats, common/algo/transition.h), not the 1 of a cost counted once.
  proto::AlgorithmConfig c = Config();
  c.set_gamma_cost_lag(0.9);
  c.set_critic_lr(3e-3);
  c.set_actor_lr(1e-12);
  Rng init(4);
  CvpoTier tier(kDims, c, init);
  Rng rng(5);
  const OneStepRows one_step(rng, [](float) { return std::pair{0.0f, 1.0f}; });
  const Batch batch = one_step.batch();
  const nn::Matrix& rows = one_step.rows;
  const TransitionLayout& layout = one_step.layout;
  const int n = OneStepRows::kRows;
  std::vector<float> priorities(n);
  for (int round = 0; round < 2000; ++round) tier.Update(batch, priorities, rng);
  const int joint = kDims.state + kDims.robots * kDims.action;
  for (int i = 0; i < kDims.robots; ++i) {
    double mean = 0;
    for (int b = 0; b < n; ++b) {
      nn::Vector x(joint);
      x << rows.block(layout.state, b, kDims.state, 1),
          rows.block(layout.action, b, kDims.robots * kDims.action, 1);
      mean += tier.cost_critic(i).Forward(nn::ConstMatrixMap(x.data(), joint, 1))(0, 0) / n;
    }
    INFO("robot " << i);
    CHECK(mean == Approx(10.0).epsilon(0.1));
  }
}

}  // namespace
}  // namespace ubsrl::algo
