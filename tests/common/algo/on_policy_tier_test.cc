// The on-policy tier (on_policy_tier.h): finite-difference checks of PPO's clipped surrogate
// (with entropy) and of the value loss, the multiplier's direction, PPO's KL early stop, the
// direction an update moves the policy on a rollout whose reward and cost depend on the
// action, CPO's line search within the trust region and its infeasible-recovery step, and a
// checkpoint round trip.
#include "common/algo/on_policy_tier.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "common/algo/transition.h"
#include "common/rng.h"

namespace ubsrl::algo {
namespace {

const EnvDims kDims{.robots = 2, .obs = 4, .state = 6, .action = 2};

proto::AlgorithmConfig Config(const std::string& algo) {
  proto::AlgorithmConfig c;
  c.set_algo(algo);
  for (auto* n : {c.mutable_actor(), c.mutable_critic()}) {
    n->add_hidden(16);
    n->set_activation("tanh");
  }
  c.set_minibatch_size(64);
  c.set_update_iters(10);
  c.set_actor_lr(3e-3);
  c.set_critic_lr(1e-3);
  c.set_max_grad_norm(40);
  c.set_lagrange_init(1.0);
  c.set_lagrange_lr(0.035);
  c.set_target_kl(0.02);
  c.set_cost_limit(25);
  c.set_cg_iters(15);
  c.set_cg_damping(0.1);
  c.set_line_search_steps(15);
  return c;
}

// A rollout acted by `tier`'s own policy from random observations; robot i's reward is its
// first action component a_i0 and its cost is [a_i0 > 0]; every row cut (no successor).
struct ActedRollout {
  ActedRollout(OnPolicyTier& tier, int n, uint64_t seed)
      : layout(kDims), rows(layout.width, n), weights(nn::Vector::Ones(n)), successor(n, -1) {
    Rng rng(seed);
    std::vector<float> s(kDims.state), s2(kDims.state), o(kDims.robots * kDims.obs), o2(o.size()),
        a(kDims.robots * kDims.action), r(kDims.robots), c(kDims.robots), e(kDims.robots, 0.0f);
    std::vector<Tier> tiers(kDims.robots, Tier::kEvolution);
    for (int b = 0; b < n; ++b) {
      for (auto* v : {&s, &s2, &o, &o2}) {
        for (float& x : *v) x = static_cast<float>(rng.Uniform(-1, 1));
      }
      for (int i = 0; i < kDims.robots; ++i) {
        tier.Policy(i, std::span(o).subspan(i * kDims.obs, kDims.obs), /*sample=*/true, rng,
                    std::span(a).subspan(i * kDims.action, kDims.action));
        r[i] = a[i * kDims.action];
        c[i] = a[i * kDims.action] > 0 ? 1.0f : 0.0f;
      }
      PackTransition(layout,
                     {.state = s,
                      .next_state = s2,
                      .obs = o,
                      .next_obs = o2,
                      .actions = a,
                      .rewards = r,
                      .costs = c,
                      .triggers = e,
                      .next_triggers = e,
                      .done = false,
                      .tiers = tiers},
                     std::span(rows.col(b).data(), layout.width));
      obs.push_back(o);
    }
  }
  Rollout view() const {
    return {.batch = {.layout = &layout,
                      .data = nn::ConstMatrixMap(rows.data(), rows.rows(), rows.cols()),
                      .weights = nn::ConstVectorMap(weights.data(), weights.size())},
            .successor = successor};
  }
  // Robot i's mean deterministic first action component over the rollout's observations.
  double MeanFirstAction(OnPolicyTier& tier, int i) const {
    Rng unused(0);
    double sum = 0;
    std::vector<float> a(kDims.action);
    for (const std::vector<float>& o : obs) {
      tier.Policy(i, std::span(o).subspan(i * kDims.obs, kDims.obs), false, unused, a);
      sum += a[0];
    }
    return sum / static_cast<double>(obs.size());
  }

