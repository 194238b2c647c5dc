#include "common/algo/config_validation.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "common/algo/networks.h"
#include "common/status.h"
#include "google/protobuf/io/tokenizer.h"
#include "google/protobuf/text_format.h"

namespace ubsrl::algo {
namespace {

// Widest hidden layer accepted: far beyond any useful width, small enough that a typo
// (e.g. 2560000) is caught here rather than as an out-of-memory abort.
constexpr int kMaxHiddenWidth = 65536;
// Rollout rows are indexed by int32 (rollout.h); memory is bounded by the memory budget.
constexpr int64_t kMaxRolloutSteps = 10000000;

absl::Status Bad(std::string_view field, std::string_view rule, std::string_view got) {
  return absl::InvalidArgumentError(absl::StrFormat("%s must be %s, got %s", field, rule, got));
}
absl::Status Bad(std::string_view field, std::string_view rule, double got) {
  return Bad(field, rule, absl::StrFormat("%g", got));
}

// Each check: OK, or InvalidArgument naming `field`. NaN fails every one of them.
absl::Status Positive(std::string_view field, double v) {
  if (std::isfinite(v) && v > 0.0) return absl::OkStatus();
  return Bad(field, "> 0", v);
}
absl::Status NonNegative(std::string_view field, double v) {
  if (std::isfinite(v) && v >= 0.0) return absl::OkStatus();
  return Bad(field, "finite and >= 0", v);
}
absl::Status InOpenClosedUnit(std::string_view field, double v) {  // (0, 1]
  if (v > 0.0 && v <= 1.0) return absl::OkStatus();
  return Bad(field, "in (0, 1]", v);
}
absl::Status InOpenUnit(std::string_view field, double v) {  // (0, 1)
  if (v > 0.0 && v < 1.0) return absl::OkStatus();
  return Bad(field, "in (0, 1)", v);
}
absl::Status InClosedUnit(std::string_view field, double v) {  // [0, 1]
  if (v >= 0.0 && v <= 1.0) return absl::OkStatus();
  return Bad(field, "in [0, 1]", v);
}
// A multiplier's starting value: in [0, lambda_max].
absl::Status InMultiplierRange(std::string_view field, double lambda_max, double v) {
  if (v >= 0.0 && v <= lambda_max) return absl::OkStatus();
  return Bad(field, absl::StrFormat("in [0, algorithm.lambda_max = %g]", lambda_max), v);
}
absl::Status AtLeast(std::string_view field, int64_t min, int64_t v) {
  if (v >= min) return absl::OkStatus();
  return Bad(field, absl::StrFormat(">= %d", min), absl::StrFormat("%d", v));
}

absl::Status ValidateNetwork(std::string_view field, const proto::NetworkConfig& net) {
  const std::optional<nn::Activation> activation = nn::ParseActivation(net.activation());
  if (!activation || *activation == nn::Activation::kIdentity) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s.activation '%s' is unknown; known: relu, tanh", field, net.activation()));
  }
  for (int k = 0; k < net.hidden_size(); ++k) {
    const int w = net.hidden(k);
    if (w < 1 || w > kMaxHiddenWidth) {
      return Bad(absl::StrFormat("%s.hidden[%d]", field, k),
                 absl::StrFormat("in [1, %d]", kMaxHiddenWidth), absl::StrFormat("%d", w));
    }
  }
  return absl::OkStatus();
}

absl::Status ValidateReplay(std::string_view field, const proto::ReplayConfig& r) {
  const std::string f(field);
  UBSRL_RETURN_IF_ERROR(AtLeast(f + ".capacity", 1, r.capacity()));
  UBSRL_RETURN_IF_ERROR(NonNegative(f + ".alpha", r.alpha()));
  UBSRL_RETURN_IF_ERROR(InClosedUnit(f + ".beta0", r.beta0()));
  return Positive(f + ".eps", r.eps());
}

absl::Status BatchFits(const proto::AlgorithmConfig& c, std::string_view store,
                       const proto::ReplayConfig& r) {
  if (c.batch_size() <= r.capacity()) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrFormat("algorithm.batch_size (%d) must be <= algorithm.%s.capacity (%d)",
                      c.batch_size(), store, r.capacity()));
}

