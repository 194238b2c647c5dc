#include "server/trainer/learning_loop.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iterator>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/algo/config_validation.h"
#include "common/algo/update_schedule.h"
#include "common/io/atomic_file.h"
#include "common/seeds.h"
#include "common/status.h"
#include "server/trainer/checkpoint_policy.h"
#include "server/trainer/memory_budget.h"
#include "server/trainer/run_config.h"
#include "sim/registry.h"

namespace ubsrl::trainer {
namespace {

using Clock = Progress::Clock;

constexpr const char* kEpisodeColumns[] = {"step",  "episode", "return",      "cost",
                                           "steps", "outcome", "wall_seconds"};
constexpr const char* kEvalColumns[] = {"step",
                                        "success_rate",
                                        "risk_rate",
                                        "timeout_rate",
                                        "mean_return",
                                        "mean_cost",
                                        "recovery_mean",
                                        "recovery_p95",
                                        "recovery_max",
                                        "never_recovered_share",
                                        "trigger_decrease_share"};

// The first multiple of `every` above `step`.
int64_t NextMultiple(int64_t step, int64_t every) { return (step / every + 1) * every; }

}  // namespace

std::optional<sim::Outcome> OutcomeNamed(std::string_view name) {
  for (sim::Outcome o : {sim::Outcome::kSuccess, sim::Outcome::kRisk, sim::Outcome::kTimeout}) {
    if (name == sim::OutcomeName(o)) return o;
  }
  return std::nullopt;
}

absl::StatusOr<std::unique_ptr<LearningLoop>> LearningLoop::Create(const proto::TrainConfig& config,
                                                                   const LearningOptions& options) {
  if (options.out_dir.empty()) return absl::InvalidArgumentError("the output directory is empty");
  UBSRL_RETURN_IF_ERROR(algo::ValidateTrainConfig(config));
  UBSRL_ASSIGN_OR_RETURN(std::unique_ptr<sim::Scenario> env,
                         sim::MakeScenario(config.scenario(), {.num_robots = config.robots()}));
  const sim::ScenarioSpec& spec = env->spec();
  const proto::TrainConfig resolved = ResolveConfig(config, spec.num_robots);
  const algo::EnvDims dims = EnvDimsOf(spec);
  UBSRL_RETURN_IF_ERROR(algo::ValidateAlgorithmConfig(resolved.algorithm(), dims));
  UBSRL_RETURN_IF_ERROR(CheckMemoryBudget(resolved, dims, MachineMemoryBytes()));

  const RunDir dir(options.out_dir);
  UBSRL_RETURN_IF_ERROR(PrepareRunDir(dir, options.resume));
  std::optional<proto::Checkpoint> checkpoint;
  if (options.resume) {
    UBSRL_ASSIGN_OR_RETURN(checkpoint, ReadCheckpoint(dir.checkpoint()));
    // Resolved again: fields added since the checkpoint was written compare at their defaults.
    UBSRL_RETURN_IF_ERROR(
        CheckResumable(ResolveConfig(checkpoint->config(), spec.num_robots), resolved));
    if (resolved.steps() <= checkpoint->env_steps()) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "the checkpoint is at env step %d, so steps must be above that to resume, got %d "
          "(pass --steps N with N > %d)",
          checkpoint->env_steps(), resolved.steps(), checkpoint->env_steps()));
    }
  }
  // The algorithm sees episode_steps 0 as the scenario's episode length (the run's config keeps
  // the 0, which means that).
  proto::AlgorithmConfig algorithm_config = resolved.algorithm();
  if (algorithm_config.episode_steps() == 0) algorithm_config.set_episode_steps(spec.max_steps);
  UBSRL_ASSIGN_OR_RETURN(std::unique_ptr<algo::Algorithm> algorithm,
                         algo::MakeAlgorithm(algorithm_config, dims,
                                             StreamSeed(resolved.seed(), SeedStream::kAlgorithm)));
  std::unique_ptr<LearningLoop> loop(new LearningLoop(resolved, options, std::move(algorithm)));
  UBSRL_RETURN_IF_ERROR(loop->Init(checkpoint ? &*checkpoint : nullptr));
  return loop;
}

LearningLoop::LearningLoop(const proto::TrainConfig& config, const LearningOptions& options,
                           std::unique_ptr<algo::Algorithm> algorithm)
    : config_(config),
      options_(options),
      dir_(options.out_dir),
      algorithm_(std::move(algorithm)),
      layout_(algorithm_->dims()) {
  triggers_.resize(layout_.dims.robots);
  next_triggers_.resize(layout_.dims.robots);
}

