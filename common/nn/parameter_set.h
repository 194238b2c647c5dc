// A non-owning view of the trainable parameters of one or more networks, as contiguous
// (values, gradients) blocks: what an optimizer steps and a gradient clip scales together,
// e.g. ParameterSet{&q1, &q2} for TD3's twin critics under one loss.
//
// The networks must outlive the set and keep their storage (Forward, Backward, Reserve and
// copy-assignment between same-architecture networks all do; assigning a different
// architecture or destroying a network invalidates the set).
// Thread-safety: as the networks it views. Building a set allocates; using it does not.
#ifndef UBSRL_COMMON_NN_PARAMETER_SET_H_
#define UBSRL_COMMON_NN_PARAMETER_SET_H_

#include <initializer_list>
#include <vector>

#include "common/nn/eigen_types.h"
#include "common/nn/mlp.h"

namespace ubsrl::nn {

class ParameterSet {
 public:
  struct Block {
    float* values;
    float* grads;
    Index size;
  };

  ParameterSet() = default;
  ParameterSet(std::initializer_list<Mlp*> nets);

  void Add(Mlp* net);

  // Total parameters; blocks in the order added.
  Index size() const { return size_; }
  const std::vector<Block>& blocks() const { return blocks_; }

  void ZeroGrad() const;
  // Euclidean norm of all gradients together. O(size()).
  float GradNorm() const;

 private:
  std::vector<Block> blocks_;
  Index size_ = 0;
};

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_PARAMETER_SET_H_
