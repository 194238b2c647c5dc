// Mlp parameters and Adam state <-> protobuf (proto/ubsrl/tensor.proto), for parameter
// snapshots and checkpoints.
//
// An Mlp becomes one Tensor per parameter array, in layer order: "layers.<l>.weight" of
// shape [out, in] and "layers.<l>.bias" of shape [out], values row-major (the PyTorch
// layout of torch.nn.Linear), plus the activation names. Adam becomes its step count and
// the moments as "first_moment" / "second_moment" of shape [parameter count].
//
// Loading validates everything (tensor count, names, shapes, value counts, finite values,
// activations, Adam's v >= 0) before writing anything: on error the target is unchanged
// and the InvalidArgument message names the tensor and the expected vs actual shape.
// Thread-safety: reads/writes only the arguments. Complexity: O(parameter count).
#ifndef UBSRL_COMMON_NN_SERIALIZATION_H_
#define UBSRL_COMMON_NN_SERIALIZATION_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/nn/adam.h"
#include "common/nn/mlp.h"
#include "ubsrl/tensor.pb.h"

namespace ubsrl::nn {

// Replaces the contents of `out`.
void ParametersToProto(const Mlp& net, proto::NetworkParameters* out);

// Loads parameters into a network of the same architecture. Empty activation fields are
// not checked (a message of tensors only); set ones must match the network's.
absl::Status LoadParameters(const proto::NetworkParameters& in, Mlp* net);

// Builds a network from a message alone: sizes from the weight shapes, activations from
// the (required) activation fields, then LoadParameters().
absl::StatusOr<Mlp> MlpFromProto(const proto::NetworkParameters& in, int max_batch = 1);

// Replaces the contents of `out`.
void AdamStateToProto(const Adam& adam, proto::AdamState* out);

// Restores step count and moments into an Adam over a set of the saved size.
absl::Status LoadAdamState(const proto::AdamState& in, Adam* adam);

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_SERIALIZATION_H_
