#include "server/trainer/local_trainer.h"

#include <algorithm>
#include <chrono>

#include "common/algo/config_validation.h"
#include "common/seeds.h"
#include "common/status.h"
#include "common/stop_signal.h"
#include "sim/registry.h"

namespace ubsrl::trainer {
namespace {

using Clock = Progress::Clock;

}  // namespace

absl::StatusOr<std::unique_ptr<LocalTrainer>> LocalTrainer::Create(
    const proto::TrainConfig& config, const LocalTrainerOptions& options) {
  if (options.out_dir.empty()) return absl::InvalidArgumentError("the output directory is empty");
  UBSRL_RETURN_IF_ERROR(algo::ValidateTrainConfig(config));
  UBSRL_ASSIGN_OR_RETURN(std::unique_ptr<sim::Scenario> env,
                         sim::MakeScenario(config.scenario(), {.num_robots = config.robots()}));
  std::unique_ptr<LocalTrainer> t(new LocalTrainer(options, std::move(env)));
  LocalTrainer* self = t.get();
  UBSRL_ASSIGN_OR_RETURN(
      t->loop_,
      LearningLoop::Create(config, {.out_dir = options.out_dir,
                                    .resume = options.resume,
                                    .progress = options.progress,
                                    .on_reseed = [self](uint64_t seed) {
                                      self->act_rng_.Seed(ActingSeed(seed, /*actor_index=*/0));
                                    }}));
  const LearningLoop& loop = *t->loop_;
  t->layout_ = &loop.layout();
  t->tiers_from_triggers_ = loop.algorithm().uses_unsafe_store();
  t->threshold_ = loop.config().algorithm().trigger_threshold();
  proto::PolicySnapshot snapshot;
  loop.ExportPolicy(&snapshot);
  UBSRL_ASSIGN_OR_RETURN(t->policy_, policy::Policy::Create(snapshot, /*max_envs=*/1));
  const algo::EnvDims& d = t->layout_->dims;
  t->obs_.resize(static_cast<size_t>(d.robots) * d.obs);
  t->state_.resize(d.state);
  t->triggers_.resize(d.robots);
  t->actions_.resize(static_cast<size_t>(d.robots) * d.action);
  t->row_.resize(t->layout_->width);
  t->tiers_.resize(d.robots, algo::Tier::kEvolution);
  t->robot_costs_.resize(d.robots);
  return t;
}

LocalTrainer::LocalTrainer(const LocalTrainerOptions& options, std::unique_ptr<sim::Scenario> env)
    : options_(options), env_(std::move(env)) {}

absl::StatusOr<TrainResult> LocalTrainer::Run() {
  std::optional<StopSignalScope> signals;
  if (options_.handle_signals) signals.emplace();
  const Clock::time_point start = Clock::now();
  const proto::TrainConfig& c = loop_->config();

  StartEpisode();
  while (loop_->env_steps() < c.steps() && !StopRequested()) {
    UBSRL_RETURN_IF_ERROR(EnvStep());
    if (loop_->RoundDue()) {
      UBSRL_RETURN_IF_ERROR(loop_->UpdateRound());
      loop_->SyncPolicy(policy_.get());
    }
    UBSRL_RETURN_IF_ERROR(loop_->AfterSteps());
    loop_->PrintProgress();
    if (options_.env_steps != nullptr) {
      options_.env_steps->store(loop_->env_steps(), std::memory_order_relaxed);
    }
  }
  const bool stopped = loop_->env_steps() < c.steps();
  UBSRL_RETURN_IF_ERROR(loop_->Finish(/*completed=*/!stopped));
  return loop_->Result(std::chrono::duration<double>(Clock::now() - start).count(), stopped);
}

void LocalTrainer::CopyCurrentState() {
  std::ranges::copy(env_->observations(), obs_.begin());
  std::ranges::copy(env_->state(), state_.begin());
  std::ranges::copy(env_->triggers(), triggers_.begin());
}

void LocalTrainer::StartEpisode() {
  env_->Reset(TrainEpisodeSeed(loop_->config().seed(), /*actor_index=*/0, loop_->episodes()));
  CopyCurrentState();
  std::fill(robot_costs_.begin(), robot_costs_.end(), 0.0);
  episode_return_ = episode_cost_ = 0.0;
  episode_start_ = Clock::now();
}

absl::Status LocalTrainer::EnvStep() {
  if (loop_->env_steps() < loop_->config().start_steps()) {
    for (float& a : actions_) a = static_cast<float>(act_rng_.Uniform(-1.0, 1.0));
    for (size_t i = 0; i < tiers_.size(); ++i) {
      tiers_[i] = tiers_from_triggers_ && triggers_[i] >= threshold_ ? algo::Tier::kRecovery
                                                                     : algo::Tier::kEvolution;
    }
  } else {
    policy_->Act(obs_, triggers_, /*explore=*/true, act_rng_, actions_, tiers_);
  }
  env_->Step(actions_);

  const std::span<const float> rewards = env_->rewards(), costs = env_->costs();
  for (size_t i = 0; i < robot_costs_.size(); ++i) {
    episode_return_ += rewards[i];
    episode_cost_ += costs[i];
    robot_costs_[i] += costs[i];
  }
  algo::PackTransition(*layout_,
                       {.state = state_,
                        .next_state = env_->state(),
                        .obs = obs_,
                        .next_obs = env_->observations(),
                        .actions = actions_,
                        .rewards = rewards,
                        .costs = costs,
                        .triggers = triggers_,
                        .next_triggers = env_->triggers(),
                        .done = env_->terminal(),
                        .tiers = tiers_},
                       row_);
  UBSRL_RETURN_IF_ERROR(loop_->Insert(row_));
  if (!env_->done()) {
    CopyCurrentState();
    return absl::OkStatus();
  }
  UBSRL_RETURN_IF_ERROR(EndEpisode());
  StartEpisode();
  return absl::OkStatus();
}

absl::Status LocalTrainer::EndEpisode() {
  const double wall = std::chrono::duration<double>(Clock::now() - episode_start_).count();
  // The learners' episode costs: a risk ending's cost repeats to the horizon
  // (common/algo/transition.h); episode_cost_ stays the cost as it was paid.
  algo::AbsorbingEpisodeCosts(robot_costs_, env_->costs(), env_->risk_steps_left(), robot_costs_);
  return loop_->EndEpisode({.episode_return = episode_return_,
                            .episode_cost = episode_cost_,
                            .steps = env_->steps(),
                            .outcome = env_->outcome(),
                            .robot_costs = robot_costs_,
                            .wall_seconds = wall});
}

}  // namespace ubsrl::trainer
