// The actor's K environments: K instances of the experiment's scenario, stepped together with
// one batched Policy::Act per step (one matrix product per robot and tier over the K envs,
// common/policy/policy.h). Per env and step it packs the joint transition exactly as the
// local trainer does (server/trainer/local_trainer.cc EnvStep): the row layout of
// common/algo/transition.h, done = the episode ended in success or risk before the horizon
// (a timeout is a truncation and still bootstraps). An env whose episode ended reports its
// EpisodeEnd (return and cost summed over robots and steps, per-robot costs, outcome, wall
// time) and is reset at once with TrainEpisodeSeed(run seed, actor index, k), k counting
// this actor's episodes over all its envs (common/seeds.h).
// Buffers are sized at construction: Step() allocates nothing (the scenarios and the policy
// allocate nothing per step either). Not thread-safe.
#ifndef UBSRL_ACTORS_ENV_BATCH_H_
#define UBSRL_ACTORS_ENV_BATCH_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "common/algo/transition.h"
#include "common/policy/policy.h"
#include "common/rng.h"
#include "sim/scenario.h"
#include "ubsrl/config.pb.h"
#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::actor {

class EnvBatch {
 public:
  // `envs` >= 1 instances of config.scenario with config.robots robots. Errors: the
  // registry's (unknown scenario, bad robot count).
  static absl::StatusOr<std::unique_ptr<EnvBatch>> Create(const proto::TrainConfig& config,
                                                          int envs);

  const sim::ScenarioSpec& spec() const { return envs_.front().scenario->spec(); }
  const algo::TransitionLayout& layout() const { return layout_; }
  int size() const { return static_cast<int>(envs_.size()); }

  // Starts every env's first episode (episodes k = 0 .. K-1 of this actor).
  void Start(uint64_t run_seed, int actor_index);

  // One step of every env. `random`: uniform random actions in [-1, 1] drawn from `rng`,
  // robots in danger (e_i >= the policy's trigger threshold) marked as the recovery tier when
  // the policy has one, as the local trainer's start steps; else policy.Act(explore = true).
  void Step(policy::Policy& policy, bool random, Rng& rng);

  // Env `env`'s transition of the last Step() (layout().width floats).
  std::span<const float> row(int env) const;
  // Env `env`'s finished episode when the last Step() ended one, else null.
  const v1::EpisodeEnd* episode_end(int env) const;
  int64_t episodes_started() const { return next_episode_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Env {
    std::unique_ptr<sim::Scenario> scenario;
    double episode_return = 0, episode_cost = 0;
    std::vector<double> robot_costs;
    Clock::time_point started;
    bool ended = false;
    v1::EpisodeEnd end;  // filled when an episode ends; its buffers are reused
  };

  explicit EnvBatch(std::vector<Env> envs);
  void Reset(int env);
  // Copies env `env`'s observation, state and triggers into the batch buffers.
  void CopyCurrent(int env);
  void FinishEpisode(int env);

  std::vector<Env> envs_;
  algo::TransitionLayout layout_;
  algo::EnvDims d_;
  uint64_t run_seed_ = 0;
  int actor_index_ = 0;
  int64_t next_episode_ = 0;
  // Env-major: obs K*R*O, state K*S, triggers K*R, actions K*R*A, tiers K*R, rows K*width.
  std::vector<float> obs_, state_, triggers_, actions_, rows_;
  std::vector<algo::Tier> tiers_;
};

}  // namespace ubsrl::actor

#endif  // UBSRL_ACTORS_ENV_BATCH_H_
