// The Eigen types of the nn layer. Everything is float32 and column-major, and a batch is
// a matrix whose COLUMNS are samples: an input batch of B samples of dimension d is d x B.
#ifndef UBSRL_COMMON_NN_EIGEN_TYPES_H_
#define UBSRL_COMMON_NN_EIGEN_TYPES_H_

#include <Eigen/Core>

namespace ubsrl::nn {

using Index = Eigen::Index;
using Matrix = Eigen::MatrixXf;
using Vector = Eigen::VectorXf;
using MatrixMap = Eigen::Map<Eigen::MatrixXf>;
using ConstMatrixMap = Eigen::Map<const Eigen::MatrixXf>;
using VectorMap = Eigen::Map<Eigen::VectorXf>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXf>;
// Inputs: binds a Matrix, Map or Block (any outer stride, unit inner stride) without a copy.
// Any other expression (a product, a row-major matrix) is first evaluated into a temporary,
// which allocates; pass stored data on hot paths.
using ConstMatrixRef = Eigen::Ref<const Eigen::MatrixXf>;
using MatrixRef = Eigen::Ref<Eigen::MatrixXf>;

}  // namespace ubsrl::nn

#endif  // UBSRL_COMMON_NN_EIGEN_TYPES_H_
