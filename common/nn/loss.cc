#include "common/nn/loss.h"

#include <cstddef>

#include "common/check.h"

namespace ubsrl::nn {

float WeightedMse(std::span<const float> prediction, std::span<const float> target,
                  std::span<const float> weights, std::span<float> grad,
                  std::span<float> td_error) {
  const size_t batch = prediction.size();
  UBSRL_CHECK(batch >= 1, "WeightedMse: empty batch");
  UBSRL_CHECK(target.size() == batch && grad.size() == batch && td_error.size() == batch,
              "WeightedMse: span sizes differ");
  UBSRL_CHECK(weights.empty() || weights.size() == batch, "WeightedMse: weights size");
  const float scale = 2.0f / static_cast<float>(batch);
  double sum = 0.0;
  for (size_t b = 0; b < batch; ++b) {
    const float w = weights.empty() ? 1.0f : weights[b];
    const float delta = target[b] - prediction[b];
    td_error[b] = delta;
    grad[b] = -scale * w * delta;
    sum += static_cast<double>(w) * delta * delta;
  }
  return static_cast<float>(sum / static_cast<double>(batch));
}

}  // namespace ubsrl::nn