absl::Status LearningLoop::Init(const proto::Checkpoint* checkpoint) {
  if (checkpoint != nullptr) {
    UBSRL_RETURN_IF_ERROR(WithContext("checkpoint", algorithm_->Load(checkpoint->algorithm())));
    env_steps_ = checkpoint->env_steps();
    episodes_ = checkpoint->episodes();
    last_checkpoint_step_ = env_steps_;
    resumed_from_ = dir_.checkpoint();
    resumed_env_steps_ = env_steps_;
    resumed_experiment_id_ = checkpoint->experiment_id();
    if (!resumed_experiment_id_.empty()) options_.experiment_id = resumed_experiment_id_;
    resumed_parameter_version_ = checkpoint->parameter_version();
    rounds_ = checkpoint->update_rounds();
    Reseed(checkpoint->rng_state_seed());
    absl::StatusOr<proto::Checkpoint> best = ReadCheckpoint(dir_.best());
    if (best.ok()) {
      best_ = BestEval{.env_steps = best->env_steps(),
                       .mean_return = best->eval_return(),
                       .mean_cost = best->eval_cost()};
    } else if (!absl::IsNotFound(best.status())) {
      return best.status();
    }
  } else {
    Reseed(config_.seed());
  }
  next_eval_step_ = NextMultiple(env_steps_, config_.eval_every());
  next_checkpoint_step_ = NextMultiple(env_steps_, config_.checkpoint_every());
  proto::PolicySnapshot snapshot;
  algorithm_->ExportPolicy(&snapshot);
  UBSRL_ASSIGN_OR_RETURN(eval_policy_, policy::Policy::Create(snapshot, /*max_envs=*/1));

  const proto::AlgorithmConfig& a = config_.algorithm();
  const uint64_t anneal = config_.steps() > config_.update_after()
                              ? static_cast<uint64_t>(config_.steps() - config_.update_after())
                              : 0;
  if (algorithm_->on_policy()) {
    rollout_ = std::make_unique<RolloutBuffer>(layout_, a.rollout_steps());
  } else {
    UBSRL_ASSIGN_OR_RETURN(safe_, StoreLearner::Create(StoreKind::kSafe, a.safe_replay(),
                                                       a.batch_size(), layout_, anneal));
  }
  if (algorithm_->uses_unsafe_store()) {
    UBSRL_ASSIGN_OR_RETURN(unsafe_, StoreLearner::Create(StoreKind::kUnsafe, a.unsafe_replay(),
                                                         a.batch_size(), layout_, anneal));
  }
  if (checkpoint != nullptr) UBSRL_RETURN_IF_ERROR(LoadReplay(*checkpoint));
  if (config_.eval_episodes() > 0) {
    UBSRL_ASSIGN_OR_RETURN(std::unique_ptr<sim::Scenario> eval_env,
                           sim::MakeScenario(config_.scenario(), {.num_robots = config_.robots()}));
    evaluator_ = std::make_unique<Evaluator>(std::move(eval_env), config_.eval_episodes(),
                                             config_.seed(), a.trigger_threshold());
  }

  algorithm_->AppendMetrics(&metrics_);
  const std::vector<std::string> episode_columns(std::begin(kEpisodeColumns),
                                                 std::end(kEpisodeColumns));
  std::vector<std::string> eval_columns(std::begin(kEvalColumns), std::end(kEvalColumns));
  for (const algo::Metric& m : metrics_) {
    metric_columns_.push_back(m.name);
    eval_columns.push_back(m.name);
  }
  const bool resume = checkpoint != nullptr;
  UBSRL_ASSIGN_OR_RETURN(episodes_log_,
                         CsvLog::Open(dir_.episodes(), episode_columns, resume, env_steps_));
  UBSRL_ASSIGN_OR_RETURN(eval_log_, CsvLog::Open(dir_.eval(), eval_columns, resume, env_steps_));
  if (resume && eval_log_->resumed_last_step() == env_steps_) last_eval_step_ = env_steps_;
  if (resume) {
    const int64_t logged =
        std::max(episodes_log_->resumed_dropped_step(), eval_log_->resumed_dropped_step());
    resumed_env_steps_lost_ = std::max<int64_t>(0, logged - env_steps_);
  }
  UBSRL_RETURN_IF_ERROR(io::WriteFileAtomically(dir_.config(), ConfigText(config_)));
  if (options_.progress != nullptr) {
    progress_ = std::make_unique<Progress>(options_.progress, ::isatty(fileno(options_.progress)),
                                           config_.steps(), env_steps_, 0);
  }
  return absl::OkStatus();
}

