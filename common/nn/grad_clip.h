// Gradient clipping by global norm, as torch.nn.utils.clip_grad_norm_ does it.
#ifndef UBSRL_COMMON_NN_GRAD_CLIP_H_
#define UBSRL_COMMON_NN_GRAD_CLIP_H_

#include "common/nn/parameter_set.h"

namespace ubsrl::nn {

// Returns the global norm n of all gradients in `set` BEFORE clipping. When n > max_norm
// the gradients are scaled by max_norm / (n + 1e-6). A non-finite n leaves them unchanged:
// the caller should skip that update. max_norm > 0 (CHECKed). O(set.size()), no allocation.
float ClipGradNorm(const ParameterSet& set, float max_norm);

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_GRAD_CLIP_H_