// Everything of AlgorithmConfig that does not depend on the env.
absl::Status ValidateAlgorithmFields(const proto::AlgorithmConfig& c) {
  const auto& names = AlgorithmNames();
  if (std::find(names.begin(), names.end(), c.algo()) == names.end()) {
    return absl::InvalidArgumentError(absl::StrFormat("algorithm.algo '%s' is unknown; known: %s",
                                                      c.algo(), absl::StrJoin(names, ", ")));
  }
  UBSRL_RETURN_IF_ERROR(Positive("algorithm.actor_lr", c.actor_lr()));
  UBSRL_RETURN_IF_ERROR(Positive("algorithm.critic_lr", c.critic_lr()));
  UBSRL_RETURN_IF_ERROR(Positive("algorithm.lyapunov_lr", c.lyapunov_lr()));
  UBSRL_RETURN_IF_ERROR(Positive("algorithm.reward_scale", c.reward_scale()));
  UBSRL_RETURN_IF_ERROR(AtLeast("algorithm.batch_size", 1, c.batch_size()));
  UBSRL_RETURN_IF_ERROR(InOpenClosedUnit("algorithm.gamma", c.gamma()));
  UBSRL_RETURN_IF_ERROR(InOpenUnit("algorithm.tau", c.tau()));
  UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.max_grad_norm", c.max_grad_norm()));

  UBSRL_RETURN_IF_ERROR(ValidateNetwork("algorithm.actor", c.actor()));
  UBSRL_RETURN_IF_ERROR(ValidateNetwork("algorithm.critic", c.critic()));
  UBSRL_RETURN_IF_ERROR(ValidateNetwork("algorithm.lyapunov", c.lyapunov()));
  UBSRL_RETURN_IF_ERROR(AtLeast("algorithm.lyapunov_features", 1, c.lyapunov_features()));
  const std::optional<nn::Precision> precision = PrecisionNamed(c.precision());
  if (!precision) {
    return absl::InvalidArgumentError(
        absl::StrFormat("algorithm.precision '%s' is unknown; known: fp32, bf16", c.precision()));
  }

  UBSRL_RETURN_IF_ERROR(AtLeast("algorithm.policy_delay", 1, c.policy_delay()));
  UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.policy_noise", c.policy_noise()));
  UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.noise_clip", c.noise_clip()));
  UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.exploration_noise", c.exploration_noise()));

  UBSRL_RETURN_IF_ERROR(Positive("algorithm.sac_alpha_init", c.sac_alpha_init()));
  if (std::isinf(c.sac_target_entropy())) {
    return Bad("algorithm.sac_target_entropy", "finite (or nan for -action_dim)",
               c.sac_target_entropy());
  }

  UBSRL_RETURN_IF_ERROR(InOpenClosedUnit("algorithm.trigger_threshold", c.trigger_threshold()));
  // < 1: a terminal s' is worth c / (1 - gamma_cost), and the clip bound is the same value.
  UBSRL_RETURN_IF_ERROR(InOpenUnit("algorithm.gamma_cost", c.gamma_cost()));
  UBSRL_RETURN_IF_ERROR(Positive("algorithm.safety_factor", c.safety_factor()));
  UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.lyapunov_alpha", c.lyapunov_alpha()));
  UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.recovery_smoothness", c.recovery_smoothness()));
  UBSRL_RETURN_IF_ERROR(Positive("algorithm.lambda_lr", c.lambda_lr()));
  UBSRL_RETURN_IF_ERROR(Positive("algorithm.lambda_max", c.lambda_max()));
  UBSRL_RETURN_IF_ERROR(
      InMultiplierRange("algorithm.lambda_init", c.lambda_max(), c.lambda_init()));
  UBSRL_RETURN_IF_ERROR(
      InClosedUnit("algorithm.critic_unsafe_fraction", c.critic_unsafe_fraction()));

  UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.cost_limit", c.cost_limit()));
  UBSRL_RETURN_IF_ERROR(Positive("algorithm.lagrange_lr", c.lagrange_lr()));
  UBSRL_RETURN_IF_ERROR(
      InMultiplierRange("algorithm.lagrange_init", c.lambda_max(), c.lagrange_init()));
  UBSRL_RETURN_IF_ERROR(InOpenClosedUnit("algorithm.gamma_cost_lag", c.gamma_cost_lag()));
  if (!(c.lagrange_window() >= 1 && c.lagrange_window() <= 1000)) {
    return Bad("algorithm.lagrange_window", "in [1, 1000] episodes", c.lagrange_window());
  }

  if (c.algo() == "cvpo") {
    UBSRL_RETURN_IF_ERROR(AtLeast("algorithm.cvpo_samples", 1, c.cvpo_samples()));
    UBSRL_RETURN_IF_ERROR(Positive("algorithm.cvpo_dual_constraint", c.cvpo_dual_constraint()));
    UBSRL_RETURN_IF_ERROR(Positive("algorithm.cvpo_kl_mean", c.cvpo_kl_mean()));
    UBSRL_RETURN_IF_ERROR(Positive("algorithm.cvpo_kl_std", c.cvpo_kl_std()));
    UBSRL_RETURN_IF_ERROR(
        NonNegative("algorithm.cvpo_alpha_mean_scale", c.cvpo_alpha_mean_scale()));
    UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.cvpo_alpha_mean_max", c.cvpo_alpha_mean_max()));
    UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.cvpo_alpha_std_scale", c.cvpo_alpha_std_scale()));
    UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.cvpo_alpha_std_max", c.cvpo_alpha_std_max()));
    UBSRL_RETURN_IF_ERROR(AtLeast("algorithm.cvpo_mstep_iters", 1, c.cvpo_mstep_iters()));
    UBSRL_RETURN_IF_ERROR(AtLeast("algorithm.episode_steps", 0, c.episode_steps()));
    if (static_cast<int64_t>(c.batch_size()) * c.cvpo_samples() > (int64_t{1} << 24)) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "algorithm.batch_size * algorithm.cvpo_samples (%d * %d) must be <= 16777216",
          c.batch_size(), c.cvpo_samples()));
    }
  }
  if (AlgorithmIsOnPolicy(c.algo())) {
    UBSRL_RETURN_IF_ERROR(AtLeast("algorithm.rollout_steps", 1, c.rollout_steps()));
    if (c.rollout_steps() > kMaxRolloutSteps) {
      return Bad("algorithm.rollout_steps", absl::StrFormat("<= %d", kMaxRolloutSteps),
                 absl::StrFormat("%d", c.rollout_steps()));
    }
    UBSRL_RETURN_IF_ERROR(AtLeast("algorithm.update_iters", 1, c.update_iters()));
    UBSRL_RETURN_IF_ERROR(AtLeast("algorithm.minibatch_size", 1, c.minibatch_size()));
    UBSRL_RETURN_IF_ERROR(InOpenUnit("algorithm.clip_ratio", c.clip_ratio()));
    UBSRL_RETURN_IF_ERROR(InClosedUnit("algorithm.gae_lambda", c.gae_lambda()));
    UBSRL_RETURN_IF_ERROR(Positive("algorithm.target_kl", c.target_kl()));
    UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.entropy_coef", c.entropy_coef()));
    UBSRL_RETURN_IF_ERROR(AtLeast("algorithm.cg_iters", 1, c.cg_iters()));
    UBSRL_RETURN_IF_ERROR(NonNegative("algorithm.cg_damping", c.cg_damping()));
    UBSRL_RETURN_IF_ERROR(AtLeast("algorithm.line_search_steps", 1, c.line_search_steps()));
    return absl::OkStatus();  // no replay store
  }
  UBSRL_RETURN_IF_ERROR(ValidateReplay("algorithm.safe_replay", c.safe_replay()));
  UBSRL_RETURN_IF_ERROR(BatchFits(c, "safe_replay", c.safe_replay()));
  if (c.concurrent_tiers() && !AlgorithmUsesUnsafeStore(c.algo())) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "algorithm.concurrent_tiers runs the recovery tier beside the evolution tier; '%s' has "
        "no recovery tier (only ubsrl and simplified_ubsrl do)",
        c.algo()));
  }
  if (AlgorithmUsesUnsafeStore(c.algo())) {
    UBSRL_RETURN_IF_ERROR(ValidateReplay("algorithm.unsafe_replay", c.unsafe_replay()));
    UBSRL_RETURN_IF_ERROR(BatchFits(c, "unsafe_replay", c.unsafe_replay()));
  }
  return absl::OkStatus();
}

