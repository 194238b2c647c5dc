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
#include "server/trainer/local_trainer.h"
#include "server/trainer/run_dir.h"
#include "sim/registry.h"

namespace ubsrl::tool {
namespace {

struct TrainOptions {
  bool local = false;
  std::string out, config;
  bool resume = false;
  std::optional<std::string> scenario, algo;
  std::optional<int64_t> steps;
  std::optional<uint64_t> seed;
  std::optional<int> robots;
};

// Where the run's config came from, to name the real cause of an error: a flag, a field of
// the config file, or of the resumed checkpoint's config.
struct ConfigSources {
  const TrainOptions& flags;
  std::string base;  // "the config file 'F'", "the checkpoint's config" or "" (defaults)

  // "--robots", "robots (set in the config file 'F')" or "robots".
  std::string Name(const std::string& field, bool flag_given) const {
    if (flag_given) return "--" + field;
    if (base.empty()) return field;
    return field + " (set in " + base + ")";
  }
};

// The config file, the checkpoint's config or the defaults, with the given flags on top.
absl::StatusOr<proto::TrainConfig> BuildConfig(const TrainOptions& o, ConfigSources* sources) {
  proto::TrainConfig config;
  if (!o.config.empty()) {
    auto loaded = algo::LoadTrainConfig(o.config);
    if (!loaded.ok()) return WithContext("--config", loaded.status());
    config = *std::move(loaded);
    sources->base = "the config file '" + o.config + "'";
  } else if (o.resume) {
    auto checkpoint = trainer::ReadCheckpoint(trainer::RunDir(o.out).checkpoint());
    if (absl::IsNotFound(checkpoint.status())) {
      return absl::NotFoundError(absl::StrFormat("--resume: no checkpoint in '%s'", o.out));
    }
    if (!checkpoint.ok()) return WithContext("--resume", checkpoint.status());
    config = checkpoint->config();
    sources->base = "the checkpoint's config";
  }
  if (o.scenario) config.set_scenario(*o.scenario);
  if (o.robots) config.set_robots(*o.robots);
  if (o.seed) config.set_seed(*o.seed);
  if (o.steps) config.set_steps(*o.steps);
  if (o.algo) config.mutable_algorithm()->set_algo(*o.algo);
  return config;
}

// The scenario and robot count, checked before the trainer is built, so that the error
// names where the wrong value came from.
absl::Status CheckScenario(const proto::TrainConfig& config, const ConfigSources& sources) {
  if (config.scenario().empty()) return absl::OkStatus();  // validation names it
  auto made = sim::MakeScenario(config.scenario(), {.num_robots = std::max(config.robots(), 0)});
  if (made.ok()) return absl::OkStatus();
  const auto& names = sim::ScenarioNames();
  if (std::ranges::find(names, config.scenario()) == names.end()) {
    return WithContext(sources.Name("scenario", sources.flags.scenario.has_value()), made.status());
  }
  return WithContext(sources.Name("robots", sources.flags.robots.has_value()), made.status());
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

int RunTrain(const TrainOptions& o) {
  if (!o.local) {
    PrintError(
        "the distributed learner is not available yet; pass --local to train in this process");
    return kExitUsage;
  }
  ConfigSources sources{.flags = o};
  auto config = BuildConfig(o, &sources);
  if (!config.ok()) {
    PrintError(std::string(config.status().message()));
    return kExitUsage;
  }
  if (absl::Status s = CheckScenario(*config, sources); !s.ok()) {
    PrintError(std::string(s.message()));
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
  c->add_option("--config", o->config, "experiment config, protobuf text format");
  c->add_flag("--resume", o->resume, "continue the run checkpointed in --out");
  c->add_option("--scenario", o->scenario, "scenario name (default: the config's, circle)");
  c->add_option("--algo", o->algo, "algorithm (default: the config's, ubsrl)")
      ->check(CLI::IsMember(algo::AlgorithmNames()));
  c->add_option("--steps", o->steps, "env steps of the whole run (default: the config's)")
      ->check(CLI::PositiveNumber);
  c->add_option("--seed", o->seed, "the run's seed, from which every random stream derives")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--robots", o->robots, "robot count (default: the config's, else the scenario's)")
      ->check(CLI::NonNegativeNumber);
  c->callback([o, exit_code] { *exit_code = RunTrain(*o); });
}

}  // namespace ubsrl::tool
