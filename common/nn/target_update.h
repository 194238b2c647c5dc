// Target-network updates (TD3 / MATD3; UBSRL §4 uses tau = 0.01).
// Both run over the flat parameter vectors: O(parameter_count), no allocation.
// Thread-safety: writes `target` only; `source` must not be written meanwhile.
#ifndef UBSRL_COMMON_NN_TARGET_UPDATE_H_
#define UBSRL_COMMON_NN_TARGET_UPDATE_H_

#include "common/nn/mlp.h"

namespace ubsrl::nn {

// target = tau * source + (1 - tau) * target (Polyak averaging). 0 <= tau <= 1 and the
// same architecture (CHECKed). Gradients and buffers are untouched.
void SoftUpdate(const Mlp& source, float tau, Mlp* target);

// target = source, parameters only (same architecture, CHECKed).
void HardUpdate(const Mlp& source, Mlp* target);

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_TARGET_UPDATE_H_
