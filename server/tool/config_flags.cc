#include "server/tool/config_flags.h"

#include <algorithm>
#include <cstdio>
#include <thread>

#include "absl/strings/str_format.h"
#include "common/algo/config_validation.h"
#include "common/nn/bf16_gemm.h"
#include "common/status.h"
#include "server/tool/commands.h"
#include "server/trainer/run_dir.h"
#include "sim/registry.h"

namespace ubsrl::tool {
namespace {

// Where the run's config came from, to name the real cause of an error: a flag, a field of
// the config file, or of the resumed checkpoint's config.
struct ConfigSources {
  const ConfigFlags& flags;
  std::string base;  // "the config file 'F'", "the checkpoint's config" or "" (defaults)

  // "--robots", "robots (set in the config file 'F')" or "robots".
  std::string Name(const std::string& field, bool flag_given) const {
    if (flag_given) return "--" + field;
    if (base.empty()) return field;
    return field + " (set in " + base + ")";
  }
};

// The config file, the checkpoint's config or the defaults, with the given flags on top.
absl::StatusOr<proto::TrainConfig> LoadBase(const ConfigFlags& o, bool resume,
                                            const std::string& out_dir, ConfigSources* sources) {
  proto::TrainConfig config;
  if (!o.config.empty()) {
    auto loaded = algo::LoadTrainConfig(o.config);
    if (!loaded.ok()) return WithContext("--config", loaded.status());
    config = *std::move(loaded);
    sources->base = "the config file '" + o.config + "'";
  } else if (resume) {
    auto checkpoint = trainer::ReadCheckpoint(trainer::RunDir(out_dir).checkpoint());
    if (absl::IsNotFound(checkpoint.status())) {
      return absl::NotFoundError(absl::StrFormat("--resume: no checkpoint in '%s'", out_dir));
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

}  // namespace

void AddConfigFlags(CLI::App* c, ConfigFlags* o) {
  c->add_option("--config", o->config, "experiment config, protobuf text format");
  c->add_option("--scenario", o->scenario, "scenario name (default: the config's, circle)");
  c->add_option("--algo", o->algo, "algorithm (default: the config's, ubsrl)")
      ->check(CLI::IsMember(algo::AlgorithmNames()));
  c->add_option("--steps", o->steps, "env steps of the whole run (default: the config's)")
      ->check(CLI::PositiveNumber);
  c->add_option("--seed", o->seed, "the run's seed, from which every random stream derives")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--robots", o->robots, "robot count (default: the config's, else the scenario's)")
      ->check(CLI::NonNegativeNumber);
}

absl::StatusOr<proto::TrainConfig> BuildConfig(const ConfigFlags& flags, bool resume,
                                               const std::string& out_dir) {
  ConfigSources sources{.flags = flags};
  UBSRL_ASSIGN_OR_RETURN(proto::TrainConfig config, LoadBase(flags, resume, out_dir, &sources));
  UBSRL_RETURN_IF_ERROR(CheckScenario(config, sources));
  return config;
}

void PrintTrainingNotes(const proto::TrainConfig& c) {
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
}

}  // namespace ubsrl::tool
