// The acting-only policy of an algorithm, built from a parameter snapshot
// (proto::PolicySnapshot): every robot's evolution actor mu_i and, for UBSRL, its recovery
// actor rho_i, with the event trigger that picks between them (paper Def. 1/2: robot i acts
// with rho_i while e_i >= m) and the algorithm's exploration rule. What an actor process, the
// local trainer's acting loop and `ubsrl eval` run; none of them needs the learner (critics,
// targets, Adam moments, batch buffers).
//
// Act() steps a batch of K environments at once: per robot and tier, one matrix product over
// the envs whose robot uses that tier (not one per env). It allocates nothing after
// construction for K <= max_envs. Noise is drawn in env-major, then robot, then component
// order, after every action of the batch is computed, so that K = 1 reproduces
// Algorithm::Act() exactly (same draws, same products).
//
// The actors compute in fp32 whatever the learner's algorithm.precision (a snapshot carries
// none). The learner's own one-observation products are fp32 too below kBf16MinMacs
// (gemm.h), so the two act alike unless a bf16 config has layers of 512 x 512 or wider.
//
// Not thread-safe: one owner thread. Snapshot swaps (Load) happen between Act() calls.
#ifndef UBSRL_COMMON_POLICY_POLICY_H_
#define UBSRL_COMMON_POLICY_POLICY_H_

#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/algo/transition.h"
#include "common/nn/mlp.h"
#include "common/rng.h"
#include "ubsrl/policy.pb.h"

namespace ubsrl::policy {

enum class ActionRule : uint8_t { kDeterministic, kGaussian };

// "deterministic" / "gaussian": PolicySnapshot.action_rule.
std::string_view ActionRuleName(ActionRule rule);

class Policy {
 public:
  // Validates the snapshot (rule, dims >= 1, one evolution actor per robot of shape
  // obs_dim -> action_dim (kGaussian: 2 * action_dim), recovery actors none or one per robot
  // of the same shapes, finite parameters) and builds networks reserved for `max_envs`
  // columns. InvalidArgument naming the first bad field.
  static absl::StatusOr<std::unique_ptr<Policy>> Create(const proto::PolicySnapshot& snapshot,
                                                        int max_envs);

  // Replaces the parameters with those of a newer snapshot of the same shapes (what an actor
  // does when the learner pushes one), with its version, trigger_threshold and
  // exploration_noise. Same shapes: rule, sizes, recovery tier present or not, and every
  // network's layers. InvalidArgument naming the field otherwise; on error nothing changes.
  // Allocation-free when the snapshot's tensors match the networks' sizes.
  absl::Status Load(const proto::PolicySnapshot& snapshot);

  // K = obs.size() / (robots * obs_dim) environments, env-major: obs K*robots*obs_dim,
  // triggers K*robots, actions K*robots*action_dim (written, in [-1, 1]), tiers K*robots.
  // `explore`: the snapshot's exploration noise, drawn from `rng`. K <= max_envs (CHECKed).
  void Act(std::span<const float> obs, std::span<const float> triggers, bool explore, Rng& rng,
           std::span<float> actions, std::span<algo::Tier> tiers);

  uint64_t version() const { return version_; }
  const algo::EnvDims& dims() const { return dims_; }  // state is 0: acting needs none
  bool has_recovery_tier() const { return !recovery_.empty(); }
  ActionRule action_rule() const { return rule_; }
  double trigger_threshold() const { return threshold_; }
  double exploration_noise() const { return noise_; }
  int max_envs() const { return max_envs_; }

  // The networks, for the in-process trainer to copy a learner's parameters into without a
  // snapshot (Algorithm::SyncPolicy). Robot i's evolution / recovery actor.
  nn::Mlp& evolution_actor(int robot) { return *evolution_[robot]; }
  nn::Mlp& recovery_actor(int robot) { return *recovery_[robot]; }
  void set_version(uint64_t version) { version_ = version; }

 private:
  Policy() = default;

  // Robot `robot`'s envs in `tier` (of the first `k`), gathered into in_, through `net` in
  // one Forward; the outputs land in out_'s columns env * robots + robot.
  void ForwardTier(int robot, algo::Tier tier, nn::Mlp& net, int k, std::span<const float> obs,
                   std::span<const algo::Tier> tiers);

  ActionRule rule_ = ActionRule::kDeterministic;
  algo::EnvDims dims_;
  double threshold_ = 0, noise_ = 0;
  int max_envs_ = 1;
  uint64_t version_ = 0;
  std::vector<std::unique_ptr<nn::Mlp>> evolution_, recovery_;  // per robot
  // Load() validates a snapshot into these one-column copies of the networks (evolution,
  // then recovery) before it writes any live one.
  std::vector<nn::Mlp> staging_;
  // Per-call scratch, sized for max_envs: gathered observations (obs x max_envs), every
  // robot's network output (output x max_envs * robots, env-major).
  nn::Matrix in_, out_;
  std::vector<int> columns_;  // env index of each gathered column
};

}  // namespace ubsrl::policy

#endif  // UBSRL_COMMON_POLICY_POLICY_H_