// Keeps the first error with its position; protobuf reports 0-based lines and columns.
// Keeps the first parse error as "path:line:column: message (in 'the line')": the line's own
// text shows which field the error is about.
class FirstErrorCollector : public google::protobuf::io::ErrorCollector {
 public:
  FirstErrorCollector(std::string path, absl::string_view text)
      : path_(std::move(path)), text_(text) {}

  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (!first_.empty()) return;
    first_ = absl::StrFormat("%s:%d:%d: %s", path_, line + 1, column + 1, message);
    const std::vector<absl::string_view> lines = absl::StrSplit(text_, '\n');
    if (line >= 0 && line < static_cast<int>(lines.size())) {
      const absl::string_view quoted = absl::StripAsciiWhitespace(lines[line]);
      if (!quoted.empty() && quoted.size() <= 120) absl::StrAppend(&first_, " (in '", quoted, "')");
    }
  }
  const std::string& first() const { return first_; }

 private:
  std::string path_;
  absl::string_view text_;
  std::string first_;
};

}  // namespace

const std::vector<std::string>& AlgorithmNames() {
  static const auto* names = new std::vector<std::string>{
      "ubsrl", "simplified_ubsrl", "td3", "sac", "td3_lag", "sac_lag", "ppo_lag", "cpo", "cvpo"};
  return *names;
}

