#include "server/trainer/local_trainer.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "common/algo/config_validation.h"
#include "common/policy/policy.h"
#include "common/stop_signal.h"
#include "server/trainer/checkpoint_policy.h"
#include "server/trainer/evaluator.h"
#include "server/trainer/run_config.h"
#include "server/trainer/run_dir.h"

namespace ubsrl::trainer {
namespace {

// A small, fast run: td3 on circle, 3000 env steps = 6 episodes, tiny networks and batch.
proto::TrainConfig SmallConfig(const std::string& algo = "td3") {
  proto::TrainConfig c;
  c.set_scenario("circle");
  c.set_seed(7);
  c.set_steps(3000);
  c.set_start_steps(1000);
  c.set_update_after(1000);
  c.set_eval_every(1500);
  c.set_eval_episodes(2);
  c.set_checkpoint_every(1000);
  proto::AlgorithmConfig* a = c.mutable_algorithm();
  a->set_algo(algo);
  a->set_batch_size(64);
  for (proto::NetworkConfig* n : {a->mutable_actor(), a->mutable_critic(), a->mutable_lyapunov()}) {
    n->add_hidden(32);
    n->add_hidden(32);
  }
  a->mutable_safe_replay()->set_capacity(10000);
  a->mutable_unsafe_replay()->set_capacity(10000);
  return c;
}

// A fresh directory under the temp dir, removed at the end of the test.
struct TempDir {
  explicit TempDir(const std::string& name)
      : path((std::filesystem::temp_directory_path() /
              ("ubsrl_trainer_" + std::to_string(::getpid()) + "_" + name))
                 .string()) {
    std::filesystem::remove_all(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string path;
};

LocalTrainerOptions Options(const std::string& dir, bool resume = false) {
  return {.out_dir = dir, .resume = resume, .progress = nullptr};
}

// CSV rows as fields, without the header (returned separately).
std::vector<std::vector<std::string>> ReadCsv(const std::string& path, std::string* header) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  *header = line;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(f, line)) rows.push_back(absl::StrSplit(line, ','));
  return rows;
}

double Number(const std::string& field) {
  double v = 0;
  REQUIRE(absl::SimpleAtod(field, &v));
  return v;
}

absl::StatusOr<TrainResult> Train(const proto::TrainConfig& c, const LocalTrainerOptions& o) {
  auto trainer = LocalTrainer::Create(c, o);
  if (!trainer.ok()) return trainer.status();
  return (*trainer)->Run();
}

bool Says(const absl::Status& status, const std::string& words) {
  return std::string(status.message()).find(words) != std::string::npos;
}

// Adam steps of robot 0's optimizer `name` ("evolution.0.critic_opt") in a checkpoint.
int64_t OptimizerSteps(const proto::Checkpoint& checkpoint, const std::string& name) {
  for (const proto::NamedOptimizer& o : checkpoint.algorithm().optimizers()) {
    if (o.name() == name) return o.state().step();
  }
  FAIL("no optimizer " << name);
  return -1;
}

TEST_CASE("A short td3 run writes its logs, config and checkpoint", "[trainer][local]") {
  TempDir dir("td3");
  const auto result = Train(SmallConfig(), Options(dir.path));
  REQUIRE(result.ok());
  CHECK(result->env_steps == 3000);
  CHECK(result->episodes == 6);
  CHECK(result->safe_updates == 1001);  // every 2nd step from step 1000 through 3000
  CHECK(result->unsafe_updates == 0);
  CHECK(result->unsafe_transitions == 0);  // td3 keeps one store
  CHECK_FALSE(result->stopped);
  REQUIRE(result->last_eval.has_value());
  const RunDir run(dir.path);

  std::string header;
  const auto episodes = ReadCsv(run.episodes(), &header);
  CHECK(header == "step,episode,return,cost,steps,outcome,wall_seconds");
  REQUIRE(episodes.size() == 6);
  for (size_t k = 0; k < episodes.size(); ++k) {
    REQUIRE(episodes[k].size() == 7);
    CHECK(Number(episodes[k][0]) == 500.0 * (k + 1));
    CHECK(Number(episodes[k][1]) == k + 1.0);
    // One robot, cost 0 or 1 per step: a whole number of steps, at most the 500 taken.
    const double cost = Number(episodes[k][3]);
    CHECK(cost == std::round(cost));
    CHECK((cost >= 0.0 && cost <= 500.0));
    CHECK(Number(episodes[k][4]) == 500);
    // circle's rule: risk exactly when the episode cost is over its limit 25.
    const std::string& outcome = episodes[k][5];
    CHECK((outcome == "success" || outcome == "risk" || outcome == "timeout"));
    CHECK((outcome == "risk") == (cost > 25.0));
    CHECK(Number(episodes[k][6]) >= 0.0);
  }

  const auto evals = ReadCsv(run.eval(), &header);
  CHECK(header.rfind("step,success_rate,risk_rate,timeout_rate,mean_return,mean_cost,recovery_mean,"
                     "recovery_p95,recovery_max,never_recovered_share,trigger_decrease_share,",
                     0) == 0);
  CHECK(header.find("critic_loss") != std::string::npos);
  REQUIRE(evals.size() == 2);
  CHECK(Number(evals[0][0]) == 1500);
  CHECK(Number(evals[1][0]) == 3000);
  for (const auto& row : evals) {
    CHECK(Number(row[1]) + Number(row[2]) + Number(row[3]) == Approx(1.0));
    CHECK(Number(row[5]) >= 0.0);
  }

  const auto config = algo::LoadTrainConfig(run.config());
  REQUIRE(config.ok());
  CHECK(config->robots() == 1);
  CHECK(config->algorithm().has_gamma());  // defaults written out
  CHECK(CheckResumable(ResolveConfig(SmallConfig(), 1), *config).ok());

  const auto checkpoint = ReadCheckpoint(run.checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->env_steps() == 3000);
  CHECK(checkpoint->episodes() == 6);
  CHECK(checkpoint->config().steps() == 3000);
  CHECK(checkpoint->algorithm().algo() == "td3");
  // td3, one robot: actor, twin critics and their targets.
  CHECK(checkpoint->algorithm().networks_size() == 6);
  // The 1001 U_S updates reached the algorithm: a critic step each, an actor step every 2nd.
  CHECK(OptimizerSteps(*checkpoint, "evolution.0.critic_opt") == 1001);
  CHECK(OptimizerSteps(*checkpoint, "evolution.0.actor_opt") == 500);
  CHECK_FALSE(std::filesystem::exists(run.checkpoint() + ".tmp"));
}

TEST_CASE("Runs are reproducible from the config", "[trainer][local]") {
  TempDir a("repro_a"), b("repro_b");
  REQUIRE(Train(SmallConfig(), Options(a.path)).ok());
  REQUIRE(Train(SmallConfig(), Options(b.path)).ok());
  std::string header;
  const auto ea = ReadCsv(RunDir(a.path).episodes(), &header);
  const auto eb = ReadCsv(RunDir(b.path).episodes(), &header);
  REQUIRE(ea.size() == eb.size());
  for (size_t k = 0; k < ea.size(); ++k) {
    CHECK(std::vector(ea[k].begin(), ea[k].end() - 1) ==
          std::vector(eb[k].begin(), eb[k].end() - 1));  // all but the wall time
  }
  const auto ca = ReadCheckpoint(RunDir(a.path).checkpoint());
  const auto cb = ReadCheckpoint(RunDir(b.path).checkpoint());
  REQUIRE((ca.ok() && cb.ok()));
  CHECK(ca->SerializeAsString() == cb->SerializeAsString());
}

TEST_CASE("Resume continues from the checkpoint", "[trainer][local]") {
  TempDir dir("resume");
  REQUIRE(Train(SmallConfig(), Options(dir.path)).ok());
  const RunDir run(dir.path);
  const auto saved = ReadCheckpoint(run.checkpoint());
  REQUIRE(saved.ok());

  SECTION("a new run refuses the directory") {
    const auto again = LocalTrainer::Create(SmallConfig(), Options(dir.path));
    REQUIRE(absl::IsFailedPrecondition(again.status()));
    CHECK(Says(again.status(), "already holds a checkpoint"));
  }
  SECTION("a different experiment may not resume it") {
    proto::TrainConfig other = SmallConfig();
    other.mutable_algorithm()->set_batch_size(32);
    const auto resumed = LocalTrainer::Create(other, Options(dir.path, true));
    REQUIRE(absl::IsFailedPrecondition(resumed.status()));
    CHECK(std::string(resumed.status().message()).find("algorithm.batch_size") !=
          std::string::npos);
  }
  SECTION("a longer run continues the counters, the networks and the logs") {
    proto::TrainConfig longer = SmallConfig();
    longer.set_steps(4500);
    auto trainer = LocalTrainer::Create(longer, Options(dir.path, true));
    REQUIRE(trainer.ok());
    proto::AlgorithmState loaded;
    REQUIRE((*trainer)->algorithm().Save(&loaded).ok());
    CHECK(loaded.SerializeAsString() == saved->algorithm().SerializeAsString());

    const auto result = (*trainer)->Run();
    REQUIRE(result.ok());
    CHECK(result->env_steps == 4500);
    CHECK(result->episodes == 9);
    // The store restarts empty and holds a batch (64) at step 3064: rounds at the even steps
    // 3064..4500.
    CHECK(result->safe_updates == (4500 - 3064) / 2 + 1);
    std::string header;
    const auto episodes = ReadCsv(run.episodes(), &header);
    REQUIRE(episodes.size() == 9);
    CHECK(episodes[6][1] == "7");
    CHECK(Number(episodes[8][0]) == 4500);
    const auto evals = ReadCsv(run.eval(), &header);
    REQUIRE(evals.size() == 3);
    CHECK(evals[2][0] == "4500");
    const auto checkpoint = ReadCheckpoint(run.checkpoint());
    REQUIRE(checkpoint.ok());
    CHECK(checkpoint->env_steps() == 4500);
    CHECK(checkpoint->episodes() == 9);
    // The optimizers went on from the checkpoint's 1001 critic steps.
    CHECK(OptimizerSteps(*checkpoint, "evolution.0.critic_opt") == 1001 + 719);
  }
}

// Rows of eval.csv as (step, mean_return, mean_cost).
struct EvalRow {
  int64_t step;
  double mean_return, mean_cost;
};
std::vector<EvalRow> EvalRows(const RunDir& run) {
  std::string header;
  std::vector<EvalRow> rows;
  for (const auto& row : ReadCsv(run.eval(), &header)) {
    rows.push_back({static_cast<int64_t>(Number(row[0])), Number(row[4]), Number(row[5])});
  }
  return rows;
}

// The row best.pb must hold: the highest return among rows with cost <= budget, the earliest
// on a tie.
std::optional<EvalRow> BestRow(const std::vector<EvalRow>& rows, double budget) {
  std::optional<EvalRow> best;
  for (const EvalRow& r : rows) {
    if (r.mean_cost <= budget && (!best || r.mean_return > best->mean_return)) best = r;
  }
  return best;
}

// Evaluates a checkpoint's policy as the trainer's evaluator does.
EvalResult EvaluateCheckpoint(const proto::Checkpoint& checkpoint) {
  const proto::TrainConfig& c = checkpoint.config();
  auto loaded = LoadCheckpointPolicy(checkpoint);
  REQUIRE(loaded.ok());
  proto::PolicySnapshot snapshot;
  loaded->algorithm->ExportPolicy(&snapshot);
  auto policy = policy::Policy::Create(snapshot, 1);
  REQUIRE(policy.ok());
  Evaluator evaluator(std::move(loaded->scenario), c.eval_episodes(), c.seed(),
                      c.algorithm().trigger_threshold());
  return evaluator.Run(**policy);
}

TEST_CASE("best.pb holds the policy of the best evaluation within the cost budget",
          "[trainer][local]") {
  // Which evaluation qualifies is ImprovesBest's (best_eval_test.cc); here, that the trainer
  // applies it to every evaluation and that best.pb is that evaluation's policy.
  proto::TrainConfig c = SmallConfig();
  c.set_seed(10);         // evaluations with costs 0, 27.5, 28, 158 and 170.5: budgets matter
  c.set_eval_every(500);  // 6 evaluations
  c.mutable_algorithm()->set_cost_limit(1e9);
  TempDir all("best_all");
  const auto result = Train(c, Options(all.path));
  REQUIRE(result.ok());
  const std::vector<EvalRow> rows = EvalRows(RunDir(all.path));
  REQUIRE(rows.size() == 6);
  const std::optional<EvalRow> expected = BestRow(rows, 1e9);
  REQUIRE(expected.has_value());
  REQUIRE(result->best.has_value());
  CHECK(result->best->env_steps == expected->step);
  const auto best = ReadCheckpoint(RunDir(all.path).best());
  REQUIRE(best.ok());
  CHECK(best->env_steps() == expected->step);
  CHECK(best->eval_return() == Approx(expected->mean_return).epsilon(1e-5));
  CHECK(best->eval_cost() == Approx(expected->mean_cost).epsilon(1e-5).margin(1e-9));
  // It is that evaluation's policy: evaluating it again gives the same episodes.
  const EvalResult again = EvaluateCheckpoint(*best);
  CHECK(again.mean_return == best->eval_return());
  CHECK(again.mean_cost == best->eval_cost());

  // Budgets at and just below each cost the evaluations had. td3 ignores cost_limit while
  // learning, so these runs have the same evaluations and only best.pb's choice moves.
  std::set<double> budgets;
  for (const EvalRow& row : rows) {
    for (const double budget : {row.mean_cost, row.mean_cost - 0.5}) {
      if (budget >= 0) budgets.insert(budget);
    }
  }
  std::set<int64_t> chosen;
  for (const double budget : budgets) {
    INFO("budget " << budget);
    c.mutable_algorithm()->set_cost_limit(budget);
    TempDir other("best_budget");
    const auto r = Train(c, Options(other.path));
    REQUIRE(r.ok());
    const std::vector<EvalRow> same = EvalRows(RunDir(other.path));
    REQUIRE(same.size() == rows.size());
    for (size_t k = 0; k < rows.size(); ++k) CHECK(same[k].mean_cost == rows[k].mean_cost);
    const std::optional<EvalRow> want = BestRow(rows, budget);
    REQUIRE(r->best.has_value() == want.has_value());
    if (want) {
      CHECK(r->best->env_steps == want->step);
      chosen.insert(want->step);
    }
    CHECK(std::filesystem::exists(RunDir(other.path).best()) == want.has_value());
  }
  // Not vacuous: the budgets picked different evaluations.
  CHECK(chosen.size() >= 3);
}

TEST_CASE("A resumed run keeps the best evaluation from before the resume", "[trainer][local]") {
  proto::TrainConfig c = SmallConfig();
  c.set_eval_every(500);
  c.mutable_algorithm()->set_cost_limit(1e9);
  c.set_steps(1500);
  TempDir dir("best_resume");
  const RunDir run(dir.path);
  const auto first = Train(c, Options(dir.path));
  REQUIRE(first.ok());
  REQUIRE(first->best.has_value());
  SECTION("the resumed run compares against best.pb's return") {
    c.set_steps(3000);
    const auto second = Train(c, Options(dir.path, true));
    REQUIRE(second.ok());
    const std::vector<EvalRow> rows = EvalRows(run);
    REQUIRE(rows.size() == 6);
    const std::optional<EvalRow> expected = BestRow(rows, 1e9);
    REQUIRE(second->best.has_value());
    CHECK(second->best->env_steps == expected->step);
    const auto best = ReadCheckpoint(run.best());
    REQUIRE(best.ok());
    CHECK(best->env_steps() == expected->step);
  }
  SECTION("a best.pb no later evaluation can beat survives the resume") {
    auto best = ReadCheckpoint(run.best());
    REQUIRE(best.ok());
    best->set_eval_return(1e9);
    REQUIRE(WriteCheckpoint(run.best(), *best).ok());
    c.set_steps(3000);
    const auto second = Train(c, Options(dir.path, true));
    REQUIRE(second.ok());
    REQUIRE(second->best.has_value());
    CHECK(second->best->env_steps == first->best->env_steps);
    CHECK(second->best->mean_return == 1e9);
    const auto after = ReadCheckpoint(run.best());
    REQUIRE(after.ok());
    CHECK(after->SerializeAsString() == best->SerializeAsString());
  }

  // A new run may not start in a directory that holds a run's best.pb.
  std::filesystem::remove(RunDir(dir.path).checkpoint());
  const auto fresh = LocalTrainer::Create(c, Options(dir.path));
  REQUIRE(absl::IsFailedPrecondition(fresh.status()));
  CHECK(std::string(fresh.status().message()).find("best.pb") != std::string::npos);
}

TEST_CASE("Resume needs a checkpoint", "[trainer][local]") {
  TempDir dir("no_checkpoint");
  const auto made = LocalTrainer::Create(SmallConfig(), Options(dir.path, true));
  REQUIRE(absl::IsNotFound(made.status()));
  CHECK(Says(made.status(), "no checkpoint to resume in '" + dir.path + "'"));
}

TEST_CASE("Bad configs are refused before anything runs", "[trainer][local]") {
  TempDir dir("bad");
  proto::TrainConfig c = SmallConfig();
  c.mutable_algorithm()->set_actor_lr(-1);
  auto made = LocalTrainer::Create(c, Options(dir.path));
  REQUIRE(absl::IsInvalidArgument(made.status()));
  CHECK(std::string(made.status().message()).find("algorithm.actor_lr") != std::string::npos);
  c = SmallConfig();
  c.set_scenario("no_such_scenario");
  made = LocalTrainer::Create(c, Options(dir.path));
  REQUIRE(absl::IsInvalidArgument(made.status()));
  CHECK(Says(made.status(), "unknown scenario 'no_such_scenario'"));
  CHECK_FALSE(std::filesystem::exists(RunDir(dir.path).checkpoint()));
}

TEST_CASE("UBSRL trains both stores and logs its multipliers", "[trainer][local]") {
  TempDir dir("ubsrl");
  // Long enough for the early policy to leave the safe band (|x| > 0.975) now and then.
  proto::TrainConfig c = SmallConfig("ubsrl");
  c.set_steps(6000);
  c.mutable_algorithm()->set_batch_size(32);
  const auto result = Train(c, Options(dir.path));
  REQUIRE(result.ok());
  CHECK(result->env_steps == 6000);
  CHECK(result->safe_updates == 2501);
  REQUIRE(result->unsafe_transitions >= 32);
  // U_D holds a batch from its 32nd transition on (it never overflows: capacity 10000), and
  // from then every round steps on it: at least one round per two later transitions.
  CHECK(result->unsafe_updates >= (result->unsafe_transitions - 32) / 2);
  CHECK(result->unsafe_updates <= result->safe_updates);
  std::string header;
  ReadCsv(RunDir(dir.path).eval(), &header);
  CHECK(header.find("lambda1") != std::string::npos);
  const auto checkpoint = ReadCheckpoint(RunDir(dir.path).checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->algorithm().algo() == "ubsrl");
  // Each U_D update is a Lyapunov step and (critic_unsafe_fraction 1) an evolution critic
  // fit besides the U_S ones.
  CHECK(OptimizerSteps(*checkpoint, "recovery.0.lyapunov_opt") == result->unsafe_updates);
  CHECK(OptimizerSteps(*checkpoint, "evolution.0.critic_opt") ==
        result->safe_updates + result->unsafe_updates);
  CHECK(OptimizerSteps(*checkpoint, "evolution.0.actor_opt") == 2501 / 2);
}

// The contents of a store as a resume must bring them back: size, ids, every priority.
struct StoreContents {
  size_t size;
  uint64_t total_inserts;
  std::vector<double> priorities;  // of the stored ids, oldest first
  float first_value = 0;           // of the oldest stored row
};
StoreContents ContentsOf(const replay::PrioritizedReplay& r) {
  StoreContents c{r.size(), r.total_inserts(), {}};
  for (uint64_t id = r.total_inserts() - r.size(); id < r.total_inserts(); ++id) {
    c.priorities.push_back(r.Priority(id));
  }
  if (r.size() > 0) c.first_value = r.Row(r.total_inserts() - r.size())[0];
  return c;
}

TEST_CASE("With checkpoint_replay a resume gets both stores back with their priorities",
          "[trainer][local]") {
  TempDir dir("replay");
  proto::TrainConfig c = SmallConfig("ubsrl");
  c.set_steps(6000);
  c.set_checkpoint_every(2000);
  c.set_checkpoint_replay(true);
  c.mutable_algorithm()->set_batch_size(32);
  StoreContents safe, unsafe;
  {
    auto trainer = LocalTrainer::Create(c, Options(dir.path));
    REQUIRE(trainer.ok());
    REQUIRE((*trainer)->Run().ok());
    safe = ContentsOf((*trainer)->loop().safe_store().replay());
    REQUIRE((*trainer)->loop().unsafe_store() != nullptr);
    unsafe = ContentsOf((*trainer)->loop().unsafe_store()->replay());
  }
  REQUIRE(unsafe.size >= 32);
  const RunDir run(dir.path);
  const auto checkpoint = ReadCheckpoint(run.checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->safe_replay_file() == "replay-safe-6000.bin");
  CHECK(checkpoint->unsafe_replay_file() == "replay-unsafe-6000.bin");
  // The files of the checkpoints at 2000 and 4000 are gone.
  std::vector<std::string> replay_files;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("replay-", 0) == 0) replay_files.push_back(name);
  }
  std::sort(replay_files.begin(), replay_files.end());
  CHECK(replay_files == std::vector<std::string>{"replay-safe-6000.bin", "replay-unsafe-6000.bin"});

