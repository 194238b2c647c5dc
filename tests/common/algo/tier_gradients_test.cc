// Finite-difference checks of every algorithm tier's critic and actor losses: the gradient
// an update leaves in a network (gradient-check mode: no optimizer step, no target or
// multiplier move) must match central differences of the loss the update reports.
// Method: along a random unit direction d in one network's parameters, compare g . d with
// (F(theta + h d) - F(theta - h d)) / 2h, h = 1e-3, F evaluated by re-running the update
// with the same random draws. Float32 throughout, so the tolerance is 3% + 2e-3 absolute.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <vector>

#include "common/algo/evolution_tier.h"
#include "common/algo/recovery_tier.h"
#include "common/algo/sac_tier.h"
#include "common/algo/transition.h"
#include "common/rng.h"

namespace ubsrl::algo {
namespace {

constexpr int kBatch = 24;
const EnvDims kDims{.robots = 2, .obs = 5, .state = 7, .action = 2};

proto::AlgorithmConfig SmallConfig() {
  proto::AlgorithmConfig c;
  c.set_batch_size(kBatch);
  c.set_max_grad_norm(0);
  for (auto* n : {c.mutable_actor(), c.mutable_critic(), c.mutable_lyapunov()}) {
    n->add_hidden(16);
    n->add_hidden(16);
  }
  c.set_lyapunov_features(4);
  c.set_lagrange_init(0.7);
  c.set_lambda_init(0.8);
  return c;
}

// A batch of random transitions in the row layout.
struct RandomBatch {
  explicit RandomBatch(uint64_t seed) : layout(kDims), data(layout.width, kBatch), w(kBatch) {
    Rng rng(seed);
    for (int b = 0; b < kBatch; ++b) {
      for (int r = 0; r < layout.width; ++r) data(r, b) = static_cast<float>(rng.Uniform(-1, 1));
      for (int i = 0; i < kDims.robots; ++i) {
        data(layout.cost + i, b) = rng.Uniform() < 0.4 ? 1.0f : 0.0f;
        data(layout.trigger + i, b) = static_cast<float>(rng.Uniform());
        data(layout.next_trigger + i, b) = static_cast<float>(rng.Uniform());
      }
      data(layout.done, b) = rng.Uniform() < 0.2 ? 1.0f : 0.0f;
      w(b) = static_cast<float>(rng.Uniform(0.3, 1.0));
    }
  }
  Batch view() const {
    return {&layout, nn::ConstMatrixMap(data.data(), layout.width, kBatch),
            nn::ConstVectorMap(w.data(), kBatch)};
  }
  TransitionLayout layout;
  nn::Matrix data;
  nn::Vector w;
};

// Checks d(loss)/d(net params) . d against central differences; `run` performs one
// gradient-check-mode update (from zeroed gradients) and returns the reported loss;
// `scale` is d(loss)/d(this network's own loss term).
void CheckDirectional(nn::Mlp* net, const std::function<double()>& run, double scale) {
  net->ZeroGrad();
  run();
  const nn::Vector g = net->gradients();
  Rng rng(99);
  nn::Vector d(g.size());
  for (Eigen::Index k = 0; k < d.size(); ++k) d(k) = static_cast<float>(rng.Normal());
  d /= d.norm();
  const double analytic = g.cast<double>().dot(d.cast<double>()) * scale;
  const nn::Vector theta = net->parameters();
  const float h = 1e-3f;
  net->parameters() = theta + h * d;
  const double plus = run();
  net->parameters() = theta - h * d;
  const double minus = run();
  net->parameters() = theta;
  const double numeric = (plus - minus) / (2.0 * h);
  INFO("analytic " << analytic << " numeric " << numeric);
  CHECK(std::abs(analytic) > 1e-4);  // the check is not vacuous
  CHECK(std::abs(analytic - numeric) <= 2e-3 + 0.03 * std::abs(numeric));
}

// A recovery tier (and the evolution tier it reads) in gradient-check mode, with a random
// batch: the setup of the recovery-tier checks.
struct RecoveryCheck {
  RecoveryCheck(const proto::AlgorithmConfig& config, uint64_t init_seed, uint64_t batch_seed)
      : init(init_seed),
        evo(kDims, config, true, false, init),
        rec(kDims, config, &evo, init),
        batch(batch_seed),
        prio(kBatch) {
    rec.set_apply_updates(false);
  }
  // One update from zeroed gradients.
  void Update() {
    for (int i = 0; i < kDims.robots; ++i) {
      rec.lyapunov(i).ZeroGrad();
      rec.rho(i).ZeroGrad();
    }
    rec.Update(batch.view(), prio);
  }

