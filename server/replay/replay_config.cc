#include "server/replay/replay_config.h"

#include <cmath>

#include "absl/strings/str_format.h"

namespace ubsrl::replay {

absl::Status ReplayConfig::Validate() const {
  if (capacity == 0) {
    return absl::InvalidArgumentError("ReplayConfig.capacity must be > 0, got 0");
  }
  if (batch_size == 0 || batch_size > capacity) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "ReplayConfig.batch_size must be in [1, capacity = %d], got %d", capacity, batch_size));
  }
  if (!(alpha >= 0.0) || !std::isfinite(alpha)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("ReplayConfig.alpha must be finite and >= 0, got %g", alpha));
  }
  if (!(beta0 >= 0.0 && beta0 <= 1.0)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("ReplayConfig.beta0 must be in [0, 1], got %g", beta0));
  }
  if (!(eps > 0.0) || !std::isfinite(eps)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("ReplayConfig.eps must be finite and > 0, got %g", eps));
  }
  return absl::OkStatus();
}

}  // namespace ubsrl::replay
