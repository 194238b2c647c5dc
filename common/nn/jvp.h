// Forward-mode derivative of an Mlp's output along a direction in its parameter space:
// J v = d net(x; theta + t v) / dt at t = 0, for a batch x. CPO's Fisher-vector product
// F v = J^T M J v needs it (J^T u is the ordinary Backward()).
//
// For each layer l, with h_-1 = x, z_l = W_l h_l-1 + b_l and h_l = f(z_l):
//   dz_l = dW_l h_l-1 + db_l + W_l dh_l-1,   dh_l = f'(z_l) * dz_l   (dh_-1 = 0),
// where (dW_l, db_l) are v's blocks in the network's parameter layout (mlp.h).
// Thread-safety: not thread-safe (owns its scratch). Complexity: about twice a Forward();
// no allocation once the scratch is sized for the batch.
#ifndef UBSRL_COMMON_NN_JVP_H_
#define UBSRL_COMMON_NN_JVP_H_

#include <vector>

#include "common/nn/eigen_types.h"
#include "common/nn/mlp.h"

namespace ubsrl::nn {

class ParameterJvp {
 public:
  // Runs net.Forward(x) and returns J v (output_size() x B), valid until the next call.
  // v has net.parameter_count() entries (CHECKed).
  ConstMatrixMap Compute(Mlp& net, const ConstMatrixRef& x, const Eigen::Ref<const Vector>& v);

 private:
  std::vector<Matrix> tangents_;  // dh_l per layer, out_l x B
};

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_JVP_H_
