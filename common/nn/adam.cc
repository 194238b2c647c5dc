#include "common/nn/adam.h"

#include <cmath>
#include <utility>

#include "common/check.h"

namespace ubsrl::nn {

Adam::Adam(ParameterSet params, const AdamOptions& options)
    : params_(std::move(params)), options_(options) {
  set_learning_rate(options.learning_rate);
  UBSRL_CHECK(options.beta1 >= 0.0f && options.beta1 < 1.0f, "Adam: beta1 not in [0, 1)");
  UBSRL_CHECK(options.beta2 >= 0.0f && options.beta2 < 1.0f, "Adam: beta2 not in [0, 1)");
  UBSRL_CHECK(options.epsilon > 0.0f, "Adam: epsilon must be positive");
  m_.setZero(params_.size());
  v_.setZero(params_.size());
}

void Adam::set_learning_rate(float learning_rate) {
  UBSRL_CHECK(learning_rate > 0.0f, "Adam: learning rate must be positive");
  options_.learning_rate = learning_rate;
}

void Adam::Step() {
  ++step_;
  const double t = static_cast<double>(step_);
  const float b1 = options_.beta1;
  const float b2 = options_.beta2;
  const float step_size =
      static_cast<float>(options_.learning_rate / (1.0 - std::pow(double{b1}, t)));
  const float inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(1.0 - std::pow(double{b2}, t)));
  const float eps = options_.epsilon;
  Index offset = 0;
  for (const ParameterSet::Block& block : params_.blocks()) {
    VectorMap p(block.values, block.size);
    const ConstVectorMap g(block.grads, block.size);
    VectorMap m(m_.data() + offset, block.size);
    VectorMap v(v_.data() + offset, block.size);
    m.array() = b1 * m.array() + (1.0f - b1) * g.array();
    v.array() = b2 * v.array() + (1.0f - b2) * g.array().square();
    p.array() -= step_size * m.array() / (v.array().sqrt() * inv_sqrt_bc2 + eps);
    offset += block.size;
  }
}

void Adam::SetState(int64_t step, const Eigen::Ref<const Vector>& first_moment,
                    const Eigen::Ref<const Vector>& second_moment) {
  UBSRL_CHECK(step >= 0, "Adam::SetState: negative step");
  UBSRL_CHECK(first_moment.size() == m_.size() && second_moment.size() == v_.size(),
              "Adam::SetState: moment sizes != parameter count");
  step_ = step;
  m_ = first_moment;
  v_ = second_moment;
}

}  // namespace ubsrl::nn
