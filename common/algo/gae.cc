#include "common/algo/gae.h"

#include "common/check.h"

namespace ubsrl::algo {

void ComputeGae(const GaeInputs& in, float gamma, float lambda, std::span<float> advantages,
                std::span<float> returns) {
  const size_t n = in.signal.size();
  UBSRL_CHECK(in.done.size() == n && in.value.size() == n && in.next_value.size() == n &&
                  in.successor.size() == n && advantages.size() == n && returns.size() == n,
              "ComputeGae: sizes differ");
  // Successors come later, so one backward sweep sees each A_successor before it is needed.
  for (size_t k = n; k-- > 0;) {
    const float live = 1.0f - in.done[k];
    const float delta = in.signal[k] + gamma * live * in.next_value[k] - in.value[k];
    const int32_t next = in.successor[k];
    UBSRL_CHECK(next < 0 || static_cast<size_t>(next) > k, "ComputeGae: a successor points back");
    const float carried = next >= 0 ? gamma * lambda * live * advantages[next] : 0.0f;
    advantages[k] = delta + carried;
    returns[k] = advantages[k] + in.value[k];
  }
}

}  // namespace ubsrl::algo
