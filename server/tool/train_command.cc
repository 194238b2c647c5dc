// `ubsrl train`: the learner service and actor processes on loopback (RunDistributed), or
// with --local one-process training (server/trainer/local_trainer.h). The run's
// config is the --config file (else, with --resume, the checkpoint's; else the TrainConfig
// defaults) with the flags given on the command line applied on top. Exit codes as in
// commands.h: 2 for bad flags, a bad config or an unusable --out, 1 for a failure while
// training, 3 for a run stopped by SIGINT/SIGTERM (its checkpoint written), 0 when done.
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_format.h"
#include "common/algo/config_validation.h"
#include "common/child_process.h"
#include "common/status.h"
#include "common/stop_signal.h"
#include "server/tool/commands.h"
#include "server/tool/config_flags.h"
#include "server/trainer/local_trainer.h"
#include "server/trainer/run_dir.h"

namespace ubsrl::tool {
namespace {

struct TrainOptions {
  bool local = false;
  std::string out;
  bool resume = false;
  ConfigFlags config;
  std::optional<int> actors;  // default: the cores available less one, at least 1
  std::optional<int> envs;    // default 1
  // How far the actors may run ahead of the learner (RunDistributed). Defaults far smaller
  // than the standalone binaries' (which are set for ingest throughput): the learner here
  // trains, so it, not the transport, sets the pace, and a small window keeps the data close
  // to what --local would collect with the newest parameters.
  std::optional<int> batch_transitions;     // default kBatchTransitions
  std::optional<int> max_unacked_batches;   // default: MaxUnackedBatches()
  std::optional<int> queue_batches;         // default kQueueBatches
  std::optional<int64_t> tolerance_rounds;  // default kToleranceRounds
  std::optional<int> snapshot_every;        // default: ubsrl-learner's (20 update rounds)
  // One actor of one env in lockstep with the learner (ubsrl-learner --lockstep): the
  // --local run of the same config, update for update.
  bool lockstep = false;
};

// The actor-lead window's defaults. The transitions an actor stepped that the learner has not
// yet stored are at most (max_unacked_batches + 1) * batch_transitions (sent and unacked, plus
// the open batch), plus the learner's queue_batches * batch_transitions and the batch a
// stream holds back while the queue is full, plus tolerance_rounds * update_every that the
// rate limiter lets in ahead of the update rounds: (5 + 2 + 1) * 32 + 16 * 2 = 288 env steps
// on the circle config with one actor, where the standalone defaults allow
// (64 + 1 + 16 + 1) * 256 + 256 * 2 = 21,504 (docs/distributed.md, the actor's lead).
constexpr int kBatchTransitions = 32;
constexpr int kQueueBatches = 2;
constexpr int64_t kToleranceRounds = 16;

// Room for two steps of `envs` environments (the actor needs one) and at least 4 batches.
int MaxUnackedBatches(int envs, int batch_transitions) {
  const int per_step = (envs + batch_transitions - 1) / batch_transitions;
  return std::max(4, 2 * per_step);
}

// The default actor count: one core for the learner, the others for actors.
int DefaultActors() {
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  return std::max(cores - 1, 1);
}

std::string Percent(double share) { return absl::StrFormat("%.0f%%", 100 * share); }

void PrintResult(const trainer::TrainResult& result, bool has_recovery_tier,
                 const std::string& out) {
  const std::string checkpoint = trainer::RunDir(out).checkpoint();
  if (has_recovery_tier) {
    std::printf(
        "%s at env step %lld: %lld episodes, %lld safe + %lld unsafe updates (%lld transitions "
        "to the unsafe store) in %.1f s; checkpoint %s\n",
        result.stopped ? "stopped" : "done", static_cast<long long>(result.env_steps),
        static_cast<long long>(result.episodes), static_cast<long long>(result.safe_updates),
        static_cast<long long>(result.unsafe_updates),
        static_cast<long long>(result.unsafe_transitions), result.seconds, checkpoint.c_str());
  } else {
    std::printf("%s at env step %lld: %lld episodes, %lld updates in %.1f s; checkpoint %s\n",
                result.stopped ? "stopped" : "done", static_cast<long long>(result.env_steps),
                static_cast<long long>(result.episodes),
                static_cast<long long>(result.safe_updates), result.seconds, checkpoint.c_str());
  }
  if (result.last_eval.has_value()) {
    const trainer::EvalResult& e = *result.last_eval;
    std::printf("last evaluation: success %s, risk %s, timeout %s, return %.3f, cost %.2f\n",
                Percent(e.success_rate).c_str(), Percent(e.risk_rate).c_str(),
                Percent(e.timeout_rate).c_str(), e.mean_return, e.mean_cost);
  }
  if (result.best) {
    std::printf(
        "best safe evaluation: env step %lld, return %.3f, cost %.2f; its policy is %s "
        "(ubsrl eval --run %s --best)\n",
        static_cast<long long>(result.best->env_steps), result.best->mean_return,
        result.best->mean_cost, trainer::RunDir(out).best().c_str(), out.c_str());
  } else if (result.last_eval) {
    std::printf("no evaluation was within the cost budget, so there is no best.pb\n");
  }
  if (result.stopped) std::printf("continue with the same command and --resume\n");
}

// The config flags as ubsrl-learner takes them (the config path made absolute).
std::vector<std::string> ConfigArgs(const ConfigFlags& f) {
  std::vector<std::string> args;
  if (!f.config.empty()) {
    std::error_code error;
    args.insert(args.end(), {"--config", std::filesystem::absolute(f.config, error).string()});
  }
  if (f.scenario) args.insert(args.end(), {"--scenario", *f.scenario});
  if (f.algo) args.insert(args.end(), {"--algo", *f.algo});
  if (f.steps) args.insert(args.end(), {"--steps", std::to_string(*f.steps)});
  if (f.seed) args.insert(args.end(), {"--seed", std::to_string(*f.seed)});
  if (f.robots) args.insert(args.end(), {"--robots", std::to_string(*f.robots)});
  return args;
}

// `ubsrl train` without --local: ubsrl-learner and --actors ubsrl-actor processes on loopback.
// The learner's progress line shows on this terminal; each actor logs to DIR/actor-<i>.log.
// A Ctrl-C reaches the whole process group: the learner writes its checkpoint and tells the
// actors, which flush and exit; a SIGTERM to this process alone is passed to the learner.
int RunDistributed(const TrainOptions& o) {
  auto config = BuildConfig(o.config, o.resume, o.out);
  if (!config.ok()) {
    PrintError(std::string(config.status().message()));
    return kExitUsage;
  }
  if (absl::Status s = algo::ValidateTrainConfig(*config); !s.ok()) {
    PrintError(std::string(s.message()));
    return kExitUsage;
  }
  std::error_code error;
  std::filesystem::create_directories(o.out, error);
  if (error) {
    PrintError("cannot create output directory '" + o.out + "': " + error.message());
    return kExitUsage;
  }
  const std::string bin = ExecutableDir();
  const std::string port_file = o.out + "/.learner.port";
  std::filesystem::remove(port_file, error);
  std::vector<std::string> learner_args = {bin + "/ubsrl-learner",
                                           "--out",
                                           o.out,
                                           "--address",
                                           "127.0.0.1:0",
                                           "--port-file",
                                           port_file,
                                           "--queue-batches",
                                           std::to_string(o.queue_batches.value_or(kQueueBatches))};
  if (o.lockstep) {
    learner_args.push_back("--lockstep");
  } else {
    learner_args.insert(
        learner_args.end(),
        {"--tolerance-rounds", std::to_string(o.tolerance_rounds.value_or(kToleranceRounds))});
  }
  if (o.resume) learner_args.push_back("--resume");
  if (o.snapshot_every) {
    learner_args.insert(learner_args.end(),
                        {"--snapshot-every", std::to_string(*o.snapshot_every)});
  }
  for (std::string& a : ConfigArgs(o.config)) learner_args.push_back(std::move(a));

  StopSignalScope signals;
  auto learner = ChildProcess::Spawn(learner_args, /*log=*/"");
  if (!learner.ok()) {
    PrintError(std::string(learner.status().message()));
    return kExitFailure;
  }
  // The learner writes its port once it listens; it exits 2 on a bad config or run folder
  // (its own one-line error is on the terminal then).
  int port = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (port == 0) {
    if (std::optional<int> code = learner->Poll()) return *code == 0 ? kExitFailure : *code;
    std::ifstream(port_file) >> port;
    if (std::chrono::steady_clock::now() > deadline || StopRequested()) {
      PrintError("the learner did not start listening; stopping it");
      learner->Stop(std::chrono::seconds(15));
      return kExitFailure;
    }
    if (port == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::string address = absl::StrFormat("127.0.0.1:%d", port);
  const int count = o.lockstep ? 1 : o.actors.value_or(DefaultActors());
  const int envs = o.envs.value_or(1);
  const int batch = o.batch_transitions.value_or(kBatchTransitions);
  const int unacked = o.max_unacked_batches.value_or(MaxUnackedBatches(envs, batch));
  std::vector<ChildProcess> actors;
  for (int i = 0; i < count; ++i) {
    const std::string id = absl::StrFormat("actor-%d", i + 1);
    auto actor = ChildProcess::Spawn(
        {bin + "/ubsrl-actor", "--learner", address, "--envs", std::to_string(envs), "--id", id,
         "--batch-transitions", std::to_string(batch), "--max-unacked-batches",
         std::to_string(unacked)},
        absl::StrFormat("%s/%s.log", o.out, id));
    if (!actor.ok()) {
      PrintError(std::string(actor.status().message()));
      learner->Stop(std::chrono::seconds(15));
      return kExitFailure;
    }
    actors.push_back(*std::move(actor));
  }
  std::printf(
      "%s with %d actor process(es) of %d env(s) each; learner on %s (ubsrl status --learner "
      "%s); actor logs in %s/actor-*.log\n",
      o.resume ? "resuming" : "training", count, envs, address.c_str(), address.c_str(),
      o.out.c_str());
  std::fflush(stdout);

  bool forwarded = false;
  std::vector<bool> reported(actors.size(), false);
  std::optional<int> learner_code;
  while (!(learner_code = learner->Poll()).has_value()) {
    if (StopRequested() && !forwarded) {
      learner->Signal(SIGTERM);  // a no-op when the terminal's SIGINT already reached it
      forwarded = true;
    }
    int alive = 0, clean = 0;  // clean: exited 0, i.e. told to stop by the learner
    for (size_t i = 0; i < actors.size(); ++i) {
      const std::optional<int> code = actors[i].Poll();
      if (!code.has_value()) {
        ++alive;
      } else if (*code == 0) {
        ++clean;
      }
      if (code.has_value() && !reported[i]) {
        reported[i] = true;
        if (*code != 0) {
          PrintError(absl::StrFormat("actor-%d exited with code %d (see %s/actor-%d.log)", i + 1,
                                     *code, o.out, i + 1));
        }
      }
    }
    if (alive == 0 && clean == 0 && !forwarded) {
      PrintError("every actor has exited; stopping the learner (it writes its checkpoint)");
      learner->Signal(SIGTERM);
      forwarded = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // The learner told the actors to stop; give them a moment to flush, then make sure.
  for (ChildProcess& a : actors) {
    if (!a.Wait(std::chrono::seconds(10)).has_value()) a.Stop(std::chrono::seconds(5));
  }
  if (*learner_code != 0) return *learner_code;
  auto checkpoint = trainer::ReadCheckpoint(trainer::RunDir(o.out).checkpoint());
  if (!checkpoint.ok()) {
    PrintError(std::string(checkpoint.status().message()));
    return kExitFailure;
  }
  const bool stopped = checkpoint->env_steps() < checkpoint->config().steps();
  std::printf("%s at env step %lld: %lld episodes; checkpoint %s\n", stopped ? "stopped" : "done",
              static_cast<long long>(checkpoint->env_steps()),
              static_cast<long long>(checkpoint->episodes()),
              trainer::RunDir(o.out).checkpoint().c_str());
  auto best = trainer::ReadCheckpoint(trainer::RunDir(o.out).best());
  if (best.ok()) {
    std::printf(
        "best safe evaluation: env step %lld, return %.3f, cost %.2f; its policy is %s "
        "(ubsrl eval --run %s --best)\n",
        static_cast<long long>(best->env_steps()), best->eval_return(), best->eval_cost(),
        trainer::RunDir(o.out).best().c_str(), o.out.c_str());
  }
  if (stopped) std::printf("continue with the same command and --resume\n");
  return stopped ? kExitStopped : kExitOk;
}

int RunTrain(const TrainOptions& o) {
  // Checked up front, which the actors would otherwise each refuse after the learner started.
  if (!o.local && o.max_unacked_batches) {
    const int batch = o.batch_transitions.value_or(kBatchTransitions);
    const int envs = o.envs.value_or(1);
    const int per_step = (envs + batch - 1) / batch;
    if (*o.max_unacked_batches < per_step) {
      PrintError(absl::StrFormat(
          "--max-unacked-batches %d cannot hold one step of %d envs in batches of %d rows; "
          "give at least %d",
          *o.max_unacked_batches, envs, batch, per_step));
      return kExitUsage;
    }
  }
  if (!o.local && o.lockstep) {
    // Lockstep reproduces the --local run: one actor stepping one env, from the run's start.
    const std::pair<bool, const char*> not_with_lockstep[] = {
        {o.actors.has_value() && *o.actors != 1, "--actors other than 1"},
        {o.envs.has_value() && *o.envs != 1, "--envs other than 1"},
        {o.tolerance_rounds.has_value(), "--tolerance-rounds"},
        {o.snapshot_every.has_value(), "--snapshot-every"},
        {o.resume, "--resume"}};
    for (const auto& [set, what] : not_with_lockstep) {
      if (!set) continue;
      PrintError(absl::StrFormat(
          "--lockstep runs one actor of one env in step with the learner from the run's start "
          "(a snapshot after every update round); not with %s",
          what));
      return kExitUsage;
    }
  }
  if (!o.local) return RunDistributed(o);
  const std::pair<bool, const char*> distributed_only[] = {
      {o.lockstep, "--lockstep"},
      {o.actors.has_value(), "--actors"},
      {o.envs.has_value(), "--envs"},
      {o.batch_transitions.has_value(), "--batch-transitions"},
      {o.max_unacked_batches.has_value(), "--max-unacked-batches"},
      {o.queue_batches.has_value(), "--queue-batches"},
      {o.tolerance_rounds.has_value(), "--tolerance-rounds"},
      {o.snapshot_every.has_value(), "--snapshot-every"}};
  for (const auto& [set, flag] : distributed_only) {
    if (!set) continue;
    PrintError(std::string(flag) +
               " is for the learner and actor processes; --local trains in this process");
    return kExitUsage;
  }
  auto config = BuildConfig(o.config, o.resume, o.out);
  if (!config.ok()) {
    PrintError(std::string(config.status().message()));
    return kExitUsage;
  }
  auto made = trainer::LocalTrainer::Create(*config, {.out_dir = o.out, .resume = o.resume});
  if (!made.ok()) {
    PrintError(std::string(made.status().message()));
    return kExitUsage;
  }
  trainer::LocalTrainer& t = **made;
  const proto::TrainConfig& c = t.config();
  std::printf("%s %s on %s (%d robot(s)), %lld env steps, seed %llu, output %s\n",
              o.resume ? "resuming" : "training", c.algorithm().algo().c_str(),
              c.scenario().c_str(), c.robots(), static_cast<long long>(c.steps()),
              static_cast<unsigned long long>(c.seed()), o.out.c_str());
  PrintTrainingNotes(c);
  std::fflush(stdout);
  auto result = t.Run();
  if (!result.ok()) {
    PrintError("training failed: " + std::string(result.status().message()));
    return kExitFailure;
  }
  PrintResult(*result, algo::AlgorithmUsesUnsafeStore(c.algorithm().algo()), o.out);
  return result->stopped ? kExitStopped : kExitOk;
}

}  // namespace

void AddTrainCommand(CLI::App& app, int* exit_code) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* c = app.add_subcommand(
      "train", "train a policy (flags override --config); Ctrl-C stops with a checkpoint, exit 3");
  c->add_flag("--local", o->local,
              "train in this process, without the learner service and actor processes");
  c->add_option("--out", o->out, "run directory: config, CSV logs, checkpoint.pb, best.pb")
      ->required();
  c->add_flag("--resume", o->resume, "continue the run checkpointed in --out");
  AddConfigFlags(c, &o->config);
  c->add_option("--actors", o->actors,
                "actor processes (not with --local; default: the cores less one, at least 1)")
      ->check(CLI::Range(1, 1024));
  c->add_option("--envs", o->envs, "environments per actor process (not with --local)")
      ->check(CLI::Range(1, 4096));
  // Passed to ubsrl-actor and ubsrl-learner, whose flags of these names they are.
  c->add_option("--batch-transitions", o->batch_transitions,
                absl::StrFormat("transitions per actor batch (not with --local; default %d)",
                                kBatchTransitions))
      ->check(CLI::Range(1, 4096));
  c->add_option("--max-unacked-batches", o->max_unacked_batches,
                "batches an actor may have sent and not had acked (not with --local; default "
                "4, or two steps of --envs)")
      ->check(CLI::Range(1, 65536));
  c->add_option("--queue-batches", o->queue_batches,
                absl::StrFormat("the learner's ingest queue, in batches (not with --local; "
                                "default %d)",
                                kQueueBatches))
      ->check(CLI::Range(2, 1 << 16));
  c->add_option("--tolerance-rounds", o->tolerance_rounds,
                absl::StrFormat("update rounds the data may run ahead of the learner (not with "
                                "--local; default %d)",
                                kToleranceRounds))
      ->check(CLI::Range(int64_t{0}, int64_t{1} << 30));
  c->add_option("--snapshot-every", o->snapshot_every,
                "update rounds between parameter snapshots (not with --local; default: "
                "ubsrl-learner's, 20)")
      ->check(CLI::Range(1, 1 << 20));
  c->add_flag("--lockstep", o->lockstep,
              "one actor of one env that waits for the snapshot of every update round: the "
              "--local run of the same config, update for update (not with --local)");
  c->callback([o, exit_code] { *exit_code = RunTrain(*o); });
}

}  // namespace ubsrl::tool
