#include "common/nn/activation.h"

#include "common/check.h"

namespace ubsrl::nn {

std::string_view ActivationName(Activation activation) {
  switch (activation) {
    case Activation::kIdentity:
      return "identity";
    case Activation::kRelu:
      return "relu";
    case Activation::kTanh:
      return "tanh";
  }
  return "unknown";
}

std::optional<Activation> ParseActivation(std::string_view name) {
  for (Activation a : {Activation::kIdentity, Activation::kRelu, Activation::kTanh}) {
    if (name == ActivationName(a)) return a;
  }
  return std::nullopt;
}

void ApplyActivation(Activation activation, MatrixMap z) {
  switch (activation) {
    case Activation::kIdentity:
      return;
    case Activation::kRelu:
      z = z.cwiseMax(0.0f);
      return;
    case Activation::kTanh:
      z = z.array().tanh().matrix();
      return;
  }
}

void BackpropActivation(Activation activation, const ConstMatrixMap& a, MatrixMap grad) {
  UBSRL_CHECK(a.rows() == grad.rows() && a.cols() == grad.cols(),
              "BackpropActivation: shapes differ");
  switch (activation) {
    case Activation::kIdentity:
      return;
    case Activation::kRelu:
      grad = (a.array() > 0.0f).select(grad, 0.0f);
      return;
    case Activation::kTanh:
      grad.array() *= 1.0f - a.array().square();
      return;
  }
}

}  // namespace ubsrl::nn
