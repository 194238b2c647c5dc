#include "common/nn/target_update.h"

#include "common/check.h"

namespace ubsrl::nn {

void SoftUpdate(const Mlp& source, float tau, Mlp* target) {
  UBSRL_CHECK(tau >= 0.0f && tau <= 1.0f, "SoftUpdate: tau not in [0, 1]");
  UBSRL_CHECK(source.SameArchitecture(*target), "SoftUpdate: architectures differ");
  VectorMap dst = target->parameters();
  dst = tau * source.parameters() + (1.0f - tau) * dst;
}

void HardUpdate(const Mlp& source, Mlp* target) {
  UBSRL_CHECK(source.SameArchitecture(*target), "HardUpdate: architectures differ");
  target->parameters() = source.parameters();
}

}  // namespace ubsrl::nn
