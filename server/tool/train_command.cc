// `ubsrl train --local`: one-process training (server/trainer/local_trainer.h). The run's
// config is the --config file (else, with --resume, the checkpoint's; else the TrainConfig
// defaults) with the flags given on the command line applied on top. Exit codes as in
// commands.h: 2 for bad flags, a bad config or an unusable --out, 1 for a failure while
// training, 3 for a run stopped by SIGINT/SIGTERM (its checkpoint written), 0 when done.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "absl/strings/str_format.h"
#include "common/algo/config_validation.h"
#include "common/nn/bf16_gemm.h"
#include "common/status.h"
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
};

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

int RunTrain(const TrainOptions& o) {
  if (!o.local) {
    PrintError(
        "the distributed learner is not available yet; pass --local to train in this process");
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
  if (c.update_after() >= c.steps()) {
    PrintError(absl::StrFormat(
        "warning: update_after (%d) is not below steps (%d): this run takes no update round "
        "and will not learn",
        c.update_after(), c.steps()));
  }
  if (c.algorithm().precision() == "bf16" && !nn::Bf16Supported()) {
    std::printf(
        "note: this CPU has no AVX512-BF16, so the bf16 products are emulated (the same "
        "rounding, slower than fp32)\n");
  }
  if (c.algorithm().concurrent_tiers()) {
    const unsigned cores = std::thread::hardware_concurrency();
    std::printf(
        "note: concurrent_tiers: the recovery tier trains on a second thread beside the "
        "evolution tier%s\n",
        cores == 1 ? " (this machine has one core, so it only adds overhead)" : "");
  }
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
      "train",
      "train a policy (flags override --config); Ctrl-C stops with a checkpoint, exit 3");
  c->add_flag("--local", o->local, "train in this process (the only mode for now)");
  c->add_option("--out", o->out, "run directory: config, CSV logs, checkpoint.pb, best.pb")
      ->required();
  c->add_flag("--resume", o->resume, "continue the run checkpointed in --out");
  AddConfigFlags(c, &o->config);
  c->callback([o, exit_code] { *exit_code = RunTrain(*o); });
}

}  // namespace ubsrl::tool
