// Test support for the nn gradient checks: an independent double-precision reference of an
// Mlp's forward pass, central differences on it, and an entrywise comparison.
//
// Method: the float analytic gradient (Backward) is compared with central differences,
// step h = 1e-6, of the DOUBLE reference at the same parameters and inputs, so the numerical
// side has ~1e-9 error and the comparison measures only the float path. Tolerance, per
// entry: |analytic - numerical| <= kAbsTol + kRelTol * |numerical|.
#ifndef UBSRL_TESTS_COMMON_NN_GRADIENT_CHECK_H_
#define UBSRL_TESTS_COMMON_NN_GRADIENT_CHECK_H_

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "common/nn/eigen_types.h"
#include "common/nn/mlp.h"
#include "common/rng.h"

namespace ubsrl::nn::testing {

constexpr double kAbsTol = 1e-6;
constexpr double kRelTol = 1e-4;
constexpr double kStep = 1e-6;

// The network of `net`, in double: same sizes, activations and (converted) parameters.
struct ReferenceMlp {
  explicit ReferenceMlp(const Mlp& net)
      : sizes(net.sizes()),
        hidden(net.hidden_activation()),
        output(net.output_activation()),
        params(net.parameters().cast<double>()) {}

  // Y = net(X) with the parameters `p` (same flat layout as Mlp::parameters()).
  Eigen::MatrixXd Forward(const Eigen::VectorXd& p, const Eigen::MatrixXd& x) const {
    Eigen::MatrixXd a = x;
    Eigen::Index offset = 0;
    const int layers = static_cast<int>(sizes.size()) - 1;
    for (int l = 0; l < layers; ++l) {
      const int in = sizes[l];
      const int out = sizes[l + 1];
      const Eigen::Map<const Eigen::MatrixXd> w(p.data() + offset, out, in);
      const Eigen::Map<const Eigen::VectorXd> b(p.data() + offset + out * in, out);
      offset += out * (in + 1);
      Eigen::MatrixXd z = w * a;
      z.colwise() += b;
      const Activation f = l + 1 < layers ? hidden : output;
      if (f == Activation::kRelu) z = z.cwiseMax(0.0);
      if (f == Activation::kTanh) z = z.array().tanh().matrix();
      a = std::move(z);
    }
    return a;
  }
  Eigen::MatrixXd Forward(const Eigen::MatrixXd& x) const { return Forward(params, x); }

  std::vector<int> sizes;
  Activation hidden;
  Activation output;
  Eigen::VectorXd params;
};

// Central-difference gradient of the scalar function f at v.
template <typename F>
Eigen::VectorXd NumericalGradient(const F& f, Eigen::VectorXd v) {
  Eigen::VectorXd g(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    const double saved = v[i];
    v[i] = saved + kStep;
    const double up = f(v);
    v[i] = saved - kStep;
    const double down = f(v);
    v[i] = saved;
    g[i] = (up - down) / (2.0 * kStep);
  }
  return g;
}

// Entrywise comparison under the tolerance above; reports the worst entry.
inline void CheckGradient(const Eigen::VectorXd& analytic, const Eigen::VectorXd& numerical) {
  REQUIRE(analytic.size() == numerical.size());
  double worst_excess = -std::numeric_limits<double>::infinity();
  Eigen::Index worst = 0;
  for (Eigen::Index i = 0; i < analytic.size(); ++i) {
    const double err = std::abs(analytic[i] - numerical[i]);
    const double excess = err - (kAbsTol + kRelTol * std::abs(numerical[i]));
    if (excess > worst_excess) {
      worst_excess = excess;
      worst = i;
    }
  }
  INFO("worst entry " << worst << ": analytic " << analytic[worst] << " numerical "
                      << numerical[worst] << " (of " << analytic.size() << ")");
  CHECK(worst_excess <= 0.0);
  CHECK(numerical.norm() > 0.0);  // the check must not pass vacuously
}

// Uniform(-scale, scale) entries, deterministic in `rng`.
inline Eigen::MatrixXf RandomMatrix(Rng* rng, int rows, int cols, double scale = 1.0) {
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    m.data()[i] = static_cast<float>(rng->Uniform(-scale, scale));
  }
  return m;
}

// Flattens a matrix (column-major) into a double vector, and back.
inline Eigen::VectorXd Flat(const Eigen::Ref<const Eigen::MatrixXf>& m) {
  return m.reshaped().cast<double>();
}
inline Eigen::MatrixXd Unflat(const Eigen::VectorXd& v, Eigen::Index rows, Eigen::Index cols) {
  return Eigen::Map<const Eigen::MatrixXd>(v.data(), rows, cols);
}

// Checks, for L = sum(probe .* net(x)), that net.Backward(probe) gives dL/dparameters and
// dL/dx, and that the forward pass agrees with the reference. Leaves net's gradients set.
inline void CheckMlpGradients(Mlp* net, const Eigen::MatrixXf& x, const Eigen::MatrixXf& probe) {
  const ReferenceMlp ref(*net);
  const Eigen::MatrixXd xd = x.cast<double>();
  const Eigen::MatrixXd pd = probe.cast<double>();
  const Eigen::MatrixXf y = net->Forward(x);
  CHECK((y.cast<double>() - ref.Forward(xd)).cwiseAbs().maxCoeff() < 1e-5);
  net->ZeroGrad();
  const Eigen::MatrixXf dx = net->Backward(probe);

  const auto loss_of_params = [&](const Eigen::VectorXd& p) {
    return (ref.Forward(p, xd).array() * pd.array()).sum();
  };
  CheckGradient(net->gradients().cast<double>(), NumericalGradient(loss_of_params, ref.params));

  const auto loss_of_input = [&](const Eigen::VectorXd& v) {
    return (ref.Forward(Unflat(v, x.rows(), x.cols())).array() * pd.array()).sum();
  };
  CheckGradient(Flat(dx), NumericalGradient(loss_of_input, Flat(x)));
}

}  // namespace ubsrl::nn::testing

#endif  // UBSRL_TESTS_COMMON_NN_GRADIENT_CHECK_H_
