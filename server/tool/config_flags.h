// The flags that choose a training run's config, shared by `ubsrl train` and `ubsrl-learner`:
// --config FILE, then --scenario, --algo, --steps, --seed and --robots on top; with --resume
// and no --config, the checkpoint's config. Errors name where a bad value came from (a flag,
// the config file, the checkpoint's config).
#ifndef UBSRL_SERVER_TOOL_CONFIG_FLAGS_H_
#define UBSRL_SERVER_TOOL_CONFIG_FLAGS_H_

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "ubsrl/config.pb.h"

namespace ubsrl::tool {

struct ConfigFlags {
  std::string config;
  std::optional<std::string> scenario, algo;
  std::optional<int64_t> steps;
  std::optional<uint64_t> seed;
  std::optional<int> robots;
};

// Adds --config, --scenario, --algo, --steps, --seed and --robots to `command`.
void AddConfigFlags(CLI::App* command, ConfigFlags* flags);

// The config file (else, with `resume`, the checkpoint in `out_dir`; else the defaults) with
// the given flags on top, and the scenario and robot count checked so that an error names
// the flag or config field at fault. InvalidArgument / NotFound / DataLoss with a message for
// the user.
absl::StatusOr<proto::TrainConfig> BuildConfig(const ConfigFlags& flags, bool resume,
                                               const std::string& out_dir);

// What `ubsrl train --local` says about a resolved config before it trains: a warning on
// stderr when update_after is not below steps (the run would never update), and notes on
// stdout for emulated bf16 products and for concurrent_tiers.
void PrintTrainingNotes(const proto::TrainConfig& config);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_CONFIG_FLAGS_H_
