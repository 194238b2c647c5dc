#include "server/trainer/memory_budget.h"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <string>

#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/algo/config_validation.h"
#include "common/algo/networks.h"
#include "server/replay/prioritized_replay.h"

namespace ubsrl::trainer {
namespace {

// One in -> hidden -> out Mlp trained with Adam and mirrored by a target network: weights,
// gradients, two Adam moments and the target's weights (5 floats per parameter), and per
// layer about four width x batch buffers (activations and gradients of the net and target).
double NetworkBytes(double in, const proto::NetworkConfig& config, double out, double batch) {
  double params = 0, widths = 0, fan_in = in;
  std::vector<int> layers = algo::HiddenWidths(config);
  for (double width : layers) {
    params += (fan_in + 1) * width;
    widths += width;
    fan_in = width;
  }
  params += (fan_in + 1) * out;
  widths += out;
  return (5 * params + 4 * widths * batch) * sizeof(float);
}

std::string HiddenText(const proto::NetworkConfig& config) {
  return absl::StrFormat("[%s]", absl::StrJoin(algo::HiddenWidths(config), ", "));
}

}  // namespace

std::vector<MemoryPart> EstimateRunMemory(const proto::TrainConfig& config,
                                          const algo::EnvDims& dims) {
  const proto::AlgorithmConfig& a = config.algorithm();
  const double row = algo::TransitionLayout(dims).width;
  const double robots = dims.robots, batch = a.batch_size();
  const double joint = dims.state + robots * dims.action;
  const bool recovery = algo::AlgorithmUsesUnsafeStore(a.algo());
  const bool sac = a.algo().rfind("sac", 0) == 0 || a.algo() == "cvpo";  // 2 A actor heads
  // CVPO's E-step runs the critics over cvpo_samples actions per batch state.
  const double critic_batch = a.algo() == "cvpo" ? batch * a.cvpo_samples() : batch;
  std::vector<MemoryPart> parts;
  if (algo::AlgorithmIsOnPolicy(a.algo())) {
    // The rollout's rows and, per robot, its policy terms, advantages and targets (3 A + 6
    // floats a row); the networks run forward over the whole rollout, so their activations
    // are sized for rollout_steps columns.
    const double n = static_cast<double>(a.rollout_steps());
    parts.push_back(
        {"algorithm.rollout_steps", n * 4.0 * (row + 1 + robots * (3.0 * dims.action + 6))});
    parts.push_back({"algorithm.actor.hidden",
                     robots * NetworkBytes(dims.obs, a.actor(), 2.0 * dims.action, n)});
    parts.push_back(
        {"algorithm.critic.hidden", robots * 2 * NetworkBytes(dims.state, a.critic(), 1, n)});
    return parts;
  }
  parts.push_back({"algorithm.safe_replay.capacity",
                   replay::PrioritizedReplay::BytesFor(a.safe_replay().capacity(), row)});
  if (recovery) {
    parts.push_back({"algorithm.unsafe_replay.capacity",
                     replay::PrioritizedReplay::BytesFor(a.unsafe_replay().capacity(), row)});
  }
  // Per robot: the evolution actor (SAC: mean and log-std heads), the recovery actor, up to
  // three critics (twin Q and a cost critic) and the Lyapunov critic.
  const double actors = recovery ? 2 : 1;
  const double actor_out = sac ? 2.0 * dims.action : dims.action;
  parts.push_back({"algorithm.actor.hidden",
                   robots * actors * NetworkBytes(dims.obs, a.actor(), actor_out, batch)});
  parts.push_back(
      {"algorithm.critic.hidden", robots * 3 * NetworkBytes(joint, a.critic(), 1, critic_batch)});
  if (recovery) {
    parts.push_back({"algorithm.lyapunov.hidden",
                     robots * NetworkBytes(joint, a.lyapunov(), a.lyapunov_features(), batch)});
  }
  return parts;
}

double MachineMemoryBytes() {
  double bytes =
      static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  std::ifstream cgroup("/sys/fs/cgroup/memory.max");
  std::string limit;
  if (cgroup >> limit && limit != "max") {
    try {
      bytes = std::min(bytes, std::stod(limit));
    } catch (const std::exception&) {
      // An unreadable limit leaves the physical size.
    }
  }
  return bytes;
}

absl::Status CheckMemoryBudget(const proto::TrainConfig& config, const algo::EnvDims& dims,
                               double available) {
  const std::vector<MemoryPart> parts = EstimateRunMemory(config, dims);
  double total = 0;
  for (const MemoryPart& p : parts) total += p.bytes;
  if (total <= available) return absl::OkStatus();
  const MemoryPart& largest =
      *std::max_element(parts.begin(), parts.end(),
                        [](const MemoryPart& x, const MemoryPart& y) { return x.bytes < y.bytes; });
  const proto::AlgorithmConfig& a = config.algorithm();
  std::string value;
  if (largest.field == "algorithm.rollout_steps") {
    value = absl::StrFormat("%d", a.rollout_steps());
  } else if (largest.field == "algorithm.safe_replay.capacity") {
    value = absl::StrFormat("%d", a.safe_replay().capacity());
  } else if (largest.field == "algorithm.unsafe_replay.capacity") {
    value = absl::StrFormat("%d", a.unsafe_replay().capacity());
  } else if (largest.field == "algorithm.actor.hidden") {
    value = HiddenText(a.actor());
  } else if (largest.field == "algorithm.critic.hidden") {
    value = HiddenText(a.critic());
  } else {
    value = HiddenText(a.lyapunov());
  }
  return absl::ResourceExhaustedError(absl::StrFormat(
      "%s %s needs about %s (%.0f bytes) for %d robot(s); the run would need about %s in all, "
      "more than the %s of memory this machine has",
      largest.field, value, FormatBytes(largest.bytes), largest.bytes, dims.robots,
      FormatBytes(total), FormatBytes(available)));
}

std::string FormatBytes(double bytes) {
  constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int unit = 0;
  while (bytes >= 1024 && unit + 1 < static_cast<int>(std::size(kUnits))) {
    bytes /= 1024;
    ++unit;
  }
  return unit == 0 ? absl::StrFormat("%.0f B", bytes)
                   : absl::StrFormat("%.1f %s", bytes, kUnits[unit]);
}

}  // namespace ubsrl::trainer