bool AlgorithmUsesUnsafeStore(std::string_view algo) {
  return algo == "ubsrl" || algo == "simplified_ubsrl";
}

absl::Status ValidateAlgorithmConfig(const proto::AlgorithmConfig& config, const EnvDims& dims) {
  UBSRL_RETURN_IF_ERROR(AtLeast("env robots", 1, dims.robots));
  UBSRL_RETURN_IF_ERROR(AtLeast("env observation size", 1, dims.obs));
  UBSRL_RETURN_IF_ERROR(AtLeast("env state size", 1, dims.state));
  UBSRL_RETURN_IF_ERROR(AtLeast("env action size", 1, dims.action));
  return ValidateAlgorithmFields(config);
}

absl::Status ValidateTrainConfig(const proto::TrainConfig& c) {
  if (c.scenario().empty()) return Bad("scenario", "a scenario name", "\"\"");
  UBSRL_RETURN_IF_ERROR(AtLeast("robots", 0, c.robots()));
  UBSRL_RETURN_IF_ERROR(AtLeast("steps", 1, c.steps()));
  UBSRL_RETURN_IF_ERROR(AtLeast("start_steps", 0, c.start_steps()));
  UBSRL_RETURN_IF_ERROR(AtLeast("update_after", 0, c.update_after()));
  UBSRL_RETURN_IF_ERROR(AtLeast("update_every", 1, c.update_every()));
  UBSRL_RETURN_IF_ERROR(AtLeast("updates_per_round", 1, c.updates_per_round()));
  UBSRL_RETURN_IF_ERROR(AtLeast("eval_every", 1, c.eval_every()));
  UBSRL_RETURN_IF_ERROR(AtLeast("eval_episodes", 0, c.eval_episodes()));
  UBSRL_RETURN_IF_ERROR(AtLeast("checkpoint_every", 1, c.checkpoint_every()));
  if (AlgorithmIsOnPolicy(c.algorithm().algo()) && c.has_start_steps() && c.start_steps() != 0) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "start_steps must be 0 for the on-policy algorithm '%s' (it learns only from its own "
        "policy's actions), got %d",
        c.algorithm().algo(), c.start_steps()));
  }
  return ValidateAlgorithmFields(c.algorithm());
}

absl::StatusOr<proto::TrainConfig> LoadTrainConfig(const std::string& path) {
  std::error_code error;
  const std::filesystem::file_status file = std::filesystem::status(path, error);
  if (std::filesystem::exists(file) && !std::filesystem::is_regular_file(file)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("config file '%s' is %s, not a regular file", path,
                        std::filesystem::is_directory(file) ? "a directory" : "a special file"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrFormat("cannot open config file '%s'", path));
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrFormat("cannot read config file '%s'", path));

  const std::string contents = text.str();
  FirstErrorCollector errors(path, contents);
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  proto::TrainConfig config;
  if (!parser.ParseFromString(contents, &config)) {
    return absl::InvalidArgumentError(errors.first().empty() ? path + ": cannot parse config"
                                                             : errors.first());
  }
  return config;
}

}  // namespace ubsrl::algo
