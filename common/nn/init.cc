#include "common/nn/init.h"

#include <cmath>

namespace ubsrl::nn {

void InitUniformFanIn(Rng* rng, Mlp* net) {
  for (int l = 0; l < net->num_layers(); ++l) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(net->layer(l).in()));
    MatrixMap w = net->weight(l);
    for (Index i = 0; i < w.size(); ++i)
      w.data()[i] = static_cast<float>(rng->Uniform(-bound, bound));
    VectorMap b = net->bias(l);
    for (Index i = 0; i < b.size(); ++i) b[i] = static_cast<float>(rng->Uniform(-bound, bound));
  }
  net->ZeroGrad();
}

}  // namespace ubsrl::nn
