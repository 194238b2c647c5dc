#include "common/nn/grad_clip.h"

#include <cmath>

#include "common/check.h"

namespace ubsrl::nn {

float ClipGradNorm(const ParameterSet& set, float max_norm) {
  UBSRL_CHECK(max_norm > 0.0f, "ClipGradNorm: max_norm must be positive");
  const float norm = set.GradNorm();
  if (!std::isfinite(norm) || norm <= max_norm) return norm;
  const float scale = max_norm / (norm + 1e-6f);
  for (const ParameterSet::Block& b : set.blocks()) VectorMap(b.grads, b.size) *= scale;
  return norm;
}

}  // namespace ubsrl::nn