void LearningLoop::Reseed(uint64_t seed) {
  stream_seed_ = seed;
  learn_rng_.Seed(StreamSeed(seed, SeedStream::kLearning));
  if (options_.on_reseed) options_.on_reseed(seed);
}

absl::Status LearningLoop::Insert(std::span<const float> row, std::optional<float> td_error) {
  ++env_steps_;
  if (rollout_ != nullptr) {
    if (rollout_->full()) {
      return absl::FailedPreconditionError(
          "the rollout is full: UpdateRound() must run before the next transition");
    }
    rollout_->Insert(row);
    return absl::OkStatus();
  }
  bool unsafe = false;
  if (unsafe_ != nullptr) {
    const int robots = layout_.dims.robots;
    std::copy_n(row.begin() + layout_.trigger, robots, triggers_.begin());
    std::copy_n(row.begin() + layout_.next_trigger, robots, next_triggers_.begin());
    unsafe = algorithm_->RouteToUnsafe(triggers_, next_triggers_);
  }
  unsafe_transitions_ += unsafe ? 1 : 0;
  return (unsafe ? *unsafe_ : *safe_).Insert(row, td_error);
}

absl::Status LearningLoop::EndEpisode(const EpisodeRecord& e) {
  ++episodes_;
  if (e.learn) algorithm_->OnEpisodeEnd(e.robot_costs);
  episodes_log_->Int(env_steps_)
      .Int(episodes_)
      .Num(e.episode_return)
      .Num(e.episode_cost)
      .Int(e.steps)
      .Str(sim::OutcomeName(e.outcome))
      .Num(e.wall_seconds);
  UBSRL_RETURN_IF_ERROR(episodes_log_->End());
  if (progress_ != nullptr) {
    progress_->AddEpisode(e.episode_return, e.episode_cost, e.outcome == sim::Outcome::kSuccess);
  }
  return absl::OkStatus();
}

bool LearningLoop::RoundDue() const {
  if (rollout_ != nullptr) return rollout_->full();
  return algo::UpdateDueAfter(config_, env_steps_);
}

absl::Status LearningLoop::UpdateRound() {
  if (rollout_ != nullptr) {
    if (!rollout_->full()) return absl::OkStatus();
    algorithm_->UpdateOnPolicy(rollout_->View(), learn_rng_);
    rollout_->Clear();
    ++rounds_;
    return absl::OkStatus();
  }
  const uint64_t schedule_step = static_cast<uint64_t>(env_steps_ - config_.update_after());
  for (int r = 0; r < config_.updates_per_round(); ++r) {
    if (unsafe_ == nullptr || !config_.algorithm().concurrent_tiers()) {
      // Sample U_S, step, sample U_D, step: the sequential schedule's draw order.
      UBSRL_RETURN_IF_ERROR(safe_->TrainStep(*algorithm_, schedule_step, learn_rng_).status());
      if (unsafe_ != nullptr) {
        UBSRL_RETURN_IF_ERROR(unsafe_->TrainStep(*algorithm_, schedule_step, learn_rng_).status());
      }
      continue;
    }
    // Both batches first, then one round that may run the two steps at once.
    UBSRL_ASSIGN_OR_RETURN(const algo::Batch* safe, safe_->Sample(schedule_step, learn_rng_));
    UBSRL_ASSIGN_OR_RETURN(const algo::Batch* unsafe, unsafe_->Sample(schedule_step, learn_rng_));
    algorithm_->UpdateRound(safe, safe_->priorities(), unsafe, unsafe_->priorities(), learn_rng_);
    if (safe != nullptr) UBSRL_RETURN_IF_ERROR(safe_->Commit());
    if (unsafe != nullptr) UBSRL_RETURN_IF_ERROR(unsafe_->Commit());
  }
  ++rounds_;
  return absl::OkStatus();
}

