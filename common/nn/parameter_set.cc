#include "common/nn/parameter_set.h"

#include <cmath>

namespace ubsrl::nn {

ParameterSet::ParameterSet(std::initializer_list<Mlp*> nets) {
  for (Mlp* net : nets) Add(net);
}

void ParameterSet::Add(Mlp* net) {
  blocks_.push_back({net->parameters().data(), net->gradients().data(), net->parameter_count()});
  size_ += net->parameter_count();
}

void ParameterSet::ZeroGrad() const {
  for (const Block& b : blocks_) VectorMap(b.grads, b.size).setZero();
}

float ParameterSet::GradNorm() const {
  double sum = 0.0;
  for (const Block& b : blocks_) sum += ConstVectorMap(b.grads, b.size).squaredNorm();
  return static_cast<float>(std::sqrt(sum));
}

}  // namespace ubsrl::nn