  proto::TrainConfig longer = c;
  longer.set_steps(6500);
  auto resumed = LocalTrainer::Create(longer, Options(dir.path, true));
  REQUIRE(resumed.ok());
  const StoreContents safe_back = ContentsOf((*resumed)->loop().safe_store().replay());
  const StoreContents unsafe_back = ContentsOf((*resumed)->loop().unsafe_store()->replay());
  CHECK(safe_back.size == safe.size);
  CHECK(safe_back.total_inserts == safe.total_inserts);
  CHECK(safe_back.priorities == safe.priorities);
  CHECK(safe_back.first_value == safe.first_value);
  CHECK(unsafe_back.size == unsafe.size);
  CHECK(unsafe_back.priorities == unsafe.priorities);
  // Full stores: the resumed run updates from its first round (the last one of the run
  // before was at step 6000; rounds at every 2nd step after it).
  const auto result = (*resumed)->Run();
  REQUIRE(result.ok());
  CHECK(result->safe_updates == 250);

  SECTION("a missing replay file is refused by name") {
    std::filesystem::remove(dir.path + "/replay-unsafe-6500.bin");
    longer.set_steps(7000);
    const auto again = LocalTrainer::Create(longer, Options(dir.path, true));
    REQUIRE_FALSE(again.ok());
    CHECK(Says(again.status(), "names the replay file"));
    CHECK(Says(again.status(), "replay-unsafe-6500.bin', which is missing"));
  }
}

