// Small building blocks shared by the algorithm tiers: building an initialised Mlp from a
// NetworkConfig, an optimizer step with gradient clipping, the centralized critic input
// (s, a_1..a_I) and named (de)serialization into proto::AlgorithmState.
#ifndef UBSRL_COMMON_ALGO_NETWORKS_H_
#define UBSRL_COMMON_ALGO_NETWORKS_H_

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "common/rng.h"
#include "ubsrl/checkpoint.pb.h"
#include "ubsrl/config.pb.h"

namespace ubsrl::algo {

// Hidden widths of `config`, or {256, 256} when it lists none.
std::vector<int> HiddenWidths(const proto::NetworkConfig& config);

// An Mlp in -> hidden (config.activation(): ReLU or tanh) -> out (`output`), reserved for
// `max_batch` columns and initialised from `rng` (PyTorch's default uniform fan-in scheme).
nn::Mlp MakeNet(int in, const proto::NetworkConfig& config, int out, nn::Activation output,
                int max_batch, Rng& rng);

// Clips the gradients of the optimizer's set to `max_norm` (0 = no clip), takes one Adam
// step and zeroes the gradients. Skips the step when the gradient norm is not finite.
// Returns the pre-clip norm.
float ClippedStep(nn::Adam& optimizer, float max_norm);

// The centralized critic input of one batch: rows [0, S) hold the state, then robot k's
// action at rows S + k*A. Owns a (S + I*A) x max_batch buffer.
class JointInput {
 public:
  JointInput(int state_dim, int robots, int action_dim, int max_batch);
  void SetState(const nn::ConstMatrixRef& state);          // S x B; sets the batch size
  void SetActions(const nn::ConstMatrixRef& actions);      // I*A x B
  void SetAction(int robot, const nn::ConstMatrixRef& a);  // A x B
  nn::ConstMatrixMap view() const { return {data_.data(), rows_, batch_}; }
  // Robot k's action rows of the current batch, writable.
  auto action(int robot) { return data_.block(action_row(robot), 0, action_dim_, batch_); }
  auto actions() const { return data_.block(state_dim_, 0, rows_ - state_dim_, batch_); }
  int action_row(int robot) const { return state_dim_ + robot * action_dim_; }
  int rows() const { return rows_; }

 private:
  int state_dim_, action_dim_, rows_, batch_ = 0;
  nn::Matrix data_;
};

// One robot's networks in the SAC family's shape (SAC, SAC-Lagrangian, CVPO): a squashed
// Gaussian actor o -> (mean, raw log-std) (2 A outputs), twin reward critics and a cost critic
// on (s, a_1..a_I), each critic with its target, and their optimizers (critic_opt steps both
// reward critics). Built in this order from `rng`.
struct SoftActorCriticNets {
  SoftActorCriticNets(int obs, int joint, int action, const proto::AlgorithmConfig& c,
                      int max_batch, Rng& rng);
  nn::Mlp actor, q1, q2, q1_target, q2_target, qc, qc_target;
  nn::Adam actor_opt, critic_opt, cost_opt;
};

// One robot's action from a squashed Gaussian actor at one observation (common/policy/
// squashed_gaussian.h): tanh(mean + exp(log_std) eps) with eps ~ N(0, 1) drawn from `rng`
// per dimension when `sample`, else tanh(mean). No allocation.
void ActSquashedGaussian(nn::Mlp& actor, std::span<const float> obs, bool sample, Rng& rng,
                         std::span<float> action);

// The checkpoint's algorithm name must be `algo`: InvalidArgument naming both otherwise.
absl::Status CheckStateAlgorithm(const proto::AlgorithmState& state, const std::string& algo);

// Every part of a tier a checkpoint holds, by name. The pointers stay valid for the tier's
// lifetime (its networks live behind unique_ptrs), so a tier builds this once.
struct CheckpointParts {
  std::vector<std::pair<std::string, nn::Mlp*>> networks;
  std::vector<std::pair<std::string, nn::Adam*>> optimizers;
  std::vector<std::pair<std::string, double*>> scalars;
};
void SaveParts(const CheckpointParts& parts, proto::AlgorithmState* state);
// Loads every part; the first missing or mismatched one is the error.
absl::Status LoadParts(const proto::AlgorithmState& state, const CheckpointParts& parts);

// The precision algorithm.precision names ("fp32" or "bf16"); nullopt for any other name.
std::optional<nn::Precision> PrecisionNamed(std::string_view name);
// Sets every network of `parts` to config.precision() (validated, so known; CHECKed).
void SetPrecision(const proto::AlgorithmConfig& config, const CheckpointParts& parts);

// Named entries of a checkpoint.
void SaveNetwork(const std::string& name, const nn::Mlp& net, proto::AlgorithmState* state);
void SaveOptimizer(const std::string& name, const nn::Adam& adam, proto::AlgorithmState* state);
void SaveScalar(const std::string& name, double value, proto::AlgorithmState* state);
absl::Status LoadNetwork(const proto::AlgorithmState& state, const std::string& name, nn::Mlp* net);
absl::Status LoadOptimizer(const proto::AlgorithmState& state, const std::string& name,
                           nn::Adam* adam);
absl::Status LoadScalar(const proto::AlgorithmState& state, const std::string& name, double* value);

}  // namespace ubsrl::algo

#endif  // UBSRL_COMMON_ALGO_NETWORKS_H_