absl::Status LearningLoop::AfterSteps() {
  if (env_steps_ >= next_eval_step_) {
    next_eval_step_ = NextMultiple(env_steps_, config_.eval_every());
    UBSRL_RETURN_IF_ERROR(Evaluate());
  }
  if (env_steps_ >= next_checkpoint_step_) {
    next_checkpoint_step_ = NextMultiple(env_steps_, config_.checkpoint_every());
    UBSRL_RETURN_IF_ERROR(SaveCheckpoint());
  }
  return absl::OkStatus();
}

absl::Status LearningLoop::Finish(bool completed) {
  if (completed && last_eval_step_ != env_steps_) UBSRL_RETURN_IF_ERROR(Evaluate());
  if (last_checkpoint_step_ != env_steps_) UBSRL_RETURN_IF_ERROR(SaveCheckpoint());
  if (progress_ != nullptr) {
    PrintProgress(/*force=*/true);
    EndProgress();
  }
  return absl::OkStatus();
}

TrainResult LearningLoop::Result(double seconds, bool stopped) const {
  TrainResult result;
  result.stopped = stopped;
  result.env_steps = env_steps_;
  result.episodes = episodes_;
  result.safe_updates = safe_ != nullptr ? safe_->updates() : 0;
  result.rollout_updates = rollout_ != nullptr ? rounds_ : 0;
  result.unsafe_updates = unsafe_ != nullptr ? unsafe_->updates() : 0;
  result.unsafe_transitions = unsafe_transitions_;
  result.seconds = seconds;
  result.last_eval = last_eval_;
  result.best = best_;
  return result;
}

void LearningLoop::ExportPolicy(proto::PolicySnapshot* snapshot) const {
  algorithm_->ExportPolicy(snapshot);
}

void LearningLoop::SyncPolicy(policy::Policy* policy) const { algorithm_->SyncPolicy(policy); }

std::vector<algo::Metric> LearningLoop::Metrics() const {
  std::vector<algo::Metric> metrics;
  algorithm_->AppendMetrics(&metrics);
  return metrics;
}

absl::Status LearningLoop::Evaluate() {
  last_eval_step_ = env_steps_;
  if (evaluator_ == nullptr) return absl::OkStatus();
  const Clock::time_point start = Clock::now();
  algorithm_->SyncPolicy(eval_policy_.get());
  const EvalResult r = evaluator_->Run(*eval_policy_);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  last_eval_ = r;
  metrics_.clear();
  algorithm_->AppendMetrics(&metrics_);
  const RecoverySummary& n = r.recovery;
  eval_log_->Int(env_steps_)
      .Num(r.success_rate)
      .Num(r.risk_rate)
      .Num(r.timeout_rate)
      .Num(r.mean_return)
      .Num(r.mean_cost)
      .Num(n.mean)
      .Num(n.p95)
      .Num(n.max)
      .Num(n.never_recovered_share)
      .Num(n.decrease_share);
  for (const std::string& name : metric_columns_) {
    const auto m = std::ranges::find(metrics_, name, &algo::Metric::name);
    eval_log_->Num(m != metrics_.end() ? m->value : std::nan(""));
  }
  UBSRL_RETURN_IF_ERROR(eval_log_->End());
  UBSRL_ASSIGN_OR_RETURN(const bool new_best, SaveBestIfBetter(r));
  if (progress_ != nullptr) {
    progress_->Note(absl::StrFormat(
        "eval at step %d (%d episodes, %.1f s): success %.0f%% risk %.0f%% timeout %.0f%%, "
        "return %.3g, cost %.3g, recovery N mean %.3g p95 %.3g max %.3g, never recovered %.3g%s",
        env_steps_, r.episodes, seconds, 100 * r.success_rate, 100 * r.risk_rate,
        100 * r.timeout_rate, r.mean_return, r.mean_cost, n.mean, n.p95, n.max,
        n.never_recovered_share, new_best ? " (best safe so far: best.pb)" : ""));
  }
  return absl::OkStatus();
}

absl::StatusOr<bool> LearningLoop::SaveBestIfBetter(const EvalResult& r) {
  const BestEval candidate{
      .env_steps = env_steps_, .mean_return = r.mean_return, .mean_cost = r.mean_cost};
  if (!ImprovesBest(candidate, config_.algorithm().cost_limit() * layout_.dims.robots, best_)) {
    return false;
  }
  UBSRL_ASSIGN_OR_RETURN(proto::Checkpoint best, Snapshot());
  best.set_eval_return(r.mean_return);
  best.set_eval_cost(r.mean_cost);
  UBSRL_RETURN_IF_ERROR(WriteCheckpoint(dir_.best(), best));
  best_ = candidate;
  return true;
}