TEST_CASE("concurrent_tiers runs are reproducible and train both stores", "[trainer][local]") {
  // The recovery step runs on the algorithm's worker thread in every round with two
  // batches: two runs with the same seed must still agree to the bit (a data race between
  // the tiers would show here), and both stores must have been trained.
  TempDir a("concurrent_a"), b("concurrent_b");
  proto::TrainConfig c = SmallConfig("ubsrl");
  c.set_steps(6000);
  c.mutable_algorithm()->set_batch_size(32);
  c.mutable_algorithm()->set_concurrent_tiers(true);
  const auto ra = Train(c, Options(a.path));
  const auto rb = Train(c, Options(b.path));
  REQUIRE((ra.ok() && rb.ok()));
  CHECK(ra->safe_updates == 2501);
  REQUIRE(ra->unsafe_transitions >= 32);
  CHECK(ra->unsafe_updates >= (ra->unsafe_transitions - 32) / 2);
  CHECK(ra->unsafe_updates == rb->unsafe_updates);
  const auto ca = ReadCheckpoint(RunDir(a.path).checkpoint());
  const auto cb = ReadCheckpoint(RunDir(b.path).checkpoint());
  REQUIRE((ca.ok() && cb.ok()));
  CHECK(OptimizerSteps(*ca, "recovery.0.lyapunov_opt") == ra->unsafe_updates);
  CHECK(OptimizerSteps(*ca, "evolution.0.critic_opt") == ra->safe_updates + ra->unsafe_updates);
  CHECK(ca->SerializeAsString() == cb->SerializeAsString());
  std::string header;
  const auto ea = ReadCsv(RunDir(a.path).eval(), &header);
  const auto eb = ReadCsv(RunDir(b.path).eval(), &header);
  CHECK(ea == eb);
}

TEST_CASE("A stop request ends the run with a checkpoint", "[trainer][local]") {
  TempDir dir("stop");
  proto::TrainConfig c = SmallConfig();
  c.set_steps(100000000);
  c.set_checkpoint_every(50000000);
  std::atomic<bool> done{false};
  // Keeps requesting until Run() returns: Run() clears the flag when it installs its handlers.
  std::thread stopper([&done] {
    while (!done.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      RequestStop();
    }
  });
  auto trainer = LocalTrainer::Create(c, {.out_dir = dir.path, .progress = nullptr});
  REQUIRE(trainer.ok());
  const auto result = (*trainer)->Run();
  done = true;
  stopper.join();
  REQUIRE(result.ok());
  CHECK(result->stopped);
  CHECK(result->env_steps < c.steps());
  const auto checkpoint = ReadCheckpoint(RunDir(dir.path).checkpoint());
  REQUIRE(checkpoint.ok());
  CHECK(checkpoint->env_steps() == result->env_steps);
}

}  // namespace
}  // namespace ubsrl::trainer
