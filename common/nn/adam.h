// Adam (Kingma & Ba 2015) with bias correction, over a ParameterSet, computed as PyTorch's
// torch.optim.Adam (no weight decay, no amsgrad):
//   t += 1;  m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2;
//   p -= (lr / (1 - b1^t)) * m / (sqrt(v) / sqrt(1 - b2^t) + eps).
// Step() reads the gradients and leaves them in place (zero them before the next
// backward). The moments are flat vectors in the set's block order.
// Thread-safety: not thread-safe. Complexity: Step() O(size), no allocation.
#ifndef UBSRL_COMMON_NN_ADAM_H_
#define UBSRL_COMMON_NN_ADAM_H_

#include <cstdint>

#include "common/nn/eigen_types.h"
#include "common/nn/parameter_set.h"

namespace ubsrl::nn {

struct AdamOptions {
  float learning_rate = 1e-4f;  // UBSRL paper, Table 1
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float epsilon = 1e-8f;
};

class Adam {
 public:
  // Moments start at zero. lr > 0, 0 <= beta < 1, eps > 0 (CHECKed).
  explicit Adam(ParameterSet params, const AdamOptions& options = {});

  void Step();

  const AdamOptions& options() const { return options_; }
  void set_learning_rate(float learning_rate);
  const ParameterSet& parameters() const { return params_; }
  // Steps taken (t above).
  int64_t step_count() const { return step_; }
  const Vector& first_moment() const { return m_; }
  const Vector& second_moment() const { return v_; }

  // Replaces the state, e.g. from a checkpoint. step >= 0, sizes == parameters().size()
  // (CHECKed; serialization.h validates untrusted input first).
  void SetState(int64_t step, const Eigen::Ref<const Vector>& first_moment,
                const Eigen::Ref<const Vector>& second_moment);

 private:
  ParameterSet params_;
  AdamOptions options_;
  int64_t step_ = 0;
  Vector m_;
  Vector v_;
};

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_ADAM_H_