  TransitionLayout layout;
  nn::Matrix rows;
  nn::Vector weights;
  std::vector<int32_t> successor;
  std::vector<std::vector<float>> obs;
};

double Metric(const OnPolicyTier& tier, const std::string& name) {
  std::vector<algo::Metric> m;
  tier.AppendMetrics(&m);
  for (const algo::Metric& x : m) {
    if (x.name == name) return x.value;
  }
  FAIL("no metric " << name);
  return 0;
}

// Central differences in float of `loss` over every parameter of `net` against the gradient
// the analytic pass left in net's gradients. h = 1e-2: float rounding ~1e-5, curvature ~1e-4.
template <typename Loss>
void CheckAgainstDifferences(nn::Mlp& net, const Loss& loss) {
  net.ZeroGrad();
  loss(/*backward=*/true);
  const nn::Vector analytic = net.gradients();
  const float h = 1e-2f;
  int checked = 0;
  for (nn::Index k = 0; k < net.parameter_count(); ++k) {
    const float keep = net.parameters()(k);
    net.parameters()(k) = keep + h;
    const double up = loss(false);
    net.parameters()(k) = keep - h;
    const double down = loss(false);
    net.parameters()(k) = keep;
    const double numerical = (up - down) / (2 * h);
    INFO("parameter " << k << ": analytic " << analytic(k) << ", numerical " << numerical);
    CHECK(std::abs(analytic(k) - numerical) <= 2e-3 + 0.02 * std::abs(numerical));
    ++checked;
  }
  CHECK(checked == net.parameter_count());
  net.ZeroGrad();
}

TEST_CASE("PPO's clipped surrogate with entropy matches central differences") {
  proto::AlgorithmConfig c = Config("ppo_lag");
  c.set_entropy_coef(0.05);
  Rng init(1);
  OnPolicyTier tier(kDims, c, OnPolicyMethod::kPpoLag, init);
  const int m = 24;
  Rng rng(2);
  nn::Matrix obs = nn::Matrix::Random(kDims.obs, m), u(kDims.action, m);
  for (nn::Index k = 0; k < u.size(); ++k) u.data()[k] = static_cast<float>(rng.Normal());
  // Old log-probabilities = current ones shifted so ratios sit inside (0.95, 1.05) and well
  // outside the clip on both sides (0.61, 1.65): away from the kinks at 1 -+ 0.2.
  auto out = tier.actor(0).Forward(obs);
  std::vector<float> adv(m), old(m);
  const float shifts[] = {0.05f, -0.05f, 0.5f, -0.5f};
  for (int b = 0; b < m; ++b) {
    float lp = 0;
    for (int j = 0; j < kDims.action; ++j) {
      lp += GaussianAt(u(j, b), out(j, b), out(kDims.action + j, b)).log_prob;
    }
    old[b] = lp + shifts[b % 4];
    adv[b] = static_cast<float>(rng.Uniform(-2, 2));
  }
  CheckAgainstDifferences(tier.actor(0), [&](bool backward) {
    return tier.SurrogateLoss(0, obs, u, adv, old, backward);
  });
}

TEST_CASE("The value loss matches central differences") {
  Rng init(3);
  OnPolicyTier tier(kDims, Config("ppo_lag"), OnPolicyMethod::kPpoLag, init);
  nn::Matrix state = nn::Matrix::Random(kDims.state, 20), scratch;
  std::vector<float> targets(20);
  for (int b = 0; b < 20; ++b) targets[b] = 0.1f * b - 1.0f;
  CheckAgainstDifferences(tier.value(1), [&](bool backward) {
    return OnPolicyTier::ValueLoss(tier.value(1), state, targets, backward, &scratch);
  });
}

TEST_CASE("PPO-Lag's multiplier rises with episode cost over the limit and falls under it") {
  for (const double cost : {100.0, 0.0}) {
    Rng init(4);
    OnPolicyTier tier(kDims, Config("ppo_lag"), OnPolicyMethod::kPpoLag, init);
    ActedRollout data(tier, 128, 5);
    const double before = tier.lambda();
    const std::vector<double> costs = {cost, cost};
    tier.OnEpisodeEnd(costs);
    Rng rng(6);
    tier.Update(data.view(), rng);
    INFO("episode cost " << cost);
    // Adam's first step moves by the learning rate, whatever the gradient's size.
    CHECK(tier.lambda() == Approx(before + (cost > 25 ? 0.035 : -0.035)).epsilon(1e-6));
    CHECK(Metric(tier, "episode_cost") == cost);
  }
}

TEST_CASE("PPO-Lag's multiplier stays at 0 under the limit") {
  proto::AlgorithmConfig c = Config("ppo_lag");
  c.set_lagrange_init(0.01);
  Rng init(4);
  OnPolicyTier tier(kDims, c, OnPolicyMethod::kPpoLag, init);
  ActedRollout data(tier, 64, 5);
  const std::vector<double> costs = {0.0, 0.0};
  tier.OnEpisodeEnd(costs);
  Rng rng(6);
  tier.Update(data.view(), rng);
  CHECK(tier.lambda() == 0.0);
}

TEST_CASE("PPO raises the action the reward pays for, and stops its epochs at target_kl") {
  proto::AlgorithmConfig c = Config("ppo_lag");
  c.set_lagrange_init(0.0);
  Rng init(7);
  OnPolicyTier tier(kDims, c, OnPolicyMethod::kPpoLag, init);
  ActedRollout data(tier, 512, 8);
  const double before0 = data.MeanFirstAction(tier, 0), before1 = data.MeanFirstAction(tier, 1);
  Rng rng(9);
  tier.Update(data.view(), rng);
  CHECK(data.MeanFirstAction(tier, 0) > before0 + 0.05);
  CHECK(data.MeanFirstAction(tier, 1) > before1 + 0.05);
  CHECK(Metric(tier, "kl") > 0.0);

  // A tiny target: the first epoch already exceeds it, so each robot runs exactly one.
  proto::AlgorithmConfig tight = c;
  tight.set_target_kl(1e-9);
  Rng init2(7);
  OnPolicyTier one(kDims, tight, OnPolicyMethod::kPpoLag, init2);
  ActedRollout data2(one, 256, 8);
  Rng rng2(9);
  one.Update(data2.view(), rng2);
  CHECK(Metric(one, "ppo_epochs") == 1.0);
  // A loose one: every epoch runs.
  proto::AlgorithmConfig loose = c;
  loose.set_target_kl(1e9);
  Rng init3(7);
  OnPolicyTier all(kDims, loose, OnPolicyMethod::kPpoLag, init3);
  ActedRollout data3(all, 256, 8);
  Rng rng3(9);
  all.Update(data3.view(), rng3);
  CHECK(Metric(all, "ppo_epochs") == 10.0);
}

TEST_CASE("CPO under its cost limit improves the reward surrogate within the trust region") {
  Rng init(10);
  OnPolicyTier tier(kDims, Config("cpo"), OnPolicyMethod::kCpo, init);
  ActedRollout data(tier, 512, 11);
  const std::vector<double> costs = {0.0, 0.0};  // far under the limit of 25
  tier.OnEpisodeEnd(costs);
  const double before = data.MeanFirstAction(tier, 0);
  Rng rng(12);
  tier.Update(data.view(), rng);
  CHECK(tier.last_cpo_case() >= 2);  // feasible
  CHECK(Metric(tier, "step_fraction") > 0.0);
  CHECK(Metric(tier, "kl") > 0.0);
  CHECK(Metric(tier, "kl") <= 0.02);
  CHECK(Metric(tier, "actor_loss") < 0.0);  // -(reward surrogate gain)
  CHECK(data.MeanFirstAction(tier, 0) > before);
}

TEST_CASE("CPO far over its limit takes the recovery step, lowering the costly action") {
  proto::AlgorithmConfig c = Config("cpo");
  c.set_cost_limit(0.0);
  Rng init(13);
  OnPolicyTier tier(kDims, c, OnPolicyMethod::kCpo, init);
  ActedRollout data(tier, 512, 14);
  // One episode over the whole rollout with a huge cost: c = 5000 / 512 per step, so no
  // point of the trust region is feasible (case 0).
  const std::vector<double> costs = {5000.0, 5000.0};
  tier.OnEpisodeEnd(costs);
  const double before0 = data.MeanFirstAction(tier, 0), before1 = data.MeanFirstAction(tier, 1);
  Rng rng(15);
  tier.Update(data.view(), rng);
  CHECK(tier.last_cpo_case() == 0);
  // The cost is paid for a_i0 > 0, the reward for a large a_i0: recovery ignores the reward.
  CHECK(data.MeanFirstAction(tier, 0) < before0);
  CHECK(data.MeanFirstAction(tier, 1) < before1);
  CHECK(Metric(tier, "kl") <= c.target_kl());
}

TEST_CASE("A terminal s' is absorbing for the cost value: its cost repeats in the GAE target") {
  // gamma_cost_lag = 0.9 and every row a terminal step costing 1: the cost value target is
  // 1 / (1 - 0.9) = 10 (common/algo/transition.h), where a cost counted once gives 1. The
  // reward stream does not bootstrap there: reward 0 keeps the value at 0.
  for (const std::string algo : {"ppo_lag", "cpo"}) {
    proto::AlgorithmConfig c = Config(algo);
    c.set_gamma_cost_lag(0.9);
    c.set_critic_lr(1e-2);
    c.set_actor_lr(1e-9);
    Rng init(3);
    OnPolicyTier tier(kDims, c, algo == "cpo" ? OnPolicyMethod::kCpo : OnPolicyMethod::kPpoLag,
                      init);
    ActedRollout rollout(tier, 256, 11);
    for (int b = 0; b < 256; ++b) {
      rollout.rows(rollout.layout.done, b) = 1;
      for (int i = 0; i < kDims.robots; ++i) {
        rollout.rows(rollout.layout.reward + i, b) = 0;
        rollout.rows(rollout.layout.cost + i, b) = 1;
      }
    }
    Rng rng(4);
    for (int u = 0; u < 60; ++u) tier.Update(rollout.view(), rng);
    const Batch batch = rollout.view().batch;
    for (int i = 0; i < kDims.robots; ++i) {
      auto cv = tier.cost_value(i).Forward(batch.state());
      auto v = tier.value(i).Forward(batch.state());
      INFO(algo << ", robot " << i);
      CHECK(cv.mean() == Approx(10.0).epsilon(0.1));
      CHECK(v.mean() == Approx(0.0).margin(0.3));
    }
  }
}

TEST_CASE("The on-policy tier's checkpoint restores its policy and multiplier exactly") {
  Rng init(16);
  OnPolicyTier tier(kDims, Config("ppo_lag"), OnPolicyMethod::kPpoLag, init);
  ActedRollout data(tier, 128, 17);
  const std::vector<double> costs = {40.0, 40.0};
  tier.OnEpisodeEnd(costs);
  Rng rng(18);
  tier.Update(data.view(), rng);
  tier.OnEpisodeEnd(costs);  // an episode since the update: checkpointed too
  proto::AlgorithmState state;
  tier.Save(&state);
  Rng init2(99);
  OnPolicyTier back(kDims, Config("ppo_lag"), OnPolicyMethod::kPpoLag, init2);
  REQUIRE(back.Load(state).ok());
  CHECK(back.lambda() == tier.lambda());
  for (int i = 0; i < kDims.robots; ++i) {
    CHECK(back.actor(i).parameters() == tier.actor(i).parameters());
    CHECK(back.value(i).parameters() == tier.value(i).parameters());
    CHECK(back.cost_value(i).parameters() == tier.cost_value(i).parameters());
  }
  // Both continue alike: the same next update from the same data and stream.
  Rng r1(19), r2(19);
  tier.Update(data.view(), r1);
  back.Update(data.view(), r2);
  CHECK(back.actor(0).parameters() == tier.actor(0).parameters());
  CHECK(back.lambda() == tier.lambda());
}

}  // namespace
}  // namespace ubsrl::algo