  Rng init;
  EvolutionTier evo;
  RecoveryTier rec;
  RandomBatch batch;
  std::vector<float> prio;
};

}  // namespace

TEST_CASE("MATD3 twin-critic loss gradient", "[algo][gradient]") {
  Rng init(1);
  EvolutionTier tier(kDims, SmallConfig(), /*twin=*/true, /*cost_critic=*/false, init);
  tier.set_apply_updates(false);
  RandomBatch batch(2);
  std::vector<float> prio(kBatch);
  auto run = [&] {
    Rng rng(5);
    for (int i = 0; i < kDims.robots; ++i) {
      tier.critic(i).ZeroGrad();
      tier.critic2(i).ZeroGrad();
    }
    tier.UpdateCritics(batch.view(), prio, rng);
    return tier.critic_loss();
  };
  // critic_loss = (1/I) sum_i (L_i1 + L_i2).
  for (int i = 0; i < kDims.robots; ++i) {
    CheckDirectional(&tier.critic(i), run, 1.0 / kDims.robots);
    CheckDirectional(&tier.critic2(i), run, 1.0 / kDims.robots);
  }
}

TEST_CASE("MATD3 actor loss gradient through the centralised critic", "[algo][gradient]") {
  Rng init(3);
  EvolutionTier tier(kDims, SmallConfig(), true, false, init);
  tier.set_apply_updates(false);
  RandomBatch batch(4);
  auto run = [&] {
    for (int i = 0; i < kDims.robots; ++i) tier.actor(i).ZeroGrad();
    tier.UpdateActors(batch.view());
    return tier.actor_loss();
  };
  for (int i = 0; i < kDims.robots; ++i) CheckDirectional(&tier.actor(i), run, 1.0 / kDims.robots);
}

TEST_CASE("Simplified (single-critic) and Lagrangian cost-critic gradients", "[algo][gradient]") {
  Rng init(5);
  EvolutionTier single(kDims, SmallConfig(), /*twin=*/false, /*cost_critic=*/true, init);
  single.set_apply_updates(false);
  RandomBatch batch(6);
  std::vector<float> prio(kBatch);
  auto critic_run = [&] {
    Rng rng(7);
    single.critic(0).ZeroGrad();
    single.cost_critic(0).ZeroGrad();
    single.UpdateCritics(batch.view(), prio, rng);
    return single.critic_loss();
  };
  CheckDirectional(&single.critic(0), critic_run, 1.0 / kDims.robots);
  auto cost_run = [&] {
    Rng rng(7);
    single.critic(0).ZeroGrad();
    single.cost_critic(0).ZeroGrad();
    single.UpdateCritics(batch.view(), prio, rng);
    return single.cost_critic_loss();
  };
  CheckDirectional(&single.cost_critic(0), cost_run, 1.0 / kDims.robots);
}

TEST_CASE("Lyapunov critic loss gradient and non-negativity", "[algo][gradient]") {
  RecoveryCheck check(SmallConfig(), 7, 8);
  RecoveryTier& rec = check.rec;
  auto run = [&] {
    check.Update();
    return rec.lyapunov_loss();
  };
  for (int i = 0; i < kDims.robots; ++i)
    CheckDirectional(&rec.lyapunov(i), run, 1.0 / kDims.robots);
  // L = sum of squares: never negative, whatever the parameters.
  Rng rng(1);
  std::vector<float> s(kDims.state), a(kDims.robots * kDims.action);
  for (int k = 0; k < 200; ++k) {
    for (float& x : s) x = static_cast<float>(rng.Uniform(-3, 3));
    for (float& x : a) x = static_cast<float>(rng.Uniform(-1, 1));
    CHECK(rec.Lyapunov(k % kDims.robots, s, a) >= 0.0f);
  }
}

TEST_CASE("recovery objective (Eq. 17) gradient with both constraints", "[algo][gradient]") {
  RecoveryCheck check(SmallConfig(), 9, 10);
  RecoveryTier& rec = check.rec;
  auto run = [&] {
    check.Update();
    return rec.recovery_loss();
  };
  for (int i = 0; i < kDims.robots; ++i) CheckDirectional(&rec.rho(i), run, 1.0 / kDims.robots);
  // The evolution critic is read, never trained, by the recovery tier.
  CHECK(check.evo.critic(0).gradients().norm() == 0.0f);
}

TEST_CASE("recovery objective gradient with the smoothness term (CAPS)", "[algo][gradient]") {
  // The same objective plus w ||rho(o) - rho(o')||^2 where rho acts at s and s': its
  // gradient flows through both of rho's forward passes. w is large so that the term is a
  // third of the loss here (rho's outputs barely differ at initialisation), and a gradient
  // missing at either pass fails the directional check.
  double without = 0;
  for (const double w : {0.0, 200.0}) {
    proto::AlgorithmConfig c = SmallConfig();
    c.set_recovery_smoothness(w);
    RecoveryCheck check(c, 9, 10);
    RecoveryTier& rec = check.rec;
    auto run = [&] {
      check.Update();
      return rec.recovery_loss();
    };
    if (w == 0.0) {
      without = run();
      continue;
    }
    // The term is in the loss (same networks and batch as the w = 0 pass): its value
    // computed here from rho's outputs, per robot over its in-danger samples, times
    // 1 / (1 + lambda1 + lambda2) with both multipliers at their initial 0.8.
    const Batch b = check.batch.view();
    double expected = 0;
    for (int i = 0; i < kDims.robots; ++i) {
      double sum = 0;
      int acting = 0;
      for (int k = 0; k < kBatch; ++k) {
        if (b.trigger(i)(k) < 0.5f) continue;
        ++acting;
        if (b.done()(k) > 0.5f || b.next_trigger(i)(k) < 0.5f) continue;
        std::vector<float> o(kDims.obs), o2(kDims.obs), a(kDims.action), a2(kDims.action);
        for (int j = 0; j < kDims.obs; ++j) {
          o[j] = b.obs(i)(j, k);
          o2[j] = b.next_obs(i)(j, k);
        }
        rec.Policy(i, o, a);
        rec.Policy(i, o2, a2);
        for (int j = 0; j < kDims.action; ++j) sum += (a[j] - a2[j]) * (a[j] - a2[j]);
      }
      REQUIRE(acting > 0);
      expected += w * sum / acting / (1.0 + 0.8 + 0.8) / kDims.robots;
    }
    CHECK(expected > 1e-4);  // not vacuous
    CHECK(run() - without == Approx(expected).epsilon(1e-3).margin(1e-6));
    // ... and in the gradient.
    for (int i = 0; i < kDims.robots; ++i) CheckDirectional(&rec.rho(i), run, 1.0 / kDims.robots);
  }
}

TEST_CASE("SAC critic and reparameterised actor gradients", "[algo][gradient]") {
  Rng init(11);
  SacTier sac(kDims, SmallConfig(), /*cost_critic=*/false, init);
  sac.set_apply_updates(false);
  RandomBatch batch(12);
  std::vector<float> prio(kBatch);
  auto zero = [&] {
    for (int i = 0; i < kDims.robots; ++i) {
      sac.actor(i).ZeroGrad();
      sac.critic(i).ZeroGrad();
    }
  };
  auto critic_run = [&] {
    zero();
    Rng rng(13);
    sac.Update(batch.view(), prio, rng);
    return sac.critic_loss();
  };
  CheckDirectional(&sac.critic(0), critic_run, 1.0 / kDims.robots);
  auto actor_run = [&] {
    zero();
    Rng rng(13);
    sac.Update(batch.view(), prio, rng);
    return sac.actor_loss();
  };
  for (int i = 0; i < kDims.robots; ++i)
    CheckDirectional(&sac.actor(i), actor_run, 1.0 / kDims.robots);
}

}  // namespace ubsrl::algo
