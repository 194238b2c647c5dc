// The Eigen types of the nn layer. Everything is float32 and column-major, and a batch is
// a matrix whose COLUMNS are samples: an input batch of B samples of dimension d is d x B.
#ifndef UBSRL_COMMON_NN_EIGEN_TYPES_H_
#define UBSRL_COMMON_NN_EIGEN_TYPES_H_

// GCC 12's AVX-512 intrinsics pass `_mm512_undefined_ps()` (a self-initialized variable)
// as a don't-care operand, which trips a false -Wmaybe-uninitialized (-Wuninitialized
// under sanitizers) wherever Eigen inlines them at -O3 -march=native (GCC PR 105593, fixed
// in GCC 13). The warning is keyed to the intrinsic headers' lines, so silencing it around
// their first inclusion (through Eigen) suffices and keeps both warnings on for our code.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <Eigen/Core>
#pragma GCC diagnostic pop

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