absl::StatusOr<proto::Checkpoint> LearningLoop::Snapshot() const {
  proto::Checkpoint checkpoint;
  *checkpoint.mutable_config() = config_;
  UBSRL_RETURN_IF_ERROR(algorithm_->Save(checkpoint.mutable_algorithm()));
  checkpoint.set_env_steps(env_steps_);
  checkpoint.set_episodes(episodes_);
  if (!options_.experiment_id.empty()) checkpoint.set_experiment_id(options_.experiment_id);
  if (options_.parameter_version) checkpoint.set_parameter_version(options_.parameter_version());
  if (rounds_ > 0) checkpoint.set_update_rounds(rounds_);
  return checkpoint;
}

absl::Status LearningLoop::LoadReplay(const proto::Checkpoint& checkpoint) {
  const std::pair<const std::string*, StoreLearner*> files[] = {
      {&checkpoint.safe_replay_file(), safe_.get()},
      {&checkpoint.unsafe_replay_file(), unsafe_.get()}};
  for (const auto& [name, store] : files) {
    if (name->empty() || store == nullptr) continue;
    const std::string path = dir_.File(name->c_str());
    absl::Status s = store->Load(path);
    if (absl::IsNotFound(s)) {
      return absl::DataLossError(absl::StrFormat("%s names the replay file '%s', which is missing",
                                                 dir_.checkpoint(), path));
    }
    UBSRL_RETURN_IF_ERROR(s);
  }
  return absl::OkStatus();
}

absl::Status LearningLoop::SaveReplay(proto::Checkpoint* checkpoint) {
  // Step-stamped names, written before the checkpoint that names them: a crash in between
  // leaves the previous checkpoint and its files intact.
  const std::pair<StoreLearner*, const char*> stores[] = {{safe_.get(), "safe"},
                                                          {unsafe_.get(), "unsafe"}};
  for (const auto& [store, kind] : stores) {
    if (store == nullptr) continue;
    const std::string name = absl::StrFormat("replay-%s-%d.bin", kind, env_steps_);
    UBSRL_RETURN_IF_ERROR(store->Save(dir_.File(name.c_str())));
    if (store == safe_.get()) {
      checkpoint->set_safe_replay_file(name);
    } else {
      checkpoint->set_unsafe_replay_file(name);
    }
  }
  return absl::OkStatus();
}

void LearningLoop::RemoveStaleReplay(const proto::Checkpoint& current) {
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(dir_.path, error)) {
    const std::string name = entry.path().filename().string();
    if (absl::StartsWith(name, "replay-") && absl::EndsWith(name, ".bin") &&
        name != current.safe_replay_file() && name != current.unsafe_replay_file()) {
      std::filesystem::remove(entry.path(), error);
    }
  }
}

absl::Status LearningLoop::SaveCheckpoint() {
  UBSRL_ASSIGN_OR_RETURN(proto::Checkpoint checkpoint, Snapshot());
  if (config_.checkpoint_replay()) UBSRL_RETURN_IF_ERROR(SaveReplay(&checkpoint));
  // A resumed run re-seeds its generators from this value, as the running one does now.
  const uint64_t seed = learn_rng_.NextU64();
  checkpoint.set_rng_state_seed(seed);
  UBSRL_RETURN_IF_ERROR(WriteCheckpoint(dir_.checkpoint(), checkpoint));
  if (config_.checkpoint_replay()) RemoveStaleReplay(checkpoint);
  Reseed(seed);
  last_checkpoint_step_ = env_steps_;
  return absl::OkStatus();
}

void LearningLoop::PrintProgress(bool force) {
  if (progress_ == nullptr) return;
  const Clock::time_point now = Clock::now();
  if (!force && !progress_->Due(now)) return;
  metrics_.clear();
  algorithm_->AppendMetrics(&metrics_);
  const int64_t updates =
      safe_ != nullptr ? safe_->updates() + (unsafe_ != nullptr ? unsafe_->updates() : 0) : rounds_;
  progress_->Print(now, env_steps_, updates, metrics_);
}

void LearningLoop::EndProgress() {
  if (progress_ != nullptr) progress_->Finish();
}

}  // namespace ubsrl::trainer
