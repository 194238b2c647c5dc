#include "server/tool/train_command.h"

#include <cstdio>
#include <string>
#include <thread>

#include "absl/flags/flag.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_format.h"
#include "common/algo/config_validation.h"
#include "common/nn/bf16_gemm.h"
#include "common/status.h"
#include "server/tool/commands.h"
#include "server/tool/flags.h"
#include "server/trainer/local_trainer.h"
#include "server/trainer/run_dir.h"

namespace ubsrl::tool {
namespace {

// The config file, the checkpoint's config or the defaults, with the given flags on top.
absl::StatusOr<proto::TrainConfig> BuildConfig(const std::string& out, bool resume) {
  proto::TrainConfig config;
  const std::string file = absl::GetFlag(FLAGS_config);
  if (!file.empty()) {
    auto loaded = algo::LoadTrainConfig(file);
    if (!loaded.ok()) return loaded.status();
    config = *std::move(loaded);
  } else if (resume) {
    auto checkpoint = trainer::ReadCheckpoint(trainer::RunDir(out).checkpoint());
    if (absl::IsNotFound(checkpoint.status())) {
      return absl::NotFoundError(absl::StrFormat("--resume: no checkpoint in '%s'", out));
    }
    if (!checkpoint.ok()) return WithContext("--resume", checkpoint.status());
    config = checkpoint->config();
  }
  if (FlagGiven("scenario")) config.set_scenario(absl::GetFlag(FLAGS_scenario));
  if (FlagGiven("robots")) config.set_robots(absl::GetFlag(FLAGS_robots));
  if (FlagGiven("seed")) config.set_seed(absl::GetFlag(FLAGS_seed));
  if (FlagGiven("steps")) config.set_steps(absl::GetFlag(FLAGS_steps));
  if (FlagGiven("algo")) config.mutable_algorithm()->set_algo(absl::GetFlag(FLAGS_algo));
  return config;
}

std::string Percent(double share) { return absl::StrFormat("%.0f%%", 100 * share); }

}  // namespace

int TrainCommand(const std::vector<std::string>& args) {
  if (!args.empty()) {
    PrintError("'train' takes flags only; unexpected argument '" + args.front() + "'");
    return kExitUsage;
  }
  if (!absl::GetFlag(FLAGS_local)) {
    PrintError(
        "the distributed learner is not available yet; pass --local to train in this process");
    return kExitUsage;
  }
  const std::string out = absl::GetFlag(FLAGS_out);
  if (out.empty()) {
    PrintError("--out DIR is required (the run's config, logs and checkpoint go there)");
    return kExitUsage;
  }
  const bool resume = absl::GetFlag(FLAGS_resume);
  auto config = BuildConfig(out, resume);
  if (!config.ok()) {
    PrintError(std::string(config.status().message()));
    return kExitUsage;
  }
  auto made = trainer::LocalTrainer::Create(*config, {.out_dir = out, .resume = resume});
  if (!made.ok()) {
    PrintError(std::string(made.status().message()));
    return kExitUsage;
  }
  trainer::LocalTrainer& t = **made;
  const proto::TrainConfig& c = t.config();
  std::printf("%s %s on %s (%d robot(s)), %lld env steps, seed %llu, output %s\n",
              resume ? "resuming" : "training", c.algorithm().algo().c_str(), c.scenario().c_str(),
              c.robots(), static_cast<long long>(c.steps()),
              static_cast<unsigned long long>(c.seed()), out.c_str());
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
  std::printf(
      "%s at env step %lld: %lld episodes, %lld safe + %lld unsafe updates (%lld transitions "
      "to the unsafe store) in %.1f s; checkpoint %s\n",
      result->stopped ? "stopped" : "done", static_cast<long long>(result->env_steps),
      static_cast<long long>(result->episodes), static_cast<long long>(result->safe_updates),
      static_cast<long long>(result->unsafe_updates),
      static_cast<long long>(result->unsafe_transitions), result->seconds,
      trainer::RunDir(out).checkpoint().c_str());
  if (result->last_eval.has_value()) {
    const trainer::EvalResult& e = *result->last_eval;
    std::printf("last evaluation: success %s, risk %s, timeout %s, return %.3f, cost %.2f\n",
                Percent(e.success_rate).c_str(), Percent(e.risk_rate).c_str(),
                Percent(e.timeout_rate).c_str(), e.mean_return, e.mean_cost);
  }
  if (result->best) {
    std::printf(
        "best safe evaluation: env step %lld, return %.3f, cost %.2f; its policy is %s "
        "(ubsrl eval --run %s --best)\n",
        static_cast<long long>(result->best->env_steps), result->best->mean_return,
        result->best->mean_cost, trainer::RunDir(out).best().c_str(), out.c_str());
  } else if (result->last_eval) {
    std::printf("no evaluation was within the cost budget, so there is no best.pb\n");
  }
  if (result->stopped) std::printf("continue with the same command and --resume\n");
  return kExitOk;
}

}  // namespace ubsrl::tool
