// Deterministic parameter initialization from ubsrl::Rng (common/rng.h).
// Thread-safety: touches only `net` and `rng`.
#ifndef UBSRL_COMMON_NN_INIT_H_
#define UBSRL_COMMON_NN_INIT_H_

#include "common/nn/mlp.h"
#include "common/rng.h"

namespace ubsrl::nn {

// PyTorch's default for torch.nn.Linear: every weight and bias of a layer with fan_in
// inputs is drawn from U(-1/sqrt(fan_in), 1/sqrt(fan_in)) (what kaiming_uniform_ with
// a = sqrt(5) gives for the weights). Draw order, fixed so a seed gives the same network
// everywhere: layer by layer, W in column-major order, then b; each value is
// float(rng->Uniform(-bound, bound)). Also zeroes the gradients. O(parameter_count).
void InitUniformFanIn(Rng* rng, Mlp* net);

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_INIT_H_
