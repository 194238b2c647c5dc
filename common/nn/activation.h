// Elementwise activations of a Dense layer, applied in place to a batch (columns = samples).
// The backward pass needs only the layer's OUTPUT a = f(z), never z:
//   identity: f' = 1;  ReLU: f' = [a > 0] (0 at the kink);  tanh: f' = 1 - a^2.
// Thread-safety: pure functions. Complexity: O(size), vectorized, no allocation.
#ifndef UBSRL_COMMON_NN_ACTIVATION_H_
#define UBSRL_COMMON_NN_ACTIVATION_H_

#include <optional>
#include <string_view>

#include "common/nn/eigen_types.h"

namespace ubsrl::nn {

enum class Activation { kIdentity, kRelu, kTanh };

// "identity", "relu", "tanh" (the names used in NetworkParameters and configs).
std::string_view ActivationName(Activation activation);
// The inverse of ActivationName(); nullopt for any other string.
std::optional<Activation> ParseActivation(std::string_view name);

// z <- f(z).
void ApplyActivation(Activation activation, MatrixMap z);

// grad <- grad * f'(z), given the output `a` = f(z) of the same shape: turns dL/da into dL/dz.
void BackpropActivation(Activation activation, const ConstMatrixMap& a, MatrixMap grad);

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_ACTIVATION_H_
