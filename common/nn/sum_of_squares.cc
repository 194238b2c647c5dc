#include "common/nn/sum_of_squares.h"

#include "common/check.h"

namespace ubsrl::nn {

SumOfSquaresHead::SumOfSquaresHead(int dim, int max_batch) : dim_(dim) {
  UBSRL_CHECK(dim >= 1, "SumOfSquaresHead: dim must be positive");
  UBSRL_CHECK(max_batch >= 1, "SumOfSquaresHead: max_batch must be positive");
  value_.resize(1, max_batch);
  grad_.resize(dim_, max_batch);
}

void SumOfSquaresHead::Reserve(int max_batch) {
  if (max_batch <= capacity()) return;
  value_.resize(1, max_batch);
  grad_.resize(dim_, max_batch);
}

ConstMatrixMap SumOfSquaresHead::Forward(const ConstMatrixRef& h) {
  UBSRL_CHECK(h.rows() == dim_, "SumOfSquaresHead::Forward: rows != dim");
  const Index batch = h.cols();
  if (batch > capacity()) Reserve(static_cast<int>(batch));
  MatrixMap value(value_.data(), 1, batch);
  value = h.colwise().squaredNorm();
  return ConstMatrixMap(value_.data(), 1, batch);
}

ConstMatrixMap SumOfSquaresHead::Backward(const ConstMatrixRef& h, const ConstMatrixRef& dl) {
  UBSRL_CHECK(h.rows() == dim_, "SumOfSquaresHead::Backward: rows != dim");
  UBSRL_CHECK(dl.rows() == 1 && dl.cols() == h.cols(), "SumOfSquaresHead::Backward: dl shape");
  const Index batch = h.cols();
  if (batch > capacity()) Reserve(static_cast<int>(batch));
  MatrixMap grad(grad_.data(), dim_, batch);
  grad = 2.0f * (h.array().rowwise() * dl.row(0).array()).matrix();
  return ConstMatrixMap(grad_.data(), dim_, batch);
}

}  // namespace ubsrl::nn
