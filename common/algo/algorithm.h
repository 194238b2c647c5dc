// The one interface every learning algorithm implements (UBSRL, Simplified-UBSRL, TD3,
// SAC, TD3-Lagrangian, SAC-Lagrangian, and the on-policy PPO-Lagrangian and CPO), used by the
// one-process trainer and the learner service.
//
// Contract:
//  - Act() picks every robot's action from its local observation (decentralised execution)
//    and reports the tier it used. UBSRL switches robot i to the recovery actor while its
//    trigger e_i >= m (paper Def. 1/2); the baselines always use their one policy.
//    ExportPolicy()/SyncPolicy() hand the same acting to a policy::Policy (what actors, the
//    local trainer and `ubsrl eval` run); Act() stays as its reference (the tests).
//  - RouteToUnsafe() says which store a joint transition belongs to (paper: U_D when any
//    robot is in danger); baselines keep one store.
//  - UpdateSafe()/UpdateUnsafe() take one gradient step on a batch from U_S / U_D and write
//    each sample's new priority (|TD error|-based) into `priorities`. No heap allocation
//    after the first call at a given batch size.
//  - UpdateRound() is one round of both: the U_S step and the U_D step, either batch null
//    when its store cannot fill one yet. By default UpdateSafe() then UpdateUnsafe(); with
//    concurrent_tiers UBSRL runs the two at once (recovery step on its worker thread).
// Not thread-safe: one owner thread (the learner thread, docs/design.md §3), which may hand part
// of an UpdateRound() to the algorithm's own worker thread and waits for it before returning.
#ifndef UBSRL_COMMON_ALGO_ALGORITHM_H_
#define UBSRL_COMMON_ALGO_ALGORITHM_H_

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/algo/rollout.h"
#include "common/algo/transition.h"
#include "common/policy/policy.h"
#include "common/rng.h"
#include "ubsrl/checkpoint.pb.h"
#include "ubsrl/config.pb.h"
#include "ubsrl/policy.pb.h"

namespace ubsrl::algo {

// A named scalar for progress lines and CSV logs (losses, multipliers, entropy weight).
struct Metric {
  std::string name;
  double value = 0.0;
};

class Algorithm {
 public:
  virtual ~Algorithm() = default;

  virtual const EnvDims& dims() const = 0;
  virtual const proto::AlgorithmConfig& config() const = 0;

  // obs: robots * obs floats; triggers: the robots' trigger values at this state.
  // `explore` adds the algorithm's exploration noise (drawn from `rng`); evaluation passes
  // false for the deterministic policy. Writes robots * action floats in [-1, 1].
  virtual void Act(std::span<const float> obs, std::span<const float> triggers, bool explore,
                   Rng& rng, std::span<float> actions, std::span<Tier> tiers) = 0;

  // The acting part as a snapshot: every field but version, update_rounds and env_steps
  // (action_rule of the family, dims, trigger threshold, exploration noise, the evolution
  // actors and, with a recovery tier, the recovery actors). policy::Policy::Create() of it
  // acts as Act() does.
  virtual void ExportPolicy(proto::PolicySnapshot* out) const = 0;
  // Copies the live actor parameters into `policy`, which was created from this algorithm's
  // ExportPolicy() (shapes CHECKed). In place: no allocation.
  virtual void SyncPolicy(policy::Policy* policy) const = 0;

  // True when the transition belongs in the unsafe store U_D.
  virtual bool RouteToUnsafe(std::span<const float> triggers,
                             std::span<const float> next_triggers) const = 0;
  virtual bool uses_unsafe_store() const = 0;

  virtual void UpdateSafe(const Batch& batch, std::span<float> priorities, Rng& rng) = 0;
  virtual void UpdateUnsafe(const Batch& batch, std::span<float> priorities, Rng& rng) = 0;
  virtual void UpdateRound(const Batch* safe, std::span<float> safe_priorities, const Batch* unsafe,
                           std::span<float> unsafe_priorities, Rng& rng) {
    if (safe != nullptr) UpdateSafe(*safe, safe_priorities, rng);
    if (unsafe != nullptr) UpdateUnsafe(*unsafe, unsafe_priorities, rng);
  }

  // On-policy algorithms (ppo_lag, cpo) learn from whole rollouts instead of the replay
  // stores: on_policy() is true, the learning loop collects algorithm.rollout_steps rows and
  // hands them to UpdateOnPolicy(); UpdateSafe/UpdateUnsafe/UpdateRound are not called.
  virtual bool on_policy() const { return false; }
  virtual void UpdateOnPolicy(const Rollout& /*rollout*/, Rng& /*rng*/) {}

  // End of an episode with each robot's summed cost (the Lagrangian baselines adapt their
  // multiplier from these, as OmniSafe does from its logger's episode cost).
  virtual void OnEpisodeEnd(std::span<const double> robot_costs) = 0;

  // Robot i's reward critic Q_i^1(s, a_1..a_I) at one state and joint action (state: the
  // global state, actions: robots * action floats). A diagnostic (`ubsrl eval --critic`),
  // not for use during an update: it overwrites the critic's forward buffers.
  virtual float CriticValue(int robot, std::span<const float> state,
                            std::span<const float> actions) = 0;
  // Robot i's Lyapunov safety-cost critic L_i(s, a_1..a_I) >= 0 (docs/design.md §4, paper Eq. 14)
  // at one state and joint action; nullopt for algorithms without a recovery tier. A diagnostic
  // (`ubsrl eval --trace`), with CriticValue's caveat.
  virtual std::optional<float> LyapunovValue(int /*robot*/, std::span<const float> /*state*/,
                                             std::span<const float> /*actions*/) {
    return std::nullopt;
  }

  // Current training figures, appended to `out`.
  virtual void AppendMetrics(std::vector<Metric>* out) const = 0;

  // Every network, optimizer moment, multiplier and counter.
  virtual absl::Status Save(proto::AlgorithmState* state) const = 0;
  virtual absl::Status Load(const proto::AlgorithmState& state) = 0;
};

// Builds the algorithm `config.algo()` for env `dims`; InvalidArgument naming the field for
// a config it cannot run (the config is also validated by ValidateAlgorithmConfig).
// `tier_thread`: with concurrent_tiers, run the recovery step on a second thread (true) or
// inline, before the evolution step (false: bit-identical results on one core).
absl::StatusOr<std::unique_ptr<Algorithm>> MakeAlgorithm(const proto::AlgorithmConfig& config,
                                                         const EnvDims& dims, uint64_t seed,
                                                         bool tier_thread = true);

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_ALGORITHM_H_
