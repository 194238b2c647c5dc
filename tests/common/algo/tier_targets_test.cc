// The Bellman targets where the tiers meet: what the Lyapunov critic regresses to at a
// terminal or a recovered s', and which target actor the evolution critic bootstraps from
// when a robot is in danger at s' (docs/design.md §4; recovery_tier.h, evolution_tier.h).
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "common/algo/evolution_tier.h"
#include "common/algo/recovery_tier.h"
#include "common/algo/transition.h"
#include "common/rng.h"

namespace ubsrl::algo {
namespace {

constexpr int kBatch = 16;
const EnvDims kDims{.robots = 1, .obs = 4, .state = 5, .action = 2};

proto::AlgorithmConfig Config() {
  proto::AlgorithmConfig c;
  c.set_batch_size(kBatch);
  for (auto* n : {c.mutable_actor(), c.mutable_critic(), c.mutable_lyapunov()}) {
    n->add_hidden(32);
    n->add_hidden(32);
  }
  c.set_lyapunov_lr(3e-3);
  c.set_tau(0.05);
  c.set_trigger_threshold(0.5);
  c.set_gamma_cost(0.9);
  return c;
}

// kBatch random transitions; every one has the given done flag, cost and triggers.
struct Rows {
  Rows(uint64_t seed, float done, float cost, float trigger, float next_trigger)
      : layout(kDims), data(layout.width, kBatch), w(kBatch) {
    Rng rng(seed);
    for (int b = 0; b < kBatch; ++b) {
      for (int r = 0; r < layout.width; ++r) data(r, b) = static_cast<float>(rng.Uniform(-1, 1));
      data(layout.done, b) = done;
      data(layout.cost, b) = cost;
      data(layout.trigger, b) = trigger;
      data(layout.next_trigger, b) = next_trigger;
    }
    w.setOnes();
  }
  Batch view() const {
    return {&layout, nn::ConstMatrixMap(data.data(), layout.width, kBatch),
            nn::ConstVectorMap(w.data(), kBatch)};
  }
  // L_0(s, a) of column b.
  float Lyapunov(RecoveryTier& rec, int b) const {
    std::vector<float> s(kDims.state), a(kDims.action);
    for (int k = 0; k < kDims.state; ++k) s[k] = data(layout.state + k, b);
    for (int k = 0; k < kDims.action; ++k) a[k] = data(layout.action + k, b);
    return rec.Lyapunov(0, s, a);
  }
  TransitionLayout layout;
  nn::Matrix data;
  nn::Vector w;
};

// The value of metric `name` in `rec`'s last update.
double MetricValue(const RecoveryTier& rec, const std::string& name) {
  std::vector<Metric> metrics;
  rec.AppendMetrics(&metrics);
  for (const Metric& m : metrics) {
    if (m.name == name) return m.value;
  }
  FAIL("no metric " << name);
  return 0;
}

// Fits the Lyapunov critic to `rows` for `updates` steps; returns the mean L(s, a).
// `feature_scale` multiplies the last layer of L and L' first (L = sum h^2 grows by its
// square); `first_clipped` receives the first update's fraction of bootstraps above the
// bound; `clip` is lyapunov_target_clip.
double FitLyapunov(const Rows& rows, int updates, float feature_scale = 1.0f,
                   double* first_clipped = nullptr, bool clip = false) {
  Rng init(5);
  proto::AlgorithmConfig config = Config();
  config.set_lyapunov_target_clip(clip);
  EvolutionTier evo(kDims, config, true, false, init);
  RecoveryTier rec(kDims, config, &evo, init);
  for (nn::Mlp* net : {&rec.lyapunov(0), &rec.lyapunov_target(0)}) {
    const int last = net->num_layers() - 1;
    net->weight(last) *= feature_scale;
    net->bias(last) *= feature_scale;
  }
  std::vector<float> prio(kBatch);
  for (int u = 0; u < updates; ++u) {
    rec.Update(rows.view(), prio);
    if (u == 0 && first_clipped != nullptr) *first_clipped = MetricValue(rec, "lyapunov_clipped");
  }
  double mean = 0;
  for (int b = 0; b < kBatch; ++b) mean += rows.Lyapunov(rec, b) / kBatch;
  return mean;
}

}  // namespace

TEST_CASE("a terminal s' is absorbing for the Lyapunov critic", "[algo][targets]") {
  // gamma_c = 0.9: a collision (signal 1, episode over) is worth 1 / (1 - 0.9) = 10, more
  // than any finite stay in the danger band; a recovered s' (trigger < m) is worth just its
  // own signal; the two differ only in the done flag and the next trigger.
  const double terminal = FitLyapunov(Rows(1, 1.0f, 1.0f, 0.9f, 1.0f), 3000);
  const double recovered = FitLyapunov(Rows(1, 0.0f, 0.0f, 0.9f, 0.3f), 3000);
  CHECK(terminal == Approx(10.0).epsilon(0.1));
  // lyapunov_on_trigger (the default): the signal is the next trigger, 0.3.
  CHECK(recovered == Approx(0.3).epsilon(0.15));
}

TEST_CASE("a terminal s' is absorbing for the TD3-Lag cost critic", "[algo][targets]") {
  // gamma_cost_lag = 0.9: a terminal step costing 1 is worth 1 / (1 - 0.9) = 10 (its cost
  // repeats, common/algo/transition.h); a terminal step costing 0 is worth 0. Counted once,
  // the first would be worth 1, and ending the episode the cheapest way to stay under a
  // cost limit.
  for (const float cost : {1.0f, 0.0f}) {
    proto::AlgorithmConfig c = Config();
    c.set_gamma_cost_lag(0.9);
    c.set_critic_lr(3e-3);
    c.set_actor_lr(1e-12);  // the actor held still
    Rng init(5);
    EvolutionTier evo(kDims, c, true, /*cost_critic=*/true, init);
    const Rows rows(1, /*done=*/1.0f, cost, 0.0f, 0.0f);
    std::vector<float> prio(kBatch);
    Rng rng(2);
    for (int u = 0; u < 3000; ++u) evo.Update(rows.view(), prio, rng);
    double mean = 0;
    const int joint = kDims.state + kDims.action;
    for (int b = 0; b < kBatch; ++b) {
      nn::Vector x(joint);
      x << rows.data.block(rows.layout.state, b, kDims.state, 1),
          rows.data.block(rows.layout.action, b, kDims.action, 1);
      mean += evo.cost_critic(0).Forward(nn::ConstMatrixMap(x.data(), joint, 1))(0, 0) / kBatch;
    }
    INFO("terminal cost " << cost);
    CHECK(mean == Approx(10.0 * cost).epsilon(0.1).margin(0.3));
  }
}

TEST_CASE("lyapunov_target_clip bounds the Lyapunov bootstrap by 1 / (1 - gamma_c)",
          "[algo][targets]") {
  // Robot in danger at s' with signal 1 forever: the true L is 1 / (1 - 0.9) = 10. L and L'
  // start near 10^4 (features x 30). Clipped, the target is <= 10 from the first update and
  // L comes down within 1,500 updates; unclipped, the target tracks L' and shrinks by only
  // (1 - tau (1 - gamma_c)) = 0.995 per update.
  const Rows stuck(3, 0.0f, 1.0f, 0.9f, 1.0f);
  double first_clipped = -1;
  const double scaled = FitLyapunov(stuck, 1500, 30.0f, &first_clipped, true);
  CHECK(first_clipped > 0.9);
  CHECK(scaled == Approx(10.0).epsilon(0.15));
  // lyapunov_target_clip off (the default): still far above 10 (measured 55).
  CHECK(FitLyapunov(stuck, 1500, 30.0f, nullptr, false) > 20.0);
  // Terminal rows do not bootstrap, so none of them counts as clipped.
  const Rows ended(3, 1.0f, 1.0f, 0.9f, 1.0f);
  double ended_clipped = -1;
  FitLyapunov(ended, 1, 30.0f, &ended_clipped, true);
  CHECK(ended_clipped == 0.0);
  // At the usual initial scale (L' well under 10) nothing is clipped.
  double plain_clipped = -1;
  FitLyapunov(stuck, 1, 1.0f, &plain_clipped, true);
  CHECK(plain_clipped == 0.0);
}

TEST_CASE("the evolution critic bootstraps from the tier that acts at s'", "[algo][targets]") {
  // Same networks, same draws: with the recovery targets set, the critic loss changes on a
  // batch whose robot is in danger at s' and is bit-identical on one where it is not.
  auto loss = [](const Rows& rows, bool with_recovery) {
    Rng init(11);
    EvolutionTier evo(kDims, Config(), true, false, init);
    RecoveryTier rec(kDims, Config(), &evo, init);
    if (with_recovery) evo.SetRecoveryTargets({&rec.rho_target(0)}, 0.5f);
    evo.set_apply_updates(false);
    std::vector<float> prio(kBatch, 0.0f);
    Rng rng(2);
    evo.UpdateCritics(rows.view(), prio, rng);
    return evo.critic_loss();
  };
  const Rows danger(4, 0.0f, 0.0f, 0.2f, 0.8f), safe(4, 0.0f, 0.0f, 0.2f, 0.3f);
  CHECK(loss(safe, true) == loss(safe, false));
  CHECK(loss(danger, true) != loss(danger, false));
}

TEST_CASE("each tier reads the other's networks through copies that Sync refreshes",
          "[algo][targets]") {
  // What lets the two tiers update at once (concurrent_tiers): changing the other tier's
  // networks changes nothing here until the Sync call, and then it does. Robot 0 is in
  // danger at s and at s', so the recovery objective reads Q_0^1 and the evolution
  // critic's target reads rho_0'.
  const Rows rows(4, 0.0f, 0.0f, 0.8f, 0.8f);
  Rng init(11);
  EvolutionTier evo(kDims, Config(), true, false, init);
  RecoveryTier rec(kDims, Config(), &evo, init);
  evo.SetRecoveryTargets({&rec.rho_target(0)}, 0.5f);
  evo.set_apply_updates(false);
  rec.set_apply_updates(false);
  std::vector<float> prio(kBatch);
  auto critic_loss = [&] {
    Rng rng(2);
    evo.UpdateCritics(rows.view(), prio, rng);
    return evo.critic_loss();
  };
  auto recovery_loss = [&] {
    rec.Update(rows.view(), prio);
    return rec.recovery_loss();
  };
  const double recovery_before = recovery_loss();
  rec.rho_target(0).parameters() *= 3.0f;
  evo.critic(0).parameters() *= 3.0f;
  evo.actor_target(0).parameters() *= 3.0f;
  CHECK(recovery_loss() == recovery_before);
  rec.SyncEvolutionViews();
  CHECK(recovery_loss() != recovery_before);
  // The evolution critic itself changed, so compare its target through another copy: the
  // loss with the stale rho_0' copy against the loss after SyncRecoveryTargets.
  const double stale = critic_loss();
  CHECK(critic_loss() == stale);
  evo.SyncRecoveryTargets();
  CHECK(critic_loss() != stale);
}

TEST_CASE("the multiplier step uses the importance-weighted constraint mean", "[algo][targets]") {
  // Same networks, same in-danger batch, one update each: the weighted mean does not change
  // when every weight is scaled, and does change when the weights differ between samples.
  // The Lyapunov critic barely moves (learning rate 1e-12), so only the multiplier sees the
  // weights.
  auto lambda1 = [](const std::vector<float>& weights) {
    Rows rows(6, 0.0f, 0.0f, 0.9f, 0.8f);
    for (int b = 0; b < kBatch; ++b) rows.w(b) = weights[b];
    proto::AlgorithmConfig c = Config();
    c.set_lyapunov_lr(1e-12);
    Rng init(13);
    EvolutionTier evo(kDims, c, true, false, init);
    RecoveryTier rec(kDims, c, &evo, init);
    std::vector<float> prio(kBatch);
    rec.Update(rows.view(), prio);
    return rec.lambda_cost(0);
  };
  std::vector<float> ones(kBatch, 1.0f), halves(kBatch, 0.5f), mixed(kBatch);
  for (int b = 0; b < kBatch; ++b) mixed[b] = b % 2 == 0 ? 1.0f : 0.1f;
  CHECK(lambda1(halves) == Approx(lambda1(ones)).epsilon(1e-9));
  CHECK(std::abs(lambda1(mixed) - lambda1(ones)) > 1e-5);
}

TEST_CASE("the evolution critic converges to scale * r / (1 - gamma) under a constant reward",
          "[algo][targets]") {
  // Policy evaluation's fixed point: reward 0.05 on every transition, never terminal, so
  // Q_i(s, a) = reward_scale * 0.05 / (1 - 0.9) everywhere. Twin critics with target
  // smoothing and delayed soft targets must get there for 1 and 3 robots. The actors are
  // held still (a vanishing learning rate): with random transitions and batches of 16, actors
  // chasing critic noise made 3-robot critics diverge in both directions after ~30k updates.
  for (int robots : {1, 3}) {
    for (double scale : {1.0, 10.0}) {
      const EnvDims dims{.robots = robots, .obs = 4, .state = 5, .action = 2};
      proto::AlgorithmConfig c = Config();
      c.set_gamma(0.9);
      c.set_critic_lr(1e-3);
      c.set_actor_lr(1e-12);
      c.set_reward_scale(scale);
      const TransitionLayout layout(dims);
      constexpr int kPool = 256;
      nn::Matrix data(layout.width, kPool);
      Rng rng(3);
      for (int b = 0; b < kPool; ++b) {
        for (int r = 0; r < layout.width; ++r) data(r, b) = static_cast<float>(rng.Uniform(-1, 1));
        for (int i = 0; i < robots; ++i) {
          data(layout.reward + i, b) = 0.05f;
          data(layout.trigger + i, b) = 0.0f;
          data(layout.next_trigger + i, b) = 0.0f;
        }
        data(layout.done, b) = 0.0f;
      }
      nn::Vector w(kBatch);
      w.setOnes();
      Rng init(7);
      EvolutionTier evo(dims, c, true, false, init);
      std::vector<float> prio(kBatch);
      nn::Matrix batch(layout.width, kBatch);
      for (int u = 0; u < 20000; ++u) {
        for (int b = 0; b < kBatch; ++b)
          batch.col(b) = data.col(static_cast<int>(rng.Below(kPool)));
        evo.Update({&layout, nn::ConstMatrixMap(batch.data(), layout.width, kBatch),
                    nn::ConstVectorMap(w.data(), kBatch)},
                   prio, rng);
      }
      const int joint = dims.state + robots * dims.action;
      for (int i = 0; i < robots; ++i) {
        double mean = 0;
        for (int b = 0; b < kPool; ++b) {
          nn::Vector x(joint);
          x << data.block(layout.state, b, dims.state, 1),
              data.block(layout.action, b, robots * dims.action, 1);
          mean += evo.critic(i).Forward(nn::ConstMatrixMap(x.data(), joint, 1))(0, 0) / kPool;
        }
        INFO("robots " << robots << ", robot " << i << ", reward_scale " << scale);
        // 3 robots at scale 10 measured 4.31-4.75 (the twin minimum's pull under fitting noise).
        CHECK(mean == Approx(scale * 0.5).epsilon(0.15));
      }
    }
  }
}

}  // namespace ubsrl::algo
